//! The paper's SO(2) figure (fig. comparison_SO2), computed through the
//! library's error functions and elastic forces on a rotation about z with
//! unit gains, so the figure exercises `gic::control` rather than restating
//! the closed forms.

use super::plot::{Legend, Panel, Series, Style};
use gic::control::{f_g1, f_g2, psi_1, psi_2};
use gic::nalgebra::{Matrix3, Matrix6, Rotation3, Vector3};
use gic::se3::Pose;
use std::f64::consts::PI;

/// One θ: `(θ, Ψ₁, Ψ₂, f_G1, f_G2)` with `R = Rot_z(θ)`, `g_d = I`, unit gains;
/// the forces are the z components of the rotational parts.
pub fn curves(n: usize) -> Vec<[f64; 5]> {
    let n = n.max(2);
    let id3 = Matrix3::identity();
    let id6 = Matrix6::identity();
    let g_d = Pose::identity();
    (0..n)
        .map(|i| {
            // Stop a hair short of ±π, where log (hence f_G2's sign) is ambiguous.
            let theta = (PI - 1e-9) * (2.0 * i as f64 / (n - 1) as f64 - 1.0);
            let g = Pose::new(
                Rotation3::from_axis_angle(&Vector3::z_axis(), theta),
                Vector3::zeros(),
            );
            [
                theta,
                psi_1(&g, &g_d),
                psi_2(&g, &g_d),
                f_g1(&g, &g_d, &id3, &id3)[5],
                f_g2(&g, &g_d, &id6)[5],
            ]
        })
        .collect()
}

/// The two panels: error functions and elastic forces against θ.
pub fn panels(n: usize) -> Vec<Panel> {
    let c = curves(n);
    let col = |k: usize| c.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    vec![
        Panel {
            title: "Error functions on SO(2)".into(),
            x_label: "rotation angle θ [rad]".into(),
            y_label: "Ψ(R, I) [–]".into(),
            series: vec![
                Series::line("Ψ₁ = tr(I − R) (GIC-1)", Style::Gic1, col(1)),
                Series::line("Ψ₂ = ½‖log R‖² (GIC-2)", Style::Gic2, col(2)),
            ],
            legend: Legend::UpperMiddle,
            y_range: None,
        },
        Panel {
            title: "Elastic forces on SO(2), unit gains".into(),
            x_label: "rotation angle θ [rad]".into(),
            y_label: "f_G (rotational, z) [N·m]".into(),
            series: vec![
                Series::line("f_G1 = vee(R − Rᵀ) (GIC-1)", Style::Gic1, col(3)),
                Series::line("f_G2 = vee(log R) (GIC-2)", Style::Gic2, col(4)),
            ],
            legend: Legend::UpperLeft,
            y_range: None,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_matches_so2_closed_forms() {
        let c = curves(721);
        assert_eq!(c.len(), 721);
        for [th, psi1, psi2, f1, f2] in c {
            // Closed forms on SO(2): Ψ₁ = 2(1 − cos θ), Ψ₂ = θ²/2, f_G1 = 2 sin θ, f_G2 = θ.
            assert!((psi1 - 2.0 * (1.0 - th.cos())).abs() < 1e-13, "θ={th}");
            assert!((psi2 - 0.5 * th * th).abs() < 1e-12, "θ={th}");
            assert!((f1 - 2.0 * th.sin()).abs() < 1e-13, "θ={th}");
            assert!((f2 - th).abs() < 1e-12, "θ={th}");
        }
    }
}
