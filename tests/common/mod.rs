pub mod hp;

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// A property test's case count times `GIC_CASES_SCALE` (an integer,
/// default 1): `GIC_CASES_SCALE=100` runs every property test with 100×
/// its cases (the margins study, `proofs-notes/property-margins.md`).
pub fn cases(n: u32) -> u32 {
    let scale = std::env::var("GIC_CASES_SCALE")
        .ok()
        .and_then(|s| s.parse::<u32>().ok())
        .unwrap_or(1)
        .max(1);
    n.saturating_mul(scale)
}

/// `ProptestConfig::with_cases(cases(n))`, with the reject limits scaled
/// by the same factor (a filtered strategy at 100× the cases would
/// otherwise abort on proptest's fixed limits of 1024 global and 65 536
/// local rejects).
pub fn config(n: u32) -> proptest::test_runner::Config {
    let scale = cases(n) / n.max(1);
    let base = proptest::test_runner::Config::default();
    proptest::test_runner::Config {
        cases: cases(n),
        max_global_rejects: base.max_global_rejects.saturating_mul(scale),
        max_local_rejects: base.max_local_rejects.saturating_mul(scale),
        ..base
    }
}

/// Whether `GIC_MARGINS` is set (read once).
fn reporting() -> bool {
    static ON: OnceLock<bool> = OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("GIC_MARGINS").is_some())
}

/// With `GIC_MARGINS` set, records `bound / observed` for the check `name`
/// and prints `GIC_MARGIN <name> <observed> <bound> <ratio>` to stderr
/// whenever the ratio reaches a new low (run with `--nocapture`; the last
/// line per name is its worst margin). Costs one branch when unset.
pub fn margin(name: &'static str, observed: f64, bound: f64) {
    if !reporting() {
        return;
    }
    static WORST: OnceLock<Mutex<HashMap<&'static str, f64>>> = OnceLock::new();
    let ratio = if observed.is_nan() || bound.is_nan() {
        f64::NAN
    } else if observed <= 0.0 {
        f64::INFINITY
    } else {
        bound / observed
    };
    let mut worst = WORST
        .get_or_init(|| Mutex::new(HashMap::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    // NaN sorts below everything: a NaN is the worst margin.
    let new_low = match worst.get(name) {
        None => true,
        Some(&old) => !old.is_nan() && (ratio.is_nan() || ratio < old),
    };
    if new_low {
        worst.insert(name, ratio);
        eprintln!("GIC_MARGIN {name} {observed:e} {bound:e} {ratio:e}");
    }
}

/// `observed ≤ bound` (`<` if `strict`), recorded by [`margin`] under
/// `name` (`file::test:line`).
macro_rules! within {
    ($name:expr, $observed:expr, $bound:expr, $strict:expr) => {{
        let (observed, bound): (f64, f64) = ($observed, $bound);
        $crate::common::margin($name, observed, bound);
        if $strict {
            observed < bound
        } else {
            observed <= bound
        }
    }};
}
