//! `gic contact`'s wall case (issue 13, item 4): the tool pushed into the
//! stiff wall of [`wall`](super::setup::wall) (see the [module docs](super)).
//!
//! Two runs per controller, on the `ur5e` model (official link table +
//! armature) or the chosen arm (0.1 kg·m² armature per joint) with the
//! paper's gains:
//! - **safe**: `SafeController::new(law, limits, period, &arm)` (the arm
//!   checked against the period): on the UR5e `Limits::ur5e()`, torque held
//!   for 2 ms (UR's 500 Hz); on another arm the URDF's
//!   `<limit effort velocity>` and its ranges, torque held for 1 ms
//!   (libfranka's 1 kHz). Every command recorded. Contact force,
//!   penetration and rebound come from this run.
//! - **companion**: the plain law with continuous control (Dormand–Prince
//!   rtol = atol = 1e−11), for the port identity
//!   `V(t) − V(0) + ∫e_VᵀK_d e_V = ∫(V − V*_d)ᵀF_ext`; its relative residual
//!   is the largest violation over the samples divided by the largest of
//!   `V(0)`, `max|∫e_VᵀK_d e_V|` and `max|∫(V − V*_d)ᵀF_ext|`, as in
//!   `tests/sim_interaction.rs`. It is at rounding level for GIC-1 and
//!   GIC-2*; for the published GIC-2 it is the integral of its extra term.

use super::setup::{
    self, Setup, COMPANION_SAMPLE_PERIOD, COMPANION_TOL, DURATION, WALL_DAMPING, WALL_OFFSET,
    WALL_STIFFNESS,
};
use crate::args::{Law, SimSettings};
use crate::arm_source::Arm;
use crate::failure::Failure;
use crate::format::{controller_label, sig4, to_json_lines, CONTROLLERS};
use crate::outdir::Staging;
use crate::plot::{self, Legend, Panel, Series, Style};
use crate::runs;
use gic::control::SafeController;
use gic::nalgebra::{SVector, Vector3};
use gic::sim::{
    simulate_arm_with_environment, ArmController, ControlTiming, Integrator, Plant, Recording,
    Sample, SimConfig, Wall,
};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write;

fn settings(period: f64) -> SimSettings {
    SimSettings {
        period,
        ..SimSettings::default()
    }
}

fn companion_config() -> SimConfig {
    SimConfig {
        duration: DURATION,
        integrator: Integrator::DormandPrince {
            rtol: COMPANION_TOL,
            atol: COMPANION_TOL,
        },
        timing: ControlTiming::Continuous,
        sample_period: COMPANION_SAMPLE_PERIOD,
    }
}

fn simulate<const N: usize>(
    robot: &Arm<N>,
    wall: &Wall,
    law: &dyn ArmController<N>,
    config: &SimConfig,
) -> Result<Recording<N>, String> {
    simulate_arm_with_environment(
        &Plant::new(&robot.arm),
        wall,
        &robot.arm,
        law,
        &robot.case.regulation(&robot.arm),
        &robot.case.q0,
        &SVector::zeros(),
        config,
    )
    .map_err(|e| crate::runs::sim_error(&e))
}

/// Residual of the port identity relative to the largest of its terms.
pub fn relative_port_residual<const N: usize>(rec: &Recording<N>) -> f64 {
    let Some(first) = rec.samples.first() else {
        return f64::NAN;
    };
    let scale = rec
        .samples
        .iter()
        .map(|s| s.dissipated.abs().max(s.port_work_error.abs()))
        .fold(first.lyapunov.abs(), f64::max);
    rec.port_residual() / scale
}

/// Magnitude of the contact force of a sample [N] (the wall's wrench is a
/// pure force).
fn force<const N: usize>(s: &Sample<N>) -> f64 {
    s.external.fixed_rows::<3>(0).norm()
}

/// Contact statistics of one recording.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactStats {
    /// Largest contact force [N].
    pub peak_force: f64,
    /// Time of the first sample in contact [s].
    pub first_contact: Option<f64>,
    /// Largest penetration [m].
    pub max_penetration: f64,
    /// Largest distance from the wall after the first contact [m] (0: never left).
    pub max_separation: f64,
    /// Transitions from contact to free space after the first contact.
    pub contact_losses: usize,
    /// Penetration at the last sample [m] (< 0: off the wall).
    pub final_penetration: f64,
}

/// Contact statistics of `rec` against `wall`.
pub fn stats<const N: usize>(wall: &Wall, rec: &Recording<N>) -> ContactStats {
    let mut st = ContactStats {
        final_penetration: f64::NAN,
        max_penetration: f64::NEG_INFINITY,
        ..ContactStats::default()
    };
    let mut in_contact = false;
    for s in &rec.samples {
        let d = wall.penetration(s.pose.translation());
        st.peak_force = st.peak_force.max(force(s));
        st.max_penetration = st.max_penetration.max(d);
        if d > 0.0 {
            if st.first_contact.is_none() {
                st.first_contact = Some(s.t);
            }
            in_contact = true;
        } else if st.first_contact.is_some() {
            if in_contact {
                st.contact_losses += 1;
            }
            in_contact = false;
            st.max_separation = st.max_separation.max(-d);
        }
        st.final_penetration = d;
    }
    st
}

/// One record of `contact.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Record {
    /// Controller name (`gic1`, `gic2`, `gic2-exact`).
    pub controller: &'static str,
    /// `completed` or the failure of the safe run.
    pub safe_run: String,
    /// Peak contact force of the safe run [N].
    pub peak_contact_force: f64,
    /// First contact of the safe run [s].
    pub first_contact_time: Option<f64>,
    /// Largest penetration of the safe run [m].
    pub max_penetration: f64,
    /// Largest separation after first contact, safe run [m].
    pub max_separation_after_contact: f64,
    /// Contact losses after first contact, safe run.
    pub contact_losses: usize,
    /// Final penetration of the safe run [m].
    pub final_penetration: f64,
    /// Safe run: `min_t (∫F_extᵀV + V_sat(0))` [J] (≥ 0: passive at the port).
    pub passivity_margin: f64,
    /// `completed` or the failure of the continuous companion run.
    pub companion_run: String,
    /// Relative residual of the port identity, continuous companion run.
    pub port_residual: f64,
    /// Peak contact force of the companion run [N].
    pub companion_peak_contact_force: f64,
    /// Final penetration of the companion run [m].
    pub companion_final_penetration: f64,
}

/// The two runs of one law.
pub(super) struct Outcome<const N: usize> {
    pub(super) law: Law,
    pub(super) safe: Result<Recording<N>, String>,
    pub(super) companion: Result<Recording<N>, String>,
}

fn execute<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    wall: &Wall,
    law: Law,
) -> Result<Outcome<N>, String> {
    let c = runs::controller(law)?;
    let safe_law = SafeController::new(c, setup.limits, setup.period, &robot.arm)
        .map_err(|e| format!("{law}: safety layer: {e}"))?;
    let p = setup.period;
    let safe_cfg = runs::config(&settings(p), Some(p), DURATION, p);
    let (safe, companion) = rayon::join(
        || simulate(robot, wall, &safe_law, &safe_cfg),
        || simulate(robot, wall, &c, &companion_config()),
    );
    Ok(Outcome {
        law,
        safe,
        companion,
    })
}

fn status<const N: usize>(r: &Result<Recording<N>, String>) -> String {
    match r {
        Ok(_) => "completed".into(),
        Err(e) => format!("failed: {e}"),
    }
}

pub(super) fn record<const N: usize>(wall: &Wall, o: &Outcome<N>) -> Record {
    let nan = ContactStats {
        peak_force: f64::NAN,
        max_penetration: f64::NAN,
        max_separation: f64::NAN,
        final_penetration: f64::NAN,
        ..ContactStats::default()
    };
    let s = o.safe.as_ref().map_or(nan, |r| stats(wall, r));
    let c = o.companion.as_ref().map_or(nan, |r| stats(wall, r));
    let margin = o.safe.as_ref().map_or(f64::NAN, |r| {
        let v0 = r.samples.first().map_or(f64::NAN, |s| s.lyapunov);
        r.samples
            .iter()
            .map(|s| s.port_work + v0)
            .fold(f64::INFINITY, f64::min)
    });
    Record {
        controller: o.law.name(),
        safe_run: status(&o.safe),
        peak_contact_force: s.peak_force,
        first_contact_time: s.first_contact,
        max_penetration: s.max_penetration,
        max_separation_after_contact: s.max_separation,
        contact_losses: s.contact_losses,
        final_penetration: s.final_penetration,
        passivity_margin: margin,
        companion_run: status(&o.companion),
        port_residual: o
            .companion
            .as_ref()
            .map_or(f64::NAN, relative_port_residual),
        companion_peak_contact_force: c.peak_force,
        companion_final_penetration: c.final_penetration,
    }
}

/// The Markdown table of the records.
pub fn markdown(records: &[Record]) -> String {
    let mut md = String::from(
        "| controller | safe run | peak contact force [N] | first contact [s] | max penetration [mm] | contact losses | max separation after contact [mm] | final penetration [mm] | passivity margin [J] | port residual (continuous, relative) | continuous: peak force [N] |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mm = |x: f64| sig4(x * 1e3);
    for r in records {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2e} | {} |",
            controller_label(
                CONTROLLERS
                    .iter()
                    .copied()
                    .find(|l| l.name() == r.controller)
                    .unwrap_or(Law::Gic1)
            ),
            r.safe_run,
            sig4(r.peak_contact_force),
            r.first_contact_time
                .map_or("never".into(), |t| format!("{t:.3}")),
            mm(r.max_penetration),
            r.contact_losses,
            mm(r.max_separation_after_contact),
            mm(r.final_penetration),
            sig4(r.passivity_margin),
            r.port_residual,
            sig4(r.companion_peak_contact_force),
        );
    }
    md
}

fn per_controller<const N: usize>(
    outcomes: &[Outcome<N>],
    f: &dyn Fn(&Sample<N>) -> f64,
    companion: bool,
) -> Vec<Series> {
    outcomes
        .iter()
        .filter_map(|o| {
            let rec = if companion { &o.companion } else { &o.safe };
            rec.as_ref().ok().map(|r| {
                Series::line(
                    controller_label(o.law),
                    Style::of_controller(o.law),
                    r.samples.iter().map(|s| (s.t, f(s))).collect(),
                )
            })
        })
        .collect()
}

fn panel(title: String, y_label: &str, series: Vec<Series>, legend: Legend) -> Panel {
    Panel {
        title,
        x_label: "time t [s]".into(),
        y_label: y_label.into(),
        series,
        legend,
        y_range: None,
    }
}

fn lyapunov_panels<const N: usize>(outcomes: &[Outcome<N>]) -> Vec<Panel> {
    outcomes
        .iter()
        .filter_map(|o| {
            let r = o.companion.as_ref().ok()?;
            let v0 = r.samples.first()?.lyapunov;
            let line = |label: &str, k: u8, f: &dyn Fn(&Sample<N>) -> f64| {
                Series::line(
                    label,
                    Style::Palette(k),
                    r.samples.iter().map(|s| (s.t, f(s))).collect(),
                )
            };
            let top = r
                .samples
                .iter()
                .map(|s| s.lyapunov.max(s.dissipated).max(s.port_work_error.abs()))
                .filter(|x| x.is_finite())
                .fold(v0.abs(), f64::max);
            let mut p = panel(
                format!(
                    "{}, continuous control: port identity terms",
                    controller_label(o.law)
                ),
                "energy [J]",
                vec![
                    line("V", 0, &|s| s.lyapunov),
                    line("∫e_VᵀK_d e_V", 1, &|s| s.dissipated),
                    line("∫(V − V*_d)ᵀF_ext", 2, &|s| s.port_work_error),
                    line(
                        "V(0) − ∫e_VᵀK_d e_V + ∫(V − V*_d)ᵀF_ext",
                        3,
                        &|s| v0 - s.dissipated + s.port_work_error,
                    ),
                ],
                Legend::UpperRight,
            );
            // Headroom above the curves for the legend.
            p.y_range = Some((-0.05 * top, 1.8 * top));
            Some(p)
        })
        .collect()
}

/// The wall case: runs, `contact.json`, its panels; returns the Markdown,
/// the failed runs and the number of runs.
pub fn run<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    out: &mut Staging,
) -> Result<(String, Vec<String>, usize), Failure> {
    let wall = setup::wall(&robot.arm, &robot.case).map_err(Failure::Run)?;
    let p0 = *robot.arm.forward_kinematics(&robot.case.q0).translation();
    let pd = robot.case.target_position;
    let v = |x: Vector3<f64>| format!("({:.4}, {:.4}, {:.4})", x.x, x.y, x.z);
    let period = setup.period;
    let s = settings(period);
    let layer = "new";
    let limits = setup.limits_name;
    let arm_arg = ", &arm";
    let header = format!(
        "# Contact with a stiff wall (`gic contact`)\n\n\
         - Scenario: the paper's regulation case (target position, rotation error π − 0.01, from q0 at rest, {DURATION} s) \
         on the {} model ({} joints, {}), the paper's gains, with a wall in the way.\n\
         - Wall: start position p0 = {} m, target p_d = {} m ({} mm away); the plane passes {} mm from p0 toward p_d, \
         normal toward the start, stiffness {:e} N/m, damping {} N·s/m (unilateral: λ = max(0, kδ + cδ̇) while δ > 0).\n\
         - safe run: `SafeController::{layer}(law, {limits}, {period}{arm_arg})`, torque held for {} ms, Dormand–Prince 5(4) rtol {:e}, atol {:e}, \
         every command recorded. Contact columns and the passivity margin min_t(∫F_extᵀV + V_sat(0)) are from this run.\n\
         - Port residual: the plain law with continuous control (rtol = atol = {:e}), max over samples of \
         |V(t) − V(0) + ∫e_VᵀK_d e_V − ∫(V − V*_d)ᵀF_ext| relative to the largest of V(0), max|∫e_VᵀK_d e_V| and max|∫(V − V*_d)ᵀF_ext|; \
         rounding level for GIC-1 and GIC-2*, the integral of the extra term ξᵀK(𝓑 − I)e_V for the published GIC-2.\n\
         - Rebound: contact losses (contact → free space after the first contact) and the largest distance from the wall after the first contact.\n",
        robot.name,
        N,
        robot.origin,
        v(p0),
        v(pd),
        sig4((pd - p0).norm() * 1e3),
        WALL_OFFSET * 1e3,
        WALL_STIFFNESS,
        WALL_DAMPING,
        period * 1e3,
        s.rtol,
        s.atol,
        COMPANION_TOL,
    );
    print!("{header}");
    let outcomes: Vec<Outcome<N>> = CONTROLLERS
        .par_iter()
        .map(|&law| execute(robot, setup, &wall, law))
        .collect::<Result<_, _>>()
        .map_err(Failure::Run)?;
    let records: Vec<Record> = outcomes.iter().map(|o| record(&wall, o)).collect();
    let table = markdown(&records);
    let md = format!("{header}\n{table}");
    crate::outdir::write(out, "contact.json", to_json_lines(&records).as_bytes())?;

    let mut force_panels = vec![
        panel(
            format!("contact force, safe ({} Hz)", (1.0 / period).round()),
            "‖F_ext‖ [N]",
            per_controller(&outcomes, &force, false),
            Legend::UpperRight,
        ),
        panel(
            "contact force, plain, continuous control".into(),
            "‖F_ext‖ [N]",
            per_controller(&outcomes, &force, true),
            Legend::UpperRight,
        ),
    ];
    let pen = |s: &Sample<N>| wall.penetration(s.pose.translation()) * 1e3;
    let mut pen_panels = vec![
        panel(
            format!("penetration, safe ({} Hz)", (1.0 / period).round()),
            "δ [mm] (< 0: off the wall)",
            per_controller(&outcomes, &pen, false),
            Legend::LowerRight,
        ),
        panel(
            "penetration, plain, continuous control".into(),
            "δ [mm] (< 0: off the wall)",
            per_controller(&outcomes, &pen, true),
            Legend::LowerRight,
        ),
    ];
    // The safe and the plain panels are compared: one scale each.
    plot::share_y(&mut force_panels);
    plot::share_y(&mut pen_panels);
    for (name, panels, cols, size) in [
        ("contact_force.svg", force_panels, 2, (640, 380)),
        ("contact_penetration.svg", pen_panels, 2, (640, 380)),
        (
            "contact_lyapunov.svg",
            lyapunov_panels(&outcomes),
            1,
            (900, 320),
        ),
    ] {
        let path = out.path(name);
        plot::write_svg(&path, &panels, cols, size).map_err(Failure::Io)?;
    }
    print!("\n{table}");
    let mut failed = Vec::new();
    for o in &outcomes {
        for (what, r) in [("safe", &o.safe), ("continuous companion", &o.companion)] {
            if let Err(e) = r {
                failed.push(format!("{} {what} run: {e}", o.law));
            }
        }
    }
    Ok((md, failed, 2 * outcomes.len()))
}
