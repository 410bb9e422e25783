use gic::nalgebra::SVector;
use gic::robot::SerialArm;
fn report<const N: usize>(name: &str, arm: &SerialArm<N>, lim: &[f64], vel: &[f64], h: f64) {
    let vals = [-3.14159, -1.5708, 0.0, 1.5708, 2.356];
    let mut worst = [0.0f64; N];
    for i in 0..3125usize {
        let mut q = SVector::<f64, N>::zeros();
        let mut code = i;
        for k in 1..N {
            if k < 6 {
                q[k] = vals[code % 5];
                code /= 5;
            } else {
                q[k] = vals[(i + k) % 5];
            }
        }
        let m = arm.mass_matrix(&q);
        let minv = m.try_inverse().unwrap();
        for j in 0..N {
            worst[j] = worst[j].max(minv[(j, j)]);
        }
    }
    print!("{name} h={h}: ");
    for j in 0..N {
        print!(
            " J{} Minv {:.3e} dv/period {:.3} (v {:.2})",
            j + 1,
            worst[j],
            h * lim[j] * worst[j],
            vel[j]
        );
    }
    println!();
}
fn main() {
    let u = SerialArm::ur5e();
    let l = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];
    let v = [3.1416; 6];
    report(
        "ur5e+0.1",
        &u.clone().with_armature(&SVector::repeat(0.1)),
        &l,
        &v,
        0.002,
    );
    report("ur5e bare", &u, &l, &v, 0.001);
    report("seo2024", &SerialArm::ur5e_seo2024(), &l, &v, 0.002);
    let xml = include_str!("../tests/data/panda.urdf");
    let p = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8").unwrap();
    let (_, _, vel, eff) = p.limit_arrays().unwrap();
    report(
        "panda+0.1",
        &p.clone().with_armature(&SVector::repeat(0.1)),
        &eff,
        &vel,
        0.001,
    );
    report("panda bare", &p, &eff, &vel, 0.001);
}
