//! The sweep's grid of initial rotation errors and its per-band summary.

use super::prng::SplitMix64;
use std::f64::consts::PI;
use std::fmt::Write;

/// One initial condition of the sweep: rotation error `theta0` about `axis`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepCase {
    /// Index in the grid.
    pub index: usize,
    /// Initial rotation error [rad], in (0, π).
    pub theta0: f64,
    /// Unit rotation axis (base frame).
    pub axis: [f64; 3],
}

/// `n` errors at the midpoints `θ₀ = π(i + ½)/n` (evenly spread over the open
/// interval (0, π)), each about its own random axis drawn from `seed`.
pub fn cases(n: usize, seed: u64) -> Vec<SweepCase> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|index| SweepCase {
            index,
            theta0: PI * (index as f64 + 0.5) / n as f64,
            axis: rng.unit_vector(),
        })
        .collect()
}

/// Bands of θ₀ for the summary: [0, π/4), [π/4, π/2), [π/2, 3π/4), [3π/4, π).
pub const BANDS: [(f64, f64, &str); 4] = [
    (0.0, PI / 4.0, "0–π/4"),
    (PI / 4.0, PI / 2.0, "π/4–π/2"),
    (PI / 2.0, 3.0 * PI / 4.0, "π/2–3π/4"),
    (3.0 * PI / 4.0, PI + 1e-12, "3π/4–π"),
];

/// Median and worst of convergence times where `None` (never converged)
/// ranks above every time; `None` in the result means "never".
/// Returns `None` overall for an empty slice.
pub fn median_worst(times: &[Option<f64>]) -> Option<(Option<f64>, Option<f64>)> {
    if times.is_empty() {
        return None;
    }
    let mut sorted: Vec<f64> = times.iter().map(|t| t.unwrap_or(f64::INFINITY)).collect();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let median = if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    };
    let worst = sorted[n - 1];
    let opt = |x: f64| if x.is_finite() { Some(x) } else { None };
    Some((opt(median), opt(worst)))
}

fn show(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("{t:.2}"))
}

/// Markdown summary: one row per controller and band with count, converged
/// count, median and worst convergence time. `rows` are
/// (controller, θ₀, convergence time).
pub fn summary_table(
    controllers: &[&str],
    rows: &[(&str, f64, Option<f64>)],
    duration: f64,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| controller | θ₀ band [rad] | runs | converged within {duration} s | median [s] | worst [s] |"
    );
    out.push_str("|---|---|---:|---:|---:|---:|\n");
    for c in controllers {
        for (lo, hi, name) in BANDS {
            let times: Vec<Option<f64>> = rows
                .iter()
                .filter(|(rc, th, _)| rc == c && *th >= lo && *th < hi)
                .map(|r| r.2)
                .collect();
            let Some((median, worst)) = median_worst(&times) else {
                continue;
            };
            let converged = times.iter().filter(|t| t.is_some()).count();
            let _ = writeln!(
                out,
                "| {} | {name} | {} | {converged} | {} | {} |",
                super::format::controller_label(c),
                times.len(),
                show(median),
                show(worst)
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_midpoints_and_deterministic() {
        let a = cases(4, 11);
        let b = cases(4, 11);
        assert_eq!(a, b);
        assert_ne!(a[0].axis, cases(4, 12)[0].axis);
        let th: Vec<f64> = a.iter().map(|c| c.theta0 / PI).collect();
        assert_eq!(th, vec![0.125, 0.375, 0.625, 0.875]);
        assert!(a.iter().all(|c| c.theta0 > 0.0 && c.theta0 < PI));
    }

    #[test]
    fn never_ranks_last() {
        assert_eq!(median_worst(&[]), None);
        assert_eq!(
            median_worst(&[Some(3.0), Some(1.0), Some(2.0)]),
            Some((Some(2.0), Some(3.0)))
        );
        assert_eq!(
            median_worst(&[Some(1.0), None, Some(2.0)]),
            Some((Some(2.0), None))
        );
        assert_eq!(median_worst(&[Some(1.0), None]), Some((None, None)));
        assert_eq!(
            median_worst(&[Some(1.0), Some(2.0)]),
            Some((Some(1.5), Some(2.0)))
        );
    }

    #[test]
    fn table_counts_per_band() {
        let rows = [
            ("gic1", 0.1, Some(1.0)),
            ("gic1", 0.2, Some(3.0)),
            ("gic1", 3.0, None),
            ("gic2", 3.0, Some(0.5)),
        ];
        let t = summary_table(&["gic1", "gic2"], &rows, 10.0);
        assert!(t.contains("| GIC-1 | 0–π/4 | 2 | 2 | 2.00 | 3.00 |"), "{t}");
        assert!(
            t.contains("| GIC-1 | 3π/4–π | 1 | 0 | never | never |"),
            "{t}"
        );
        assert!(
            t.contains("| GIC-2 | 3π/4–π | 1 | 1 | 0.50 | 0.50 |"),
            "{t}"
        );
        assert_eq!(t.lines().count(), 5);
    }
}
