use gic::nalgebra::{SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::{paper, Plant, PlantState, Trajectory};
use std::f64::consts::PI;
fn main() {
    let xml = include_str!("../tests/data/panda.urdf");
    let arm0 = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8").unwrap();
    let model = arm0.clone().with_armature(&SVector::repeat(0.1));
    let (lo, hi, _, _) = arm0.limit_arrays().unwrap();
    let laws = paper::controllers().unwrap();
    let ready = [
        0.0,
        -PI / 4.0,
        0.0,
        -3.0 * PI / 4.0,
        0.0,
        PI / 2.0,
        PI / 4.0,
    ];
    let mut cands = vec![];
    for d6 in [0.0, 0.4, 0.8] {
        for d7 in [-0.6, 0.0, 0.6] {
            for d5 in [-0.5, 0.0, 0.5] {
                for d1 in [0.0, 0.5] {
                    let mut q = ready;
                    q[5] += d6;
                    q[6] += d7;
                    q[4] += d5;
                    q[0] += d1;
                    cands.push(q);
                }
            }
        }
    }
    let offsets = [Vector3::new(0.1, 0.2, -0.1)];
    for q0a in cands {
        let q0 = SVector::<f64, 7>::from(q0a);
        for off in offsets {
            let base = paper::Case::with_offset(&model, q0, off);
            let mut worst: f64 = 1e9;
            let mut ok = true;
            for angle in [1.0, 2.0, PI - 0.01] {
                let case = base.with_rotation_angle(angle);
                let trs: Vec<Box<dyn Trajectory>> = if angle > 3.0 {
                    vec![
                        Box::new(case.regulation(&model)),
                        Box::new(case.tracking(&model)),
                    ]
                } else {
                    vec![Box::new(case.regulation(&model))]
                };
                for tr in &trs {
                    for (_, c) in &laws {
                        let plant = Plant::new(&model);
                        let mut s = PlantState {
                            t: 0.0,
                            q: q0,
                            qd: SVector::zeros(),
                        };
                        for k in 0..8000 {
                            let d = tr.desired(k as f64 * 1e-3);
                            let tau = c
                                .torque(&model, &s.q, &s.qd, &d)
                                .unwrap_or_else(|_| model.gravity(&s.q));
                            if plant.step(&mut s, &tau, 1e-3).is_err() {
                                ok = false;
                                break;
                            }
                            for i in 0..7 {
                                worst = worst.min(s.q[i] - lo[i]).min(hi[i] - s.q[i]);
                            }
                        }
                        let d = tr.desired(8.0);
                        let g = model.forward_kinematics(&s.q);
                        let ep = (g.translation() - d.pose.translation()).norm();
                        let er =
                            gic::so3::log(&(d.pose.rotation().inverse() * g.rotation())).norm();
                        if !(ep < 5e-3 && er < 0.05) {
                            ok = false;
                        }
                    }
                }
            }
            if ok && worst > 0.05 {
                println!(
                    "q0 {:?} off {:?}: margin {:.3}",
                    q0a.map(|x| (x * 1000.0f64).round() / 1000.0),
                    off.as_slice(),
                    worst
                );
            }
        }
    }
}
