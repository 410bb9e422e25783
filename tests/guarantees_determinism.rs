//! Determinism: the same inputs give bit-identical outputs on repeated
//! calls, on fresh threads and in fresh processes; a few outputs are pinned
//! to values that follow exactly from the formulas (every term zero or one);
//! and the numeric core calls elementary functions only through `libm`, so
//! std and no_std builds share them.

use std::fmt::Write as _;

use gic::control::{Controller, Desired, Potential};
use gic::lie::series;
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use gic::sim::{paper, simulate_arm, ControlTiming, Integrator, SimConfig};
use gic::so3;
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

/// A small deterministic generator (SplitMix64), so the inputs are the same
/// in every process.
struct Mix(u64);

impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−a, a].
    fn uniform(&mut self, a: f64) -> f64 {
        a * (2.0 * (self.next() >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    }
    /// Every 7th draw is a special value.
    fn value(&mut self, a: f64) -> f64 {
        const SPECIAL: [f64; 7] = [f64::NAN, f64::INFINITY, -0.0, 5e-324, 1e300, 1e-12, 0.0];
        let k = self.next() % 7;
        if k == 0 {
            SPECIAL[(self.next() % 7) as usize]
        } else {
            self.uniform(a)
        }
    }
    fn v3(&mut self, a: f64) -> Vector3<f64> {
        Vector3::new(self.value(a), self.value(a), self.value(a))
    }
    fn v6(&mut self, a: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| self.value(a))
    }
}

fn put(out: &mut Vec<u64>, xs: &[f64]) {
    out.extend(xs.iter().map(|x| x.to_bits()));
}

/// The bits of every public numeric output over a fixed set of inputs.
fn fingerprint() -> Vec<u64> {
    let mut rng = Mix(0x5EED);
    let mut out = Vec::new();
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let generic = SerialArm::ur5e().without_closed_form();
    let ctrls = paper::controllers().unwrap();
    for _ in 0..200 {
        let psi = rng.v3(3.0);
        let xi = rng.v6(3.0);
        let r = so3::exp(&rng.v3(3.0));
        let g = Pose::new(r, rng.v3(2.0));
        let gd = se3::exp(&rng.v6(1.0));
        put(&mut out, so3::exp(&psi).matrix().as_slice());
        put(&mut out, so3::log(&r).as_slice());
        put(&mut out, so3::left_jacobian(&psi).as_slice());
        put(&mut out, so3::left_jacobian_inv(&psi).as_slice());
        put(&mut out, se3::log(&g).as_slice());
        put(&mut out, se3::bernoulli(&xi).as_slice());
        put(&mut out, se3::adjoint(&g).as_slice());
        let e = se3::exp(&xi);
        put(&mut out, e.rotation().matrix().as_slice());
        put(&mut out, e.translation().as_slice());
        if let Ok(p) =
            so3::project_to_rotation(&(r.matrix() + Matrix3::from_fn(|_, _| rng.uniform(0.1))))
        {
            put(&mut out, p.matrix().as_slice());
        }
        let t = rng.value(4.0);
        put(
            &mut out,
            &[
                series::sinc(t),
                series::one_minus_alpha_over_sq(t),
                series::bernoulli_quartic(t),
                series::theta_minus_sin_over_cube(t),
            ],
        );
        let q = Vector6::from_fn(|_, _| rng.uniform(3.0));
        let qd = rng.v6(1.0);
        for a in [&arm, &generic] {
            let (pose, j, jd) = a.kinematics_and_derivative(&q, &qd);
            put(&mut out, pose.rotation().matrix().as_slice());
            put(&mut out, j.as_slice());
            put(&mut out, jd.as_slice());
            put(&mut out, a.mass_matrix(&q).as_slice());
            put(&mut out, a.inverse_dynamics(&q, &qd, &qd).as_slice());
            put(&mut out, a.coriolis_matrix(&q, &qd).as_slice());
        }
        let d = Desired {
            pose: gd,
            velocity: rng.v6(0.5),
            acceleration: rng.v6(0.5),
            wrench: Default::default(),
        };
        for (_, c) in &ctrls {
            match c.step(&arm, &q, &qd, &d) {
                Ok(s) => put(&mut out, s.tau.as_slice()),
                Err(e) => out.push(format!("{e:?}").len() as u64),
            }
            if let Ok(v) = c.lyapunov(&arm, &q, &qd, &d) {
                put(&mut out, &[v]);
            }
        }
    }
    // A short closed-loop run (integrator, trajectory, recording).
    let cfg = SimConfig {
        duration: 0.02,
        integrator: Integrator::DormandPrince {
            rtol: 1e-8,
            atol: 1e-10,
        },
        timing: ControlTiming::ZeroOrderHold { period: 1e-3 },
        sample_period: 0.01,
    };
    let rec = simulate_arm(
        &arm,
        &ctrls[2].1,
        &paper::tracking_trajectory(&arm),
        &paper::q0(),
        &Vector6::zeros(),
        &cfg,
    )
    .unwrap();
    for s in &rec.samples {
        put(&mut out, s.q.as_slice());
        put(&mut out, s.tau.as_slice());
        put(&mut out, &[s.lyapunov, s.dissipated]);
    }
    out
}

fn hex(fp: &[u64]) -> String {
    // FNV-1a over the bits: a short line to pass between processes.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in fp {
        for b in w.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    let mut s = String::new();
    write!(s, "{h:016x}:{}", fp.len()).unwrap();
    s
}

const CHILD: &str = "GIC_DETERMINISM_CHILD";

/// Repeated calls, four fresh threads and two fresh processes (this test
/// binary re-run with an environment flag) all produce the same bits.
#[test]
fn bit_identical_across_calls_threads_and_processes() {
    let fp = fingerprint();
    if std::env::var_os(CHILD).is_some() {
        println!("FINGERPRINT={}", hex(&fp));
        return;
    }
    assert!(fp.len() > 10_000, "fingerprint too small: {}", fp.len());
    assert_eq!(fingerprint(), fp, "second call differs");
    let threads: Vec<_> = (0..4).map(|_| std::thread::spawn(fingerprint)).collect();
    for t in threads {
        assert!(t.join().unwrap() == fp, "a fresh thread differs");
    }
    let exe = std::env::current_exe().unwrap();
    // The test's name in its binary: its module path without the crate.
    let name = match module_path!().split_once("::") {
        Some((_, module)) => format!("{module}::bit_identical_across_calls_threads_and_processes"),
        None => "bit_identical_across_calls_threads_and_processes".to_string(),
    };
    for _ in 0..2 {
        let out = std::process::Command::new(&exe)
            .args(["--exact", name.as_str(), "--nocapture", "--test-threads=1"])
            .env(CHILD, "1")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text
            .split("FINGERPRINT=")
            .nth(1)
            .and_then(|rest| rest.split_whitespace().next())
            .unwrap_or_else(|| panic!("child printed no fingerprint: {text}"));
        assert_eq!(line, hex(&fp), "a fresh process differs");
    }
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// Values that follow exactly from the formulas: at zero every series is
/// its constant term and every product with ψ vanishes.
#[test]
fn pinned_identities_at_zero() {
    let z3 = Vector3::zeros();
    let z6 = Vector6::zeros();
    let i3 = bits(Matrix3::<f64>::identity().as_slice());
    let i6 = bits(Matrix6::<f64>::identity().as_slice());
    // exp(0) = I, log(I) = 0, A(0) = A⁻¹(0) = I.
    assert_eq!(bits(so3::exp(&z3).matrix().as_slice()), i3);
    assert_eq!(
        bits(so3::log(&Rotation3::identity()).as_slice()),
        bits(z3.as_slice())
    );
    assert_eq!(bits(so3::left_jacobian(&z3).as_slice()), i3);
    assert_eq!(bits(so3::left_jacobian_inv(&z3).as_slice()), i3);
    // −0.0 is zero too.
    assert_eq!(
        so3::exp(&Vector3::repeat(-0.0)).matrix(),
        &Matrix3::identity()
    );
    // se3: exp(0) = identity, log(identity) = 0, 𝓑(0) = I, Ad_identity = I, ad_0 = 0.
    let e = se3::exp(&z6);
    assert_eq!(bits(e.rotation().matrix().as_slice()), i3);
    assert_eq!(bits(e.translation().as_slice()), bits(z3.as_slice()));
    assert_eq!(
        bits(se3::log(&Pose::identity()).as_slice()),
        bits(z6.as_slice())
    );
    assert_eq!(bits(se3::bernoulli(&z6).as_slice()), i6);
    assert_eq!(bits(se3::bernoulli_series(&z6, 30).as_slice()), i6);
    assert_eq!(bits(se3::adjoint(&Pose::identity()).as_slice()), i6);
    // (ad_0 = 0 up to the sign of zero: `hat` writes −ψ_z as −0.0.)
    assert_eq!(se3::ad(&z6), Matrix6::zeros());
    // Series constants: 1, ½, 1/6, 1/12, −1/720 (each the correctly rounded f64).
    assert_eq!(series::sinc(0.0).to_bits(), 1f64.to_bits());
    assert_eq!(
        series::one_minus_cos_over_sq(0.0).to_bits(),
        0.5f64.to_bits()
    );
    assert_eq!(
        series::theta_minus_sin_over_cube(0.0).to_bits(),
        (1.0f64 / 6.0).to_bits()
    );
    assert_eq!(
        series::one_minus_alpha_over_sq(0.0).to_bits(),
        (1.0f64 / 12.0).to_bits()
    );
    assert_eq!(
        series::bernoulli_quartic(0.0).to_bits(),
        (-1.0f64 / 720.0).to_bits()
    );
    assert_eq!(series::log_scale(0.0, 1.0).to_bits(), 2f64.to_bits());
}

/// On target and at rest (`g = g_d`, `q̇ = 0`, `V_d = V̇_d = 0`) every GIC
/// term but gravity is exactly zero: `f_G = 0`, `e_V = 0`, `q̇_r = q̈_r = 0`,
/// so `τ` is bit-for-bit the gravity-compensation pass
/// `inverse_dynamics_ref(q, 0, 0, 0)`, and `V = P = V̇ = 0` exactly.
#[test]
fn pinned_torque_on_target_at_rest() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let z = Vector6::zeros();
    let k = Matrix3::from_diagonal(&Vector3::new(100.0, 120.0, 80.0));
    let kd = Matrix6::identity() * 50.0;
    let ctrls = [
        Controller::new(Potential::lie_group(k, k * 2.0), kd).unwrap(),
        Controller::new(Potential::lie_algebra(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra_exact(k, k * 0.5), kd).unwrap(),
    ];
    for q in [paper::q0(), Vector6::new(-1.0, 0.3, 2.0, -0.7, 1.2, 3.0)] {
        let g = arm.forward_kinematics(&q);
        let d = Desired::at_rest(g);
        let want = arm.inverse_dynamics_ref(&q, &z, &z, &z);
        for c in &ctrls {
            let s = c.step(&arm, &q, &z, &d).unwrap();
            assert_eq!(bits(s.f_g.as_slice()), bits(z.as_slice()));
            assert_eq!(s.e_v, z);
            assert_eq!(s.qd_r, z);
            assert_eq!(s.qdd_r, z);
            assert_eq!(bits(s.tau.as_slice()), bits(want.as_slice()));
            assert_eq!(c.lyapunov(&arm, &q, &z, &d), Ok(0.0));
            assert_eq!(c.dissipation_rate(&arm, &q, &z, &d), Ok(0.0));
            assert_eq!(c.lyapunov_rate(&arm, &q, &z, &d), Ok(0.0));
            assert_eq!(c.potential_energy(&g, &g), 0.0);
            assert_eq!(c.elastic_force(&g, &g), z);
        }
        // Gravity compensation agrees with the other two gravity paths.
        let g1 = arm.gravity(&q);
        let g2 = arm.inverse_dynamics(&q, &z, &z);
        assert!((want - g1).amax() <= 1e-12 * g1.amax() && (want - g2).amax() <= 1e-12 * g1.amax());
    }
}

/// Std and no_std builds share every elementary function: the numeric core
/// (`src/lie`, `src/robot`, `src/control`) calls them through `libm::`,
/// never through `f64` methods (which under std go to the platform's math
/// library). `sqrt` and `abs` are exact IEEE operations in both and allowed.
#[test]
fn core_uses_libm_for_elementary_functions() {
    let forbidden = [
        ".sin(",
        ".cos(",
        ".tan(",
        ".asin(",
        ".acos(",
        ".atan(",
        ".atan2(",
        ".sinh(",
        ".cosh(",
        ".tanh(",
        ".exp(",
        ".exp2(",
        ".exp_m1(",
        ".ln(",
        ".log(",
        ".log2(",
        ".log10(",
        ".ln_1p(",
        ".powf(",
        ".powi(",
        ".cbrt(",
        ".hypot(",
        ".sin_cos(",
        ".mul_add(",
    ];
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut scanned = 0;
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    for dir in ["lie", "robot", "control"] {
        walk(&root.join(dir), &mut files);
    }
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap();
            for f in forbidden {
                assert!(
                    !code.contains(f),
                    "{}:{}: `{f}` uses the platform math library under std",
                    path.display(),
                    n + 1
                );
            }
        }
        scanned += 1;
    }
    assert!(scanned >= 19, "only {scanned} files scanned");
}
