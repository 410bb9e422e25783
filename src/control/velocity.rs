//! The velocity error `e_V = V − V*_d`, the transported desired twist
//! `V*_d = Ad_{g_ed} V_d` and its time derivative `V̇*_d`.

use nalgebra::{Matrix3, Vector3, Vector6};

use super::potential::ConfigError;
use crate::lie::se3::Pose;

pub(crate) fn top(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

pub(crate) fn bottom(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

pub(crate) fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// `Ad_{g_de⁻¹} V = [R_deᵀ(v − p_de × ω); R_deᵀ ω]` without forming the 6×6.
pub(crate) fn ad_inv(r_de: &Matrix3<f64>, p_de: &Vector3<f64>, v: &Vector6<f64>) -> Vector6<f64> {
    let w = bottom(v);
    join(&r_de.tr_mul(&(top(v) - p_de.cross(&w))), &r_de.tr_mul(&w))
}

/// `ad_X Y = [ω_X × v_Y + v_X × ω_Y; ω_X × ω_Y]`.
pub(crate) fn ad_apply(x: &Vector6<f64>, y: &Vector6<f64>) -> Vector6<f64> {
    let (vx, wx) = (top(x), bottom(x));
    let (vy, wy) = (top(y), bottom(y));
    join(&(wx.cross(&vy) + vx.cross(&wy)), &wx.cross(&wy))
}

/// `V*_d = Ad_{g_ed} V_d`, the desired body twist carried to the current
/// frame (paper eq. velocity_error); `g_ed = (g_d⁻¹g)⁻¹`.
pub fn desired_velocity_star(g: &Pose, g_d: &Pose, v_d: &Vector6<f64>) -> Vector6<f64> {
    let c = ConfigError::new(g, g_d);
    ad_inv(&c.r_de, &c.p_de, v_d)
}

/// `e_V = V − Ad_{g_ed} V_d` (paper eq. velocity_error), with `V`, `V_d` the
/// body twists of `g`, `g_d`; then `ġ_de = g_de ê_V`.
pub fn velocity_error(g: &Pose, v: &Vector6<f64>, g_d: &Pose, v_d: &Vector6<f64>) -> Vector6<f64> {
    v - desired_velocity_star(g, g_d, v_d)
}

/// `V̇*_d = Ad_{g_ed} V̇_d − ad_{e_V} V*_d`, the time derivative of
/// [`desired_velocity_star`] along motions with body twists `V`, `V_d` and
/// `V̇_d` (derived in `proofs-notes/control.md`: `ġ_ed = −ê_V g_ed`, so
/// `d/dt Ad_{g_ed} = −ad_{e_V} Ad_{g_ed}`).
pub fn desired_acceleration_star(
    g: &Pose,
    v: &Vector6<f64>,
    g_d: &Pose,
    v_d: &Vector6<f64>,
    vdot_d: &Vector6<f64>,
) -> Vector6<f64> {
    let c = ConfigError::new(g, g_d);
    let v_star = ad_inv(&c.r_de, &c.p_de, v_d);
    acceleration_star(&c, &(v - v_star), &v_star, vdot_d)
}

pub(crate) fn acceleration_star(
    c: &ConfigError,
    e_v: &Vector6<f64>,
    v_star: &Vector6<f64>,
    vdot_d: &Vector6<f64>,
) -> Vector6<f64> {
    ad_inv(&c.r_de, &c.p_de, vdot_d) - ad_apply(e_v, v_star)
}
