//! Metrics of one closed-loop run, computed over plain samples so they can be
//! checked without the simulator.

use gic::sim::{settle_index, PoseError, PoseTolerance};

/// Rotation-error threshold of the convergence time [rad].
pub const ROT_TOL: f64 = 0.01;
/// Position-error threshold of the convergence time [m].
pub const POS_TOL: f64 = 1e-3;

/// One recorded instant, reduced to what the report needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Time [s].
    pub t: f64,
    /// Joint angles [rad], one per joint.
    pub q: Vec<f64>,
    /// Commanded joint torques [N·m], one per joint (the controller's
    /// output; under a zero-order hold, the command held from here).
    pub tau: Vec<f64>,
    /// Joint velocities [rad/s], one per joint.
    pub qd: Vec<f64>,
    /// Flange position `p` [m].
    pub p: [f64; 3],
    /// Desired position `p_d` [m].
    pub p_d: [f64; 3],
    /// `Ψ_SO(3) = tr(I − R_dᵀR)`.
    pub psi_so3: f64,
    /// `Ψ_SE(3) = Ψ_SO(3) + ½‖p − p_d‖²`.
    pub psi_se3: f64,
    /// Angle of `R_dᵀR` [rad].
    pub rotation_error: f64,
    /// `‖p − p_d‖` [m].
    pub position_error: f64,
    /// Lyapunov function `V(t)`.
    pub lyapunov: f64,
    /// `∫₀ᵗ e_Vᵀ K_d e_V`.
    pub dissipated: f64,
}

/// The Table-I metrics of a run, plus convergence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// RMS of `x − x_d` [m].
    pub rms_x: f64,
    /// RMS of `y − y_d` [m].
    pub rms_y: f64,
    /// RMS of `z − z_d` [m].
    pub rms_z: f64,
    /// RMS of `Ψ_SO(3)`.
    pub rms_psi_so3: f64,
    /// RMS of `Ψ_SE(3)`.
    pub rms_psi_se3: f64,
    /// `‖p − p_d‖` at the last sample [m].
    pub final_position_error: f64,
    /// Rotation error angle at the last sample [rad].
    pub final_rotation_error: f64,
    /// See [`convergence_time`].
    pub convergence_time: Option<f64>,
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        (sum / n as f64).sqrt()
    }
}

/// First sample time after which (inclusive) the rotation error stays below
/// `rot_tol` and the position error below `pos_tol` up to the last sample;
/// `None` if the last sample is not within both (a NaN counts as outside).
///
/// The library's [`settle_index`] with bounds one ulp below the thresholds:
/// its bounds are inclusive, these strict (`x < t` is `x ≤ t.next_down()`).
pub fn convergence_time(points: &[Point], rot_tol: f64, pos_tol: f64) -> Option<f64> {
    let tolerance = PoseTolerance {
        position: pos_tol.next_down(),
        rotation: rot_tol.next_down(),
    };
    let errors = points.iter().map(|s| PoseError {
        position: s.position_error,
        rotation: s.rotation_error,
    });
    settle_index(errors, &tolerance).map(|i| points[i].t)
}

/// Table-I metrics over every sample (the recording is taken every 10 ms).
pub fn metrics(points: &[Point]) -> Metrics {
    let last = points.last();
    Metrics {
        rms_x: rms(points.iter().map(|s| s.p[0] - s.p_d[0])),
        rms_y: rms(points.iter().map(|s| s.p[1] - s.p_d[1])),
        rms_z: rms(points.iter().map(|s| s.p[2] - s.p_d[2])),
        rms_psi_so3: rms(points.iter().map(|s| s.psi_so3)),
        rms_psi_se3: rms(points.iter().map(|s| s.psi_se3)),
        final_position_error: last.map_or(f64::NAN, |s| s.position_error),
        final_rotation_error: last.map_or(f64::NAN, |s| s.rotation_error),
        convergence_time: convergence_time(points, ROT_TOL, POS_TOL),
    }
}

/// Lyapunov residual of a continuous-control run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual {
    /// `max_t |V(t) − V(0) + ∫₀ᵗ e_VᵀK_d e_V|` (NaN if any `V` is NaN).
    pub absolute: f64,
    /// `absolute / V(0)`; `None` when `V(0) = 0` (the tracking case starts on
    /// its trajectory with zero velocity, so there is nothing to normalise by).
    pub relative: Option<f64>,
}

/// Residual of `V̇ = −e_VᵀK_d e_V`: zero for a law whose Lyapunov derivative is
/// exactly that under continuous control.
pub fn lyapunov_residual(points: &[Point]) -> Residual {
    let Some(first) = points.first() else {
        return Residual {
            absolute: f64::NAN,
            relative: Some(f64::NAN),
        };
    };
    let v0 = first.lyapunov;
    let mut worst: f64 = 0.0;
    for s in points {
        let r = (s.lyapunov - v0 + (s.dissipated - first.dissipated)).abs();
        if r.is_nan() {
            worst = f64::NAN;
            break;
        }
        worst = worst.max(r);
    }
    Residual {
        absolute: worst,
        relative: if v0 == 0.0 { None } else { Some(worst / v0) },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(t: f64, rot: f64, pos: f64) -> Point {
        Point {
            t,
            q: vec![0.0; 6],
            tau: vec![0.0; 6],
            qd: vec![0.0; 6],
            p: [pos, 0.0, 0.0],
            p_d: [0.0; 3],
            psi_so3: 0.0,
            psi_se3: 0.0,
            rotation_error: rot,
            position_error: pos,
            lyapunov: 0.0,
            dissipated: 0.0,
        }
    }

    #[test]
    fn convergence_time_is_start_of_final_stay() {
        // Dips inside at t=1, leaves at t=2, enters for good at t=3.
        let pts = [
            pt(0.0, 1.0, 0.1),
            pt(1.0, 0.001, 1e-4),
            pt(2.0, 0.02, 1e-4),
            pt(3.0, 0.005, 5e-4),
            pt(4.0, 0.001, 1e-5),
        ];
        assert_eq!(convergence_time(&pts, ROT_TOL, POS_TOL), Some(3.0));
        // Position alone outside at the end: never converged.
        let mut late = pts;
        late[4].position_error = 2e-3;
        assert_eq!(convergence_time(&late, ROT_TOL, POS_TOL), None);
        // NaN is outside.
        late[4] = pt(4.0, f64::NAN, 0.0);
        assert_eq!(convergence_time(&late, ROT_TOL, POS_TOL), None);
        // Inside from the start.
        assert_eq!(
            convergence_time(&[pt(0.5, 0.0, 0.0), pt(1.0, 0.0, 0.0)], ROT_TOL, POS_TOL),
            Some(0.5)
        );
        assert_eq!(convergence_time(&[], ROT_TOL, POS_TOL), None);
        // Thresholds are strict.
        assert_eq!(
            convergence_time(&[pt(0.0, ROT_TOL, 0.0)], ROT_TOL, POS_TOL),
            None
        );
    }

    #[test]
    fn rms_and_finals_match_hand_values() {
        let mut a = pt(0.0, 0.3, 0.0);
        a.p = [3.0, -1.0, 0.5];
        a.p_d = [0.0, 1.0, 0.5];
        a.psi_so3 = 2.0;
        a.psi_se3 = 4.0;
        let mut b = pt(0.01, 0.1, 0.2);
        b.p = [1.0, 1.0, 0.5];
        b.p_d = [0.0, 0.0, 0.5];
        b.psi_so3 = 0.0;
        b.psi_se3 = 1.0;
        let m = metrics(&[a, b]);
        assert!((m.rms_x - (5.0f64).sqrt()).abs() < 1e-15); // sqrt((9+1)/2)
        assert!((m.rms_y - (2.5f64).sqrt()).abs() < 1e-15); // sqrt((4+1)/2)
        assert_eq!(m.rms_z, 0.0);
        assert!((m.rms_psi_so3 - (2.0f64).sqrt()).abs() < 1e-15);
        assert!((m.rms_psi_se3 - (8.5f64).sqrt()).abs() < 1e-15);
        assert_eq!(m.final_position_error, 0.2);
        assert_eq!(m.final_rotation_error, 0.1);
        assert_eq!(m.convergence_time, None);
        assert!(metrics(&[]).rms_x.is_nan());
    }

    #[test]
    fn residual_is_relative_worst_mismatch() {
        let mut pts = [pt(0.0, 0.0, 0.0), pt(1.0, 0.0, 0.0), pt(2.0, 0.0, 0.0)];
        // V falls by exactly what was dissipated, except 0.3 off at t=1.
        for (s, (v, d)) in pts.iter_mut().zip([(10.0, 0.0), (6.0, 4.3), (2.0, 8.0)]) {
            s.lyapunov = v;
            s.dissipated = d;
        }
        let r = lyapunov_residual(&pts);
        assert!((r.absolute - 0.3).abs() < 1e-15);
        assert!((r.relative.unwrap() - 0.03).abs() < 1e-15);
        // V(0) = 0: no relative value, the absolute one stays.
        for (s, (v, d)) in pts.iter_mut().zip([(0.0, 0.0), (4.0, 0.0), (1.0, 2.0)]) {
            s.lyapunov = v;
            s.dissipated = d;
        }
        let r = lyapunov_residual(&pts);
        assert_eq!((r.absolute, r.relative), (4.0, None));
        pts[2].lyapunov = f64::NAN;
        assert!(lyapunov_residual(&pts).absolute.is_nan());
        assert!(lyapunov_residual(&[]).relative.unwrap().is_nan());
    }
}
