// Scratch harness (not committed): plain-clipped vs clip+soft-limiter vs safe layer.
use gic::control::{Controller, Desired, Limits, SafeController};
use gic::nalgebra::{Matrix3, SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::{paper, GravityCompensation, JointRanges, Plant, PlantState, Trajectory};
use std::f64::consts::PI;

#[derive(Clone, Copy)]
enum Kind {
    Plain,
    Clip,
    Safe,
}

struct Run {
    min_tank: f64,
    governed: usize,
    settle: Option<f64>,
    peak_tau: f64,
    peak_speed: f64,
    stops: usize,
    fin_p: f64,
    fin_r: f64,
    fails: usize,
}

#[allow(clippy::too_many_arguments)]
fn run<const N: usize>(
    kind: Kind,
    ctrl: Controller,
    model: &SerialArm<N>,
    truth: &SerialArm<N>,
    believed: &SerialArm<N>,
    limits: &Limits<N>,
    lower: SVector<f64, N>,
    upper: SVector<f64, N>,
    damping: f64,
    h: f64,
    dur: f64,
    traj: &dyn Trajectory,
    q0: SVector<f64, N>,
) -> Run {
    let plant = Plant {
        torque_limits: Some(*limits.torque()),
        gravity_compensation: GravityCompensation::Of(believed),
        joint_damping: SVector::repeat(damping),
        joint_ranges: Some(JointRanges::stops(lower, upper)),
        max_joint_speed: 1e3,
        ..Plant::new(truth)
    };
    let mut safe = match SafeController::new(ctrl, *limits, h, model) {
        Ok(s) => s,
        Err(e) => {
            print!(" refused: {e}");
            SafeController::new_unchecked(ctrl, *limits, h).unwrap()
        }
    };
    let mut s = PlantState {
        t: 0.0,
        q: q0,
        qd: SVector::zeros(),
    };
    let steps = (dur / h).round() as usize;
    let per = (0.01 / h).round() as usize;
    let (mut last_out, mut peak_tau, mut peak_speed, mut stops, mut fails) =
        (0.0f64, 0.0f64, 0.0f64, 0usize, 0usize);
    let (mut fin_p, mut fin_r) = (f64::NAN, f64::NAN);
    let (mut min_tank, mut governed) = (f64::INFINITY, 0usize);
    let tl = limits.torque();
    let vl = limits.joint_speed();
    for k in 0..=steps {
        let t = k as f64 * h;
        let d: Desired = traj.desired(t);
        if k % per == 0 {
            let g = model.forward_kinematics(&s.q);
            let ep = (g.translation() - d.pose.translation()).norm();
            let er = gic::so3::log(&(d.pose.rotation().inverse() * g.rotation())).norm();
            if !(ep <= 5e-3 && er <= 0.05) {
                last_out = t;
            }
            fin_p = ep;
            fin_r = er;
        }
        if k == steps {
            break;
        }
        let tau = match kind {
            Kind::Plain => ctrl.torque(model, &s.q, &s.qd, &d).unwrap_or_else(|_| {
                fails += 1;
                model.gravity(&s.q)
            }),
            Kind::Clip => {
                let t0 = ctrl.torque(model, &s.q, &s.qd, &d).unwrap_or_else(|_| {
                    fails += 1;
                    model.gravity(&s.q)
                });
                let mut out = t0;
                for i in 0..N {
                    let (l, v) = (tl[i], vl[i]);
                    let kv = l / (0.2 * v);
                    let kp = 10.0;
                    let soft = 0.1;
                    let vhi = (-kp * (s.q[i] - (upper[i] - soft))).clamp(-v, v);
                    let vlo = (-kp * (s.q[i] - (lower[i] + soft))).clamp(-v, v);
                    let thi = (-kv * (s.qd[i] - vhi)).clamp(-l, l);
                    let tlo = (-kv * (s.qd[i] - vlo)).clamp(-l, l);
                    out[i] = t0[i].clamp(tlo.min(thi), thi.max(tlo));
                }
                out
            }
            Kind::Safe => match safe.step(model, &s.q, &s.qd, &d) {
                Ok(st) => {
                    min_tank = min_tank.min(st.tank);
                    governed += st.governed as usize;
                    st.tau
                }
                Err(_) => {
                    fails += 1;
                    model.gravity(&s.q)
                }
            },
        };
        for i in 0..N {
            peak_tau = peak_tau.max(tau[i].abs() / tl[i]);
            peak_speed = peak_speed.max(s.qd[i].abs() / vl[i]);
        }
        let sent = tau - model.gravity(&s.q);
        match plant.step(&mut s, &sent, h) {
            Ok(st) => stops += st.stopped.iter().filter(|x| **x).count(),
            Err(e) => {
                println!("  plant error {e}");
                return Run {
                    min_tank,
                    governed,
                    settle: None,
                    peak_tau,
                    peak_speed,
                    stops,
                    fin_p: f64::NAN,
                    fin_r: f64::NAN,
                    fails,
                };
            }
        }
    }
    if std::env::var("SHOWQ").is_ok() {
        println!();
        println!(
            "    final q {:?}",
            s.q.as_slice()
                .iter()
                .map(|x| (x * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        );
    }
    Run {
        min_tank,
        governed,
        settle: (last_out < dur - 0.5).then_some(last_out + 0.01),
        peak_tau,
        peak_speed,
        stops,
        fin_p,
        fin_r,
        fails,
    }
}

fn show(name: &str, r: &Run) {
    print!(
        " | {name} {:>5} τ{:.2} q̇{:.2} st{} {:.0e}m {:.0e}r{}",
        r.settle.map_or("never".into(), |t| format!("{t:.2}")),
        r.peak_tau,
        r.peak_speed,
        r.stops,
        r.fin_p,
        r.fin_r,
        if r.min_tank.is_finite() {
            format!(" T{:.1} g{}", r.min_tank, r.governed)
        } else {
            String::new()
        }
    );
    if name == "safe" {
        println!();
    }
}

fn main() {
    let laws = paper::controllers().unwrap();
    let which: Vec<String> = std::env::args().skip(1).collect();
    let dur = 8.0;
    let damping: f64 = std::env::var("DAMP")
        .ok()
        .and_then(|x| x.parse().ok())
        .unwrap_or(0.0);
    let iscale: f64 = std::env::var("ISCALE")
        .ok()
        .and_then(|x| x.parse().ok())
        .unwrap_or(1.0);
    let payload: f64 = std::env::var("PAYLOAD")
        .ok()
        .and_then(|x| x.parse().ok())
        .unwrap_or(0.0);
    if which.is_empty() || which.iter().any(|w| w == "ur5e") {
        let model = SerialArm::ur5e().with_armature(&SVector::repeat(0.1));
        let believed = model.clone().with_inertia_scale(iscale).unwrap();
        let truth = if payload > 0.0 {
            believed
                .clone()
                .with_payload(
                    payload,
                    Vector3::new(0.0, 0.0, 0.05),
                    Matrix3::identity() * 1e-3,
                )
                .unwrap()
        } else {
            believed.clone()
        };
        let limits = Limits::ur5e();
        let limits = if std::env::var("NORANGE").is_ok() {
            Limits::new(*limits.torque(), *limits.joint_speed()).unwrap()
        } else {
            limits
        };
        let mut lower = SVector::<f64, 6>::repeat(-2.0 * PI);
        let mut upper = SVector::<f64, 6>::repeat(2.0 * PI);
        lower[2] = -PI;
        upper[2] = PI;
        for (case, tr) in [
            (
                "regulation",
                Box::new(paper::regulation(&model)) as Box<dyn Trajectory>,
            ),
            ("tracking", Box::new(paper::tracking_trajectory(&model))),
        ] {
            for (name, c) in &laws {
                print!("UR5e {case} {name}");
                for (k, kn) in [
                    (Kind::Plain, "plain"),
                    (Kind::Clip, "clip"),
                    (Kind::Safe, "safe"),
                ] {
                    let r = run(
                        k,
                        *c,
                        &model,
                        &truth,
                        &believed,
                        &limits,
                        lower,
                        upper,
                        damping,
                        0.002,
                        dur,
                        tr.as_ref(),
                        paper::q0(),
                    );
                    show(kn, &r);
                }
            }
        }
    }
    if which.is_empty() || which.iter().any(|w| w == "panda") {
        let xml = include_str!("../tests/data/panda.urdf");
        let arm0 = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8").unwrap();
        let arm_val: f64 = std::env::var("ARM")
            .ok()
            .and_then(|x| x.parse().ok())
            .unwrap_or(0.1);
        let model = arm0.clone().with_armature(&SVector::repeat(arm_val));
        let believed = model.clone().with_inertia_scale(iscale).unwrap();
        let truth = if payload > 0.0 {
            believed
                .clone()
                .with_payload(
                    payload,
                    Vector3::new(0.0, 0.0, 0.05),
                    Matrix3::identity() * 1e-3,
                )
                .unwrap()
        } else {
            believed.clone()
        };
        let (lo, hi, vel, eff) = arm0.limit_arrays().unwrap();
        let limits = Limits::from_arm(&arm0).unwrap();
        let _ = (eff, vel);
        let ready = SVector::<f64, 7>::from([
            0.0,
            -PI / 4.0,
            0.0,
            -3.0 * PI / 4.0,
            0.0,
            PI / 2.0,
            PI / 4.0,
        ]);
        let base = paper::Case::with_offset(&model, ready, Vector3::new(0.1, 0.2, -0.1));
        for angle in [1.0, 2.0, PI - 0.01] {
            let case = base.with_rotation_angle(angle);
            let tr = case.regulation(&model);
            for (name, c) in &laws {
                print!("Panda reg {angle:.2} {name}");
                for (k, kn) in [
                    (Kind::Plain, "plain"),
                    (Kind::Clip, "clip"),
                    (Kind::Safe, "safe"),
                ] {
                    let r = run(
                        k,
                        *c,
                        &model,
                        &truth,
                        &believed,
                        &limits,
                        SVector::from(lo),
                        SVector::from(hi),
                        damping,
                        0.001,
                        dur,
                        &tr,
                        ready,
                    );
                    show(kn, &r);
                }
            }
        }
        let tr = base.tracking(&model);
        for (name, c) in &laws {
            print!("Panda tracking {name}");
            for (k, kn) in [
                (Kind::Plain, "plain"),
                (Kind::Clip, "clip"),
                (Kind::Safe, "safe"),
            ] {
                let r = run(
                    k,
                    *c,
                    &model,
                    &truth,
                    &believed,
                    &limits,
                    SVector::from(lo),
                    SVector::from(hi),
                    damping,
                    0.001,
                    dur,
                    &tr,
                    ready,
                );
                show(kn, &r);
            }
        }
    }
}
