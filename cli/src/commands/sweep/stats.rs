//! The sweep's grid of initial rotation errors, its per-band summary and
//! the per-bin statistics of its picture.
//!
//! The rotation axes come from SplitMix64 (`rand_xoshiro`), seeded with the
//! seed itself as state, which is the generator the sweep has always used:
//! the recorded seeds give the same axes, so the documented figures stay
//! reproducible.

use crate::args::Law;
use rand_xoshiro::rand_core::{Rng, SeedableRng};
use rand_xoshiro::SplitMix64;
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
    let mut rng = SplitMix64::seed_from_u64(seed);
    (0..n)
        .map(|index| SweepCase {
            index,
            theta0: PI * (index as f64 + 0.5) / n as f64,
            axis: unit_vector(&mut rng),
        })
        .collect()
}

/// Uniform in [0, 1) from the top 53 bits of one draw (as `rand`'s standard
/// `f64` distribution).
fn uniform(rng: &mut impl Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniformly distributed unit vector (Archimedes: z uniform in [−1, 1],
/// then a uniform angle about z).
pub fn unit_vector(rng: &mut impl Rng) -> [f64; 3] {
    let z = 2.0 * uniform(rng) - 1.0;
    let phi = 2.0 * PI * uniform(rng);
    let r = (1.0 - z * z).max(0.0).sqrt();
    [r * phi.cos(), r * phi.sin(), z]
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

/// Number of θ₀ bins of the sweep picture (each π/10 wide: 20 runs per bin
/// at the default N = 200).
pub const BINS: usize = 10;

/// The picture's θ₀ bins `[kπ/BINS, (k+1)π/BINS)`, the last closed at π.
pub fn bins() -> Vec<(f64, f64)> {
    (0..BINS)
        .map(|k| {
            let lo = PI * k as f64 / BINS as f64;
            let hi = if k + 1 == BINS {
                PI + 1e-12
            } else {
                PI * (k + 1) as f64 / BINS as f64
            };
            (lo, hi)
        })
        .collect()
}

/// First quartile, median and third quartile of convergence times, with
/// "never" (`None`) ranking above every time; linear interpolation between
/// order statistics (the sample quantile of type 7, R's default), so the
/// median is the middle value or the mean of the two middle ones. A
/// quantile that reaches a "never" is `None`. `None` overall for an empty
/// slice.
pub fn quartiles(times: &[Option<f64>]) -> Option<[Option<f64>; 3]> {
    if times.is_empty() {
        return None;
    }
    let mut sorted: Vec<f64> = times.iter().map(|t| t.unwrap_or(f64::INFINITY)).collect();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (sorted.len() - 1) as f64;
        let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
        let x = if lo == hi {
            sorted[lo]
        } else {
            sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
        };
        x.is_finite().then_some(x)
    };
    Some([q(0.25), q(0.5), q(0.75)])
}

pub fn show(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("{t:.2}"))
}

/// Markdown summary: one row per controller and band with count, converged
/// count, median and worst convergence time. `rows` are
/// (controller, θ₀, convergence time).
pub fn summary_table(
    controllers: &[Law],
    rows: &[(Law, f64, Option<f64>)],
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
                crate::format::controller_label(*c),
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
    fn generator_is_the_reference_splitmix64() {
        // First outputs of SplitMix64 seeded with 0, as published with the algorithm.
        let mut g = SplitMix64::seed_from_u64(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
        // The axes of seed 2024 (the documented sweep's) as the hand-written
        // generator this replaced drew them (its `sweep --n 3` CSV).
        let axes: Vec<[f64; 3]> = cases(3, 2024).iter().map(|c| c.axis).collect();
        assert_eq!(
            axes,
            [
                [0.7940429112759264, 0.5560668548838549, 0.24553107329221935],
                [0.6820196754076926, 0.6103793172032114, -0.40284767777328323],
                [-0.7099192760215732, -0.2426675522653385, 0.6611558671074125],
            ]
        );
    }

    #[test]
    fn unit_vectors_are_unit_and_spread() {
        let mut g = SplitMix64::seed_from_u64(7);
        let mut mean = [0.0; 3];
        let n = 20_000;
        for _ in 0..n {
            let v = unit_vector(&mut g);
            assert!(((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 1.0).abs() < 1e-12);
            for k in 0..3 {
                mean[k] += v[k] / n as f64;
            }
        }
        // Uniform on the sphere: each coordinate has mean 0 and sd 1/sqrt(3n) ≈ 0.004.
        for m in mean {
            assert!(m.abs() < 0.02, "{mean:?}");
        }
        let u: Vec<f64> = (0..1000).map(|_| uniform(&mut g)).collect();
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
    }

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
    fn quartiles_interpolate_and_rank_never_last() {
        assert_eq!(quartiles(&[]), None);
        assert_eq!(
            quartiles(&[Some(2.0)]),
            Some([Some(2.0), Some(2.0), Some(2.0)])
        );
        // 1, 2, 3, 4, 5: positions 1, 2, 3.
        let t: Vec<Option<f64>> = [5.0, 1.0, 4.0, 2.0, 3.0].map(Some).to_vec();
        assert_eq!(quartiles(&t), Some([Some(2.0), Some(3.0), Some(4.0)]));
        // 1, 2, 3, 4: positions 0.75, 1.5, 2.25.
        let t: Vec<Option<f64>> = [1.0, 2.0, 3.0, 4.0].map(Some).to_vec();
        assert_eq!(quartiles(&t), Some([Some(1.75), Some(2.5), Some(3.25)]));
        // The median agrees with the summary table's.
        assert_eq!(quartiles(&t).unwrap()[1], median_worst(&t).unwrap().0);
        // A never in the upper half: the third quartile is never.
        assert_eq!(
            quartiles(&[Some(1.0), Some(2.0), None, Some(3.0), Some(0.5)]),
            Some([Some(1.0), Some(2.0), Some(3.0)])
        );
        assert_eq!(
            quartiles(&[Some(1.0), None, None]),
            Some([None, None, None])
        );
        assert_eq!(
            quartiles(&[Some(1.0), Some(2.0), None, None]).unwrap()[2],
            None
        );
    }

    #[test]
    fn bins_cover_the_open_interval() {
        let b = bins();
        assert_eq!(b.len(), BINS);
        assert_eq!(b[0].0, 0.0);
        assert!(b[BINS - 1].1 > PI);
        for w in b.windows(2) {
            assert_eq!(w[0].1, w[1].0);
        }
        // Every grid point falls in exactly one bin.
        for c in cases(200, 1) {
            assert_eq!(
                b.iter()
                    .filter(|(lo, hi)| c.theta0 >= *lo && c.theta0 < *hi)
                    .count(),
                1
            );
        }
    }

    #[test]
    fn table_counts_per_band() {
        let rows = [
            (Law::Gic1, 0.1, Some(1.0)),
            (Law::Gic1, 0.2, Some(3.0)),
            (Law::Gic1, 3.0, None),
            (Law::Gic2, 3.0, Some(0.5)),
        ];
        let t = summary_table(&[Law::Gic1, Law::Gic2], &rows, 10.0);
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
