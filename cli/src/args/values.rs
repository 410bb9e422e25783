//! The rules on single values of the command line: the `value_parser`
//! functions of [`super`]'s options and the checks [`crate::scenario`]
//! shares (the hold period divides 0.01 s, …). Each error is the phrase
//! after "invalid value '…' for '--option':".

use std::path::PathBuf;

/// A list of joint values `a,b,c,…` [rad].
#[derive(Debug, Clone, PartialEq)]
pub struct JointList(pub Vec<f64>);

/// A position `x,y,z` [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position(pub [f64; 3]);

/// Finite numbers separated by commas.
pub(super) fn parse_numbers(value: &str) -> Result<Vec<f64>, String> {
    value
        .split(',')
        .map(|x| match x.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("'{}' is not a finite number", x.trim())),
        })
        .collect()
}

pub(super) fn parse_joints(value: &str) -> Result<JointList, String> {
    let v = parse_numbers(value)?;
    if v.is_empty() || v.len() > 64 {
        return Err("expected 1 to 64 comma-separated joint values [rad]".into());
    }
    Ok(JointList(v))
}

pub(super) fn parse_position(value: &str) -> Result<Position, String> {
    match parse_numbers(value)?.as_slice() {
        &[x, y, z] => Ok(Position([x, y, z])),
        v => Err(format!("expected x,y,z (3 numbers) [m], got {}", v.len())),
    }
}

/// A finite number > 0.
pub(super) fn positive(value: &str, what: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected {what}")),
    }
}

/// The metric sampling period every hold period must tile [s].
pub const SAMPLE_PERIOD: f64 = 0.01;

/// Checks a hold period [s]: finite, > 0, and dividing [`SAMPLE_PERIOD`]
/// (metrics are sampled every 10 ms, so the hold must tile that interval).
pub fn check_period(period: f64) -> Result<f64, String> {
    if !(period.is_finite() && period > 0.0) {
        return Err("expected a positive number of seconds".into());
    }
    let per_sample = SAMPLE_PERIOD / period;
    if per_sample < 0.5 || (per_sample - per_sample.round()).abs() > 1e-9 * per_sample {
        return Err("must divide 0.01 s (e.g. 0.0005, 0.001, 0.002)".into());
    }
    Ok(period)
}

/// Checks a run length [s]: finite, > 0, at most 600 s and a multiple of
/// [`SAMPLE_PERIOD`] (the recorder samples every 10 ms: a run ends on a sample).
pub fn check_duration(duration: f64) -> Result<f64, String> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err("expected a positive number of seconds".into());
    }
    if duration > 600.0 {
        return Err("at most 600 s".into());
    }
    let samples = duration / SAMPLE_PERIOD;
    if (samples - samples.round()).abs() > 1e-9 * samples.max(1.0) {
        return Err("must be a multiple of 0.01 s".into());
    }
    Ok(duration)
}

/// Checks an integrator tolerance: finite and > 0.
pub fn check_tolerance(tol: f64) -> Result<f64, String> {
    if tol.is_finite() && tol > 0.0 {
        Ok(tol)
    } else {
        Err("expected a positive tolerance".into())
    }
}

/// A finite number ≥ 0, else "expected {what}".
pub(super) fn non_negative(value: &str, what: &str) -> Result<f64, String> {
    match value.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("expected {what}")),
    }
}

/// A null-space gain: finite and ≥ 0.
pub(super) fn parse_gain(value: &str) -> Result<f64, String> {
    non_negative(value, "a finite number ≥ 0")
}

/// `--plant-inertia-scale`: finite and > 0 (1: the model's own inertia).
pub(super) fn parse_inertia_scale(value: &str) -> Result<f64, String> {
    positive(value.trim(), "a finite number > 0 (1: the model's inertia)")
}

/// `--plant-joint-damping`: finite and ≥ 0 [N m s/rad].
pub(super) fn parse_joint_damping(value: &str) -> Result<f64, String> {
    non_negative(value, "a finite number ≥ 0 [N m s/rad]")
}

/// `--armature`: finite and ≥ 0 [kg m²].
pub(super) fn parse_armature(value: &str) -> Result<f64, String> {
    non_negative(value, "an armature in kg m^2, finite and ≥ 0")
}

/// `--payload`: finite and ≥ 0 [kg] (0: none).
pub(super) fn parse_payload(value: &str) -> Result<f64, String> {
    non_negative(value, "a mass in kg, finite and ≥ 0 (0: none)")
}

/// `--torque-rate`: finite and > 0 [N·m/s].
pub(super) fn parse_torque_rate(value: &str) -> Result<f64, String> {
    positive(
        value,
        "a torque rate in N m/s, finite and > 0 (Franka: 1000)",
    )
}

pub(super) fn parse_period(value: &str) -> Result<f64, String> {
    check_period(positive(value, "a positive number of seconds")?)
}

pub(super) fn parse_tolerance(value: &str) -> Result<f64, String> {
    check_tolerance(positive(value, "a positive tolerance")?)
}

pub(super) fn parse_duration(value: &str) -> Result<f64, String> {
    check_duration(positive(value, "a positive number of seconds")?)
}

pub(super) fn parse_count(value: &str) -> Result<usize, String> {
    match value.parse::<usize>() {
        Ok(n) if (1..=100_000).contains(&n) => Ok(n),
        _ => Err("expected an integer from 1 to 100000".into()),
    }
}

pub(super) fn parse_seed(value: &str) -> Result<u64, String> {
    value
        .parse::<u64>()
        .map_err(|_| "expected a non-negative integer".into())
}

pub(super) fn parse_out(value: &str) -> Result<PathBuf, String> {
    if value.is_empty() {
        Err("expected a folder path".into())
    } else {
        Ok(PathBuf::from(value))
    }
}
