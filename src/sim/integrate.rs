//! Explicit Runge–Kutta integrators over fixed-size states.
//!
//! - [`rk4`]: the classical fixed-step fourth-order method;
//! - [`dopri5`]: Dormand–Prince 5(4), adaptive, FSAL, with a PI step-size
//!   controller on the embedded fourth-order error estimate.
//!
//! The state is any [`OdeState`]: a fixed-size vector `SVector<f64, S>`, or
//! a struct of several (the arm simulator's `(q, q̇, ∫dissipation, …)` for
//! any number of joints, whose size `2N + 1` stable Rust cannot name as a
//! const parameter). The integrators touch a state only through
//! [`OdeState::combine`] and [`OdeState::fold`], component by component in
//! a fixed order, so the arithmetic is the same for every representation
//! of the same components: a struct state gives the bits of the flat vector.
//!
//! The right-hand side is any `FnMut(t, &y) -> Result<ẏ, SimError>`, so a
//! controller error inside a stage ends the integration with that error.
//! Neither function allocates.

use nalgebra::SVector;

use super::SimError;

/// A state the integrators can advance: a fixed number of `f64`
/// components in a fixed order.
pub trait OdeState: Copy {
    /// The state whose component `i` is `f([parts[0]_i, …, parts[K−1]_i])`.
    fn combine<const K: usize>(parts: [&Self; K], f: impl Fn([f64; K]) -> f64) -> Self;
    /// `acc ← f(acc, [parts[0]_i, …, parts[K−1]_i])` over the components
    /// `i = 0, 1, …` in order.
    fn fold<const K: usize, A>(parts: [&Self; K], init: A, f: impl FnMut(A, [f64; K]) -> A) -> A;
}

impl<const S: usize> OdeState for SVector<f64, S> {
    fn combine<const K: usize>(parts: [&Self; K], f: impl Fn([f64; K]) -> f64) -> Self {
        SVector::from_fn(|i, _| f(parts.map(|p| p[i])))
    }

    fn fold<const K: usize, A>(
        parts: [&Self; K],
        init: A,
        mut f: impl FnMut(A, [f64; K]) -> A,
    ) -> A {
        let mut acc = init;
        for i in 0..S {
            acc = f(acc, parts.map(|p| p[i]));
        }
        acc
    }
}

/// Every component finite.
fn all_finite<Y: OdeState>(y: &Y) -> bool {
    Y::fold([y], true, |ok, [v]| ok && v.is_finite())
}

/// Tolerances and limits of [`dopri5`].
///
/// A step is accepted when the RMS over components of
/// `err_i / (atol + rtol·max(|y_i|, |y_new_i|))` is at most 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance, > 0.
    pub rtol: f64,
    /// Absolute tolerance, > 0.
    pub atol: f64,
    /// Smallest step allowed before giving up with
    /// [`SimError::StepSizeTooSmall`] (also never below 10 ulp of `t`).
    pub h_min: f64,
    /// Largest step (`f64::INFINITY` for none).
    pub h_max: f64,
    /// Accepted plus rejected steps allowed per call before
    /// [`SimError::MaxStepsExceeded`].
    pub max_steps: usize,
}

impl Dopri5Options {
    /// Given tolerances with `h_min = 1e-12`, no `h_max`, and 100 000 steps.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h_min: 1e-12,
            h_max: f64::INFINITY,
            max_steps: 100_000,
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        let ok = self.rtol > 0.0
            && self.rtol.is_finite()
            && self.atol > 0.0
            && self.atol.is_finite()
            && self.h_min >= 0.0
            && self.h_max > 0.0
            && self.max_steps > 0;
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidConfig(
                "Dormand–Prince needs rtol > 0, atol > 0 (finite), h_min ≥ 0, h_max > 0, max_steps > 0",
            ))
        }
    }
}

/// What one [`dopri5`] call did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dopri5Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// The step size the controller proposes next; pass it as `h_init` to a
    /// following call that continues the same solution.
    pub next_h: f64,
}

/// One classical RK4 step of size `h` from `(t, y)`.
pub fn rk4_step<Y: OdeState, F>(f: &mut F, t: f64, y: &Y, h: f64) -> Result<Y, SimError>
where
    F: FnMut(f64, &Y) -> Result<Y, SimError>,
{
    let half = 0.5 * h;
    let k1 = f(t, y)?;
    let k2 = f(t + 0.5 * h, &Y::combine([y, &k1], |[y, a]| y + a * half))?;
    let k3 = f(t + 0.5 * h, &Y::combine([y, &k2], |[y, a]| y + a * half))?;
    let k4 = f(t + h, &Y::combine([y, &k3], |[y, a]| y + a * h))?;
    let sixth = h / 6.0;
    let out = Y::combine([y, &k1, &k2, &k3, &k4], |[y, a, b, c, d]| {
        y + (a + (b + c) * 2.0 + d) * sixth
    });
    if all_finite(&out) {
        Ok(out)
    } else {
        Err(SimError::NonFinite { t: t + h })
    }
}

/// Integrate from `t0` to `t1` with `steps` equal RK4 steps (`steps ≥ 1`).
pub fn rk4<Y: OdeState, F>(f: &mut F, t0: f64, t1: f64, y0: &Y, steps: usize) -> Result<Y, SimError>
where
    F: FnMut(f64, &Y) -> Result<Y, SimError>,
{
    if steps == 0 || !(t1 - t0).is_finite() {
        return Err(SimError::InvalidConfig(
            "RK4 needs at least one step over a finite interval",
        ));
    }
    let h = (t1 - t0) / steps as f64;
    let mut y = *y0;
    for i in 0..steps {
        // t from the index, not by accumulation, so the last step ends at t1.
        y = rk4_step(f, t0 + i as f64 * h, &y, h)?;
    }
    Ok(y)
}

// Dormand–Prince 5(4) tableau (Dormand & Prince 1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (= the last stage's row, which makes FSAL work).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth minus fourth-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// PI step control constants (Hairer, Nørsett & Wanner, vol. I, §II.4).
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;

fn scaled_rms<Y: OdeState>(e: &Y, y: &Y, y_new: &Y, o: &Dopri5Options) -> f64 {
    let (s, n) = Y::fold([e, y, y_new], (0.0, 0usize), |(s, n), [e, y, y_new]| {
        let sc = o.atol + o.rtol * y.abs().max(y_new.abs());
        let r = e / sc;
        (s + r * r, n + 1)
    });
    (s / n as f64).sqrt()
}

/// Starting step from the local Lipschitz scale (Hairer's `hinit`).
fn initial_step<Y: OdeState, F>(
    f: &mut F,
    t0: f64,
    y0: &Y,
    f0: &Y,
    o: &Dopri5Options,
    span: f64,
) -> Result<f64, SimError>
where
    F: FnMut(f64, &Y) -> Result<Y, SimError>,
{
    let d0 = scaled_rms(y0, y0, y0, o);
    let d1 = scaled_rms(f0, y0, y0, o);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(span).min(o.h_max);
    let f1 = f(t0 + h0, &Y::combine([y0, f0], |[y, a]| y + a * h0))?;
    let d2 = scaled_rms(&Y::combine([&f1, f0], |[a, b]| a - b), y0, y0, o) / h0;
    let m = d1.max(d2);
    let h1 = if m <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / m).powf(0.2)
    };
    // The heuristic can undershoot h_min (e.g. a start at rest with loose
    // tolerances); attempt at least one step of h_min before giving up.
    Ok((100.0 * h0).min(h1).min(span).min(o.h_max).max(o.h_min))
}

/// Integrate from `t0` to `t1 > t0` with adaptive Dormand–Prince 5(4),
/// ending exactly at `t1`. `h_init` (e.g. the previous call's
/// [`Dopri5Stats::next_h`]) skips the starting-step heuristic.
///
/// Errors: [`SimError::StepSizeTooSmall`] when the controller wants a step
/// below `h_min`, [`SimError::MaxStepsExceeded`] after `max_steps` attempts,
/// [`SimError::InvalidConfig`] for bad options, and any error of `f`.
/// Non-finite stage values count as a failed step and shrink `h`.
pub fn dopri5<Y: OdeState, F>(
    f: &mut F,
    t0: f64,
    t1: f64,
    y0: &Y,
    options: &Dopri5Options,
    h_init: Option<f64>,
) -> Result<(Y, Dopri5Stats), SimError>
where
    F: FnMut(f64, &Y) -> Result<Y, SimError>,
{
    options.validate()?;
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(SimError::InvalidConfig(
            "Dormand–Prince needs a finite interval t0 < t1",
        ));
    }
    let o = options;
    let mut stats = Dopri5Stats::default();
    let mut t = t0;
    let mut y = *y0;
    let mut k1 = f(t, &y)?;
    stats.evaluations += 1;
    let mut h = match h_init {
        Some(h) if h > 0.0 && h.is_finite() => h.min(o.h_max),
        _ => {
            stats.evaluations += 1;
            initial_step(f, t0, &y, &k1, o, t1 - t0)?
        }
    };
    let mut err_old: f64 = 1e-4;
    let mut rejected_last = false;
    loop {
        let h_floor = o.h_min.max(10.0 * f64::EPSILON * t.abs());
        // Land on t1 exactly; stretch a step slightly rather than leave a sliver.
        let remaining = t1 - t;
        let last = h >= remaining * (1.0 - 1e-12) || remaining - h < h_floor;
        if last {
            h = remaining;
        } else if h < h_floor {
            return Err(SimError::StepSizeTooSmall { t, h });
        }
        if stats.accepted + stats.rejected >= o.max_steps {
            return Err(SimError::MaxStepsExceeded {
                t,
                steps: o.max_steps,
            });
        }
        // Each expression is the one of the flat-vector version, component
        // by component (`y + (k1·a + k2·b)·h`, sums left to right).
        let k2 = f(
            t + C2 * h,
            &Y::combine([&y, &k1], |[y, a]| y + a * (A21 * h)),
        )?;
        let k3 = f(
            t + C3 * h,
            &Y::combine([&y, &k1, &k2], |[y, a, b]| y + (a * A31 + b * A32) * h),
        )?;
        let k4 = f(
            t + C4 * h,
            &Y::combine([&y, &k1, &k2, &k3], |[y, a, b, c]| {
                y + (a * A41 + b * A42 + c * A43) * h
            }),
        )?;
        let k5 = f(
            t + C5 * h,
            &Y::combine([&y, &k1, &k2, &k3, &k4], |[y, a, b, c, d]| {
                y + (a * A51 + b * A52 + c * A53 + d * A54) * h
            }),
        )?;
        let k6 = f(
            t + h,
            &Y::combine([&y, &k1, &k2, &k3, &k4, &k5], |[y, a, b, c, d, e]| {
                y + (a * A61 + b * A62 + c * A63 + d * A64 + e * A65) * h
            }),
        )?;
        let y_new = Y::combine([&y, &k1, &k3, &k4, &k5, &k6], |[y, a, c, d, e, g]| {
            y + (a * B1 + c * B3 + d * B4 + e * B5 + g * B6) * h
        });
        let t_new = if last { t1 } else { t + h };
        let k7 = f(t_new, &y_new)?;
        stats.evaluations += 6;
        let e = Y::combine([&k1, &k3, &k4, &k5, &k6, &k7], |[a, c, d, e, g, k]| {
            (a * E1 + c * E3 + d * E4 + e * E5 + g * E6 + k * E7) * h
        });
        let err = scaled_rms(&e, &y, &y_new, o);

        if !err.is_finite() || !all_finite(&y_new) {
            stats.rejected += 1;
            rejected_last = true;
            if h * FAC_MIN < h_floor {
                return Err(SimError::StepSizeTooSmall { t, h: h * FAC_MIN });
            }
            h *= FAC_MIN;
            continue;
        }
        let fac11 = err.powf(0.2 - 0.75 * BETA);
        if err <= 1.0 {
            // PI controller: the previous error damps the growth.
            let fac = (fac11 / err_old.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = (h / fac).min(o.h_max);
            if rejected_last {
                h_new = h_new.min(h);
            }
            err_old = err.max(1e-4);
            stats.accepted += 1;
            rejected_last = false;
            t = t_new;
            y = y_new;
            k1 = k7; // FSAL
            if last {
                stats.next_h = h_new;
                return Ok((y, stats));
            }
            h = h_new;
        } else {
            stats.rejected += 1;
            rejected_last = true;
            let h_new = h / (fac11 / SAFETY).min(1.0 / FAC_MIN);
            if h_new < h_floor {
                return Err(SimError::StepSizeTooSmall { t, h: h_new });
            }
            h = h_new;
        }
    }
}
