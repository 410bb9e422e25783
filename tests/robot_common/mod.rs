//! Joint-state strategies shared by the robot test files.

use nalgebra::Vector6;
use proptest::prelude::*;

/// A joint angle, a little beyond ±π.
fn angle() -> impl Strategy<Value = f64> {
    -3.2f64..3.2
}

/// A near-zero angle: exactly 0 or within ±1e−3 (log-spread magnitude).
fn near_zero() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        (-9.0f64..-3.0, any::<bool>()).prop_map(|(e, neg)| {
            let x = 10f64.powf(e);
            if neg {
                -x
            } else {
                x
            }
        })
    ]
}

/// Random joints: a third generic, a third at the wrist singularity
/// (q5 ≈ 0), a third at the elbow singularity (q3 ≈ 0).
pub fn joints() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform6(angle()), 0..3u8, near_zero()).prop_map(|(a, kind, z)| {
        let mut q = Vector6::from(a);
        match kind {
            1 => q[4] = z,
            2 => q[2] = z,
            _ => {}
        }
        q
    })
}
