use gic::control::{ControlError, Limits, SafeController};
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
fn show<const N: usize>(name: &str, arm: &SerialArm<N>, limits: Limits<N>, h: f64) {
    for (lname, c) in gic::sim::paper::controllers().unwrap() {
        match SafeController::new(c, limits, h, arm) {
            Ok(s) => println!("{name} {lname} h={h}: ok c={:.3}", s.stiffness_scale()),
            Err(ControlError::ArmTooLight { damping_scale, armature, period, joint }) => println!("{name} {lname} h={h}: s_min {damping_scale:.4} joint {joint} arm {armature:.3e} period {period:.3e}"),
            Err(e) => println!("{name}: {e}"),
        }
    }
}
fn main() {
    let u = SerialArm::ur5e();
    for h in [0.001, 0.002] {
        show(
            "ur5e+0.1",
            &u.clone().with_armature(&SVector::repeat(0.1)),
            Limits::ur5e(),
            h,
        );
        show("ur5e bare", &u, Limits::ur5e(), h);
        show("seo2024", &SerialArm::ur5e_seo2024(), Limits::ur5e(), h);
    }
    let xml = include_str!("../tests/data/panda.urdf");
    let p = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8").unwrap();
    let l = Limits::from_arm(&p).unwrap();
    for h in [0.001, 0.002] {
        show(
            "panda+0.1",
            &p.clone().with_armature(&SVector::repeat(0.1)),
            l,
            h,
        );
        show("panda bare", &p, l, h);
    }
}
