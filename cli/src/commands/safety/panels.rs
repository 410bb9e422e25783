//! The SVG panels: errors, torques, speeds and the tank's weights.

use super::bench::*;
use super::setup::*;
use crate::args::Law;
use crate::format::{controller_label, sig4, CONTROLLERS};
use crate::plot::{clip_y, Kind, Legend, Panel, Series, Style};

// ===================================================================== //
// Plots.
// ===================================================================== //

/// The outcome of one run.
pub(super) fn outcome(
    outcomes: &[Outcome],
    case: usize,
    controller: Law,
    variant: Variant,
) -> Option<&Outcome> {
    outcomes
        .iter()
        .find(|o| o.job.case == case && o.job.controller == controller && o.job.variant == variant)
}

/// Two horizontal lines at `±level` (or one at `level` if `symmetric` is
/// false) over `[0, t_end]`, one legend entry.
pub(super) fn level_lines(label: String, level: f64, t_end: f64, symmetric: bool) -> Series {
    let mut segments = vec![vec![(0.0, level), (t_end, level)]];
    if symmetric {
        segments.push(vec![(0.0, -level), (t_end, -level)]);
    }
    Series {
        label,
        style: Style::Limit,
        segments,
        kind: Kind::Line,
    }
}

/// A vertical line at the time a run stopped, spanning `[lo, hi]`.
pub(super) fn stop_marker(o: Option<&Outcome>, lo: f64, hi: f64) -> Option<Series> {
    let o = o?;
    let stop = o.row.stop.as_ref()?;
    let label = match (stop.kind, stop.crossing) {
        ("diverged_torque", Some((j, v))) => {
            format!(
                "{} stopped: J{} command {} N·m",
                o.job.variant.name(),
                j + 1,
                sig4(v)
            )
        }
        ("diverged_joint_speed", Some((j, v))) => {
            format!(
                "{} stopped: J{} speed {} rad/s",
                o.job.variant.name(),
                j + 1,
                sig4(v)
            )
        }
        (kind, _) => format!("{} stopped: {kind}", o.job.variant.name()),
    };
    Some(Series::line(
        label,
        Style::Reference,
        vec![(stop.t, lo), (stop.t, hi)],
    ))
}

/// Rotation and position error of the three laws, one row of panels per
/// controller (small multiples).
pub(super) fn error_panels(case: usize, c: &Case, outcomes: &[Outcome]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for law in CONTROLLERS {
        for (what, unit, tol, f) in [
            (
                "rotation error",
                "[rad]",
                SETTLE_ROTATION,
                (|k: &Coarse| k.rotation_error) as fn(&Coarse) -> f64,
            ),
            (
                "position error ‖p − p_d‖",
                "[mm]",
                SETTLE_POSITION * 1e3,
                |k: &Coarse| k.position_error * 1e3,
            ),
        ] {
            let mut series = Vec::new();
            let mut hi = tol;
            for v in Variant::ALL {
                let Some(o) = outcome(outcomes, case, law, v) else {
                    continue;
                };
                let pts: Vec<(f64, f64)> = o.coarse.iter().map(|k| (k.t, f(k))).collect();
                hi = pts
                    .iter()
                    .map(|p| p.1)
                    .filter(|y| y.is_finite())
                    .fold(hi, f64::max);
                let (style, label) = v.style();
                series.push(Series::line(label, style, pts));
            }
            series.push(level_lines(
                format!("settle tolerance {tol} {}", unit.trim_matches(['[', ']'])),
                tol,
                c.duration,
                false,
            ));
            for v in Variant::ALL {
                series.extend(stop_marker(outcome(outcomes, case, law, v), 0.0, hi));
            }
            panels.push(Panel {
                title: format!("{}, {}: {what}", c.short, controller_label(law)),
                x_label: "time t [s]".into(),
                y_label: format!("{what} {unit}"),
                series,
                legend: Legend::UpperRight,
                y_range: Some((-0.02 * hi, 1.05 * hi)),
            });
        }
    }
    panels
}

/// Per-joint curves of a [`PLOTTED`] run, clipped to `±clip`.
pub(super) fn joint_series(o: Option<&Outcome>, clip: f64, x: fn(&Dense) -> &[f64]) -> Vec<Series> {
    let Some(o) = o else { return Vec::new() };
    let n = o.joints.first().map_or(0, |d| x(d).len());
    (0..n)
        .map(|j| Series {
            label: format!("J{}", j + 1),
            style: Style::Palette(j as u8),
            segments: clip_y(
                &o.joints.iter().map(|d| (d.t, x(d)[j])).collect::<Vec<_>>(),
                -clip,
                clip,
            ),
            kind: Kind::Line,
        })
        .collect()
}

pub(super) fn run_title(c: &Case, o: Option<&Outcome>, v: Variant) -> String {
    let head = format!("{}, {} {}", c.short, controller_label(PLOTTED), v.name());
    match o.and_then(|o| o.row.stop.as_ref()) {
        Some(s) => format!("{head} (stopped at {:.2} s)", s.t),
        None => head,
    }
}

/// Commanded torque or joint speed over its limit, per joint, of [`PLOTTED`]
/// under the three laws, with ±1; the axis spans `±clip`.
pub(super) fn joint_panels(
    case: usize,
    c: &Case,
    outcomes: &[Outcome],
    what: &str,
    clip: f64,
    x: fn(&Dense) -> &[f64],
) -> Vec<Panel> {
    Variant::ALL
        .iter()
        .map(|&v| {
            let o = outcome(outcomes, case, PLOTTED, v);
            let mut series = joint_series(o, clip, x);
            series.push(level_lines("limit ±1".into(), 1.0, c.duration, true));
            series.extend(stop_marker(o, -clip, clip));
            Panel {
                title: run_title(c, o, v),
                x_label: "time t [s]".into(),
                y_label: format!("{what} [–], clipped at ±{clip}"),
                series,
                legend: Legend::UpperRight,
                y_range: Some((-clip, clip)),
            }
        })
        .collect()
}

/// The safe runs' tank level, tank weight and feed-forward weight, per
/// controller.
pub(super) fn weight_panels(case: usize, c: &Case, outcomes: &[Outcome]) -> Vec<Panel> {
    let per_controller = |f: fn((f64, f64, f64)) -> f64| -> Vec<Series> {
        CONTROLLERS
            .iter()
            .filter_map(|law| outcome(outcomes, case, *law, Variant::Safe))
            .map(|o| {
                Series::line(
                    controller_label(o.job.controller),
                    Style::of_controller(o.job.controller),
                    o.coarse
                        .iter()
                        .filter_map(|k| k.tank.map(|w| (k.t, f(w))))
                        .collect(),
                )
            })
            .collect()
    };
    let tank = per_controller(|w| w.0);
    let top = tank
        .iter()
        .flat_map(|s| s.segments.iter().flatten().map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold(gic::control::DEFAULT_TANK_RESERVE, f64::max);
    let low = gic::control::TANK_LOW_SHARE * gic::control::DEFAULT_TANK_RESERVE;
    let mut tank = tank;
    tank.push(level_lines(
        format!("blend toward the passive law below {low} J"),
        low,
        c.duration,
        false,
    ));
    vec![
        Panel {
            title: format!("{}, safe: tank level T", c.short),
            x_label: "time t [s]".into(),
            y_label: "T [J]".into(),
            series: tank,
            legend: Legend::UpperRight,
            y_range: Some((-0.02 * top, 1.3 * top)),
        },
        Panel {
            title: format!(
                "{}, safe: tank weight α (1: governed torque, 0: passive law)",
                c.short
            ),
            x_label: "time t [s]".into(),
            y_label: "α [–]".into(),
            series: per_controller(|w| w.1),
            legend: Legend::LowerRight,
            y_range: Some((-0.05, 1.05)),
        },
        Panel {
            title: format!("{}, safe: feed-forward weight w", c.short),
            x_label: "time t [s]".into(),
            y_label: "w [–]".into(),
            series: per_controller(|w| w.2),
            legend: Legend::LowerRight,
            y_range: Some((-0.05, 1.05)),
        },
    ]
}
