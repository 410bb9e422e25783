"""Speed from Python, in one run: µs per call of ``SafeController.step`` and
``Controller.torque`` (GIC-1) through the binding, beside the Rust criterion
figures of the same steps and beside the same GIC-1 step composed in Python
from Pinocchio's Python bindings (``pin``) and NumPy.

    python python/bench.py              # runs `cargo bench` for the Rust figures first
    python python/bench.py --no-rust    # Python and Pinocchio only
    python python/bench.py --callgrind  # also instructions per call under valgrind

The inputs follow benches/control.rs: the UR5e link table
(``Arm.ur5e()``), a pool of 256 random states (q ∈ [−3, 3]⁶ away from the
elbow and wrist singularities, q̇ ∈ [−1, 1]⁶), moving targets (random pose
error, V_d and V̇_d ∈ [−0.5, 0.5]⁶, so the feed-forward is live), the safe
step with ``Limits.ur5e()`` at 1 ms. The Pinocchio model is
``tests/data/ur5e_dh.urdf`` (the same table as a URDF); its step is checked
against gic's torque on the whole pool before it is timed.

Each Python entry is timed in rounds (one pass over the pool per round,
entries interleaved so load affects all alike) and the median per-call time
of the rounds is printed. ``--callgrind`` adds a load-independent figure:
instructions per call of each entry under valgrind (one and five passes
over the pool, the difference per call), beside the Rust steps' counts from
``examples/step_profile.rs``. Targets (issue 18): the safe step from Python
within 2 µs of the Rust step, and at least 10× faster than the Pinocchio +
NumPy composition.
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import gic

REPO = pathlib.Path(__file__).resolve().parents[1]
POOL = 256


def pool(arm, rng):
    states = []
    while len(states) < POOL:
        q = rng.uniform(-3.0, 3.0, 6)
        if abs(q[4]) < 0.2 or abs(q[2]) < 0.2:
            continue
        pose = arm.forward_kinematics(q) * gic.se3.exp(rng.uniform(-0.5, 0.5, 6)).inverse()
        states.append((q, rng.uniform(-1.0, 1.0, 6), pose, rng.uniform(-0.5, 0.5, 6), rng.uniform(-0.5, 0.5, 6)))
    return states


def rust_figures():
    """Criterion medians (µs) of control/gic1_step and
    control/safe_gic1_step_target_jump (SafeController::step on unrelated
    targets, as the pool below gives the binding's step)."""
    names = ["gic1_step", "safe_gic1_step_target_jump"]
    cmd = ["cargo", "bench", "--bench", "control", "--", "--warm-up-time", "1", "--measurement-time", "3",
           f"^control/({'|'.join(names)})$"]
    print("running:", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=REPO, check=True, stdout=subprocess.DEVNULL)
    out = {}
    for n in names:
        est = json.loads((REPO / "target" / "criterion" / "control" / n / "new" / "estimates.json").read_text())
        out[n] = est["median"]["point_estimate"] / 1000.0
    return out


# --- The GIC-1 step composed from Pinocchio and NumPy ----------------------


def hat(w):
    x, y, z = w.tolist()
    return np.array(((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0)))


def vee(m):
    return np.array((m[2, 1], m[0, 2], m[1, 0]))


def adjoint(r, p):
    """Ad_g = [[R, p̂R], [0, R]] (translation first)."""
    a = np.zeros((6, 6))
    a[:3, :3] = r
    a[:3, 3:] = hat(p) @ r
    a[3:, 3:] = r
    return a


def ad(v):
    """ad_V = [[ω̂, v̂], [0, ω̂]]."""
    a = np.zeros((6, 6))
    w = hat(v[3:])
    a[:3, :3] = w
    a[:3, 3:] = hat(v[:3])
    a[3:, 3:] = w
    return a


class PinocchioGic1:
    """τ = M q̈_r + C q̇_r + G − J_bᵀ(f_G1 + K_d e_V), every input from Pinocchio."""

    def __init__(self, kp, kr, kd):
        import pinocchio as pin

        self.pin = pin
        self.model = pin.buildModelFromXML((REPO / "tests" / "data" / "ur5e_dh.urdf").read_text())
        self.data = self.model.createData()
        self.frame = self.model.getFrameId("flange")
        self.kp, self.kr, self.kd = kp, kr, kd
        self.lower = np.tril_indices(self.model.nv, -1)

    def inputs(self, q, qd):
        pin, m, d, f = self.pin, self.model, self.data, self.frame
        pin.computeJointJacobiansTimeVariation(m, d, q, qd)
        pin.updateFramePlacements(m, d)
        jb = pin.getFrameJacobian(m, d, f, pin.LOCAL)
        jdot = pin.getFrameJacobianTimeVariation(m, d, f, pin.LOCAL)
        mass = pin.crba(m, d, q).copy()  # the upper triangle: mirror it
        mass[self.lower] = mass.T[self.lower]
        c = pin.computeCoriolisMatrix(m, d, q, qd)
        g = pin.computeGeneralizedGravity(m, d, q)
        pose = d.oMf[f]
        return pose.rotation, pose.translation, jb, jdot, mass, c, g

    def torque(self, q, qd, rd, pd, vd, ad_d):
        r, p, jb, jdot, mass, c, g = self.inputs(q, qd)
        r_de = rd.T @ r
        p_de = rd.T @ (p - pd)
        k_r = self.kr @ r_de
        f = np.empty(6)
        f[:3] = r_de.T @ (self.kp @ p_de)
        f[3:] = vee(k_r - k_r.T)  # (K_R R_de − R_deᵀ K_R)^∨, K_R symmetric
        ad_ed = adjoint(r_de.T, -r_de.T @ p_de)
        v_star = ad_ed @ vd
        e_v = jb @ qd - v_star
        vdot_star = ad_ed @ ad_d - ad(e_v) @ v_star
        lu = np.linalg.inv(jb)
        qd_r = lu @ v_star
        qdd_r = lu @ (vdot_star - jdot @ qd_r)
        return mass @ qdd_r + c @ qd_r + g - jb.T @ (f + self.kd @ e_v)


def timed_rounds(entries, rounds):
    """(median, best) µs per call of each entry over `rounds` interleaved passes."""
    per = {name: [] for name in entries}
    for _ in range(rounds):
        for name, f in entries.items():
            t0 = time.perf_counter()
            f()
            per[name].append((time.perf_counter() - t0) / POOL * 1e6)
    return {name: (statistics.median(v), min(v)) for name, v in per.items()}


def setup(with_pin=True):
    """The pool, the binding's entries and (if pin is installed) Pinocchio's."""
    arm = gic.Arm.ur5e()
    states = pool(arm, np.random.default_rng(0x9E3779B9))
    k3, kd = np.eye(3) * 100.0, np.eye(6) * 50.0
    gic1 = gic.Controller.lie_group(k3, k3, kd)
    safe = gic.SafeController(gic1, gic.Limits.ur5e(), 1e-3)
    for q, qd, pose, v, acc in states:  # every state takes the full path
        gic1.torque(arm, q, qd, pose, v, acc)
        safe.step(arm, q, qd, pose, v, acc)

    def run_torque():
        for q, qd, pose, v, acc in states:
            gic1.torque(arm, q, qd, pose, v, acc)

    def run_safe():
        for q, qd, pose, v, acc in states:
            safe.step(arm, q, qd, pose, v, acc)

    entries = {"Controller.torque (GIC-1)": run_torque, "SafeController.step (GIC-1)": run_safe}
    try:
        if not with_pin:
            raise ImportError
        composed = PinocchioGic1(k3, k3, kd)
    except ImportError:
        return entries, None
    poses = [(p.rotation, p.translation) for _, _, p, _, _ in states]
    worst = max(
        np.max(np.abs(composed.torque(q, qd, *rp, v, acc) - gic1.torque(arm, q, qd, pose, v, acc)))
        for (q, qd, pose, v, acc), rp in zip(states, poses)
    )
    assert worst < 1e-8, f"the Pinocchio composition differs from gic by {worst:.3e} N·m"
    pin = composed.pin

    def run_pin_step():
        for (q, qd, _, v, acc), (rd, pd) in zip(states, poses):
            composed.torque(q, qd, rd, pd, v, acc)

    def run_pin_inputs():
        for q, qd, _, _, _ in states:
            composed.inputs(q, qd)

    def run_pin_rnea():
        for q, qd, _, v, _ in states:
            pin.rnea(composed.model, composed.data, q, qd, qd)

    entries.update({
        "Pinocchio + NumPy GIC-1 step": run_pin_step,
        "  its Pinocchio inputs alone": run_pin_inputs,
        "  one pin.rnea": run_pin_rnea,
    })
    return entries, (worst, pin.__version__)


CALLGRIND = {
    # entry: the Rust piece of examples/step_profile.rs it is compared with
    "Controller.torque (GIC-1)": "gic1",
    "SafeController.step (GIC-1)": "safe_gic1",
    "Pinocchio + NumPy GIC-1 step": None,
}


def collected(cmd):
    """Instructions valgrind's callgrind counted for `cmd`."""
    r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"] + cmd,
                       cwd=REPO, capture_output=True, text=True, check=True)
    for line in r.stderr.splitlines():
        if "Collected :" in line:
            return int(line.split("Collected :")[1])
    raise RuntimeError(r.stderr[-2000:])


def instruction_counts():
    """Instructions per call (load-independent): each Python entry run for
    1 and for 5 passes over the pool under callgrind, the difference divided
    by 4·256 calls; the Rust pieces from examples/step_profile.rs."""
    print("counting instructions under valgrind (a few minutes)", flush=True)
    out = {}
    me = [sys.executable, str(pathlib.Path(__file__).resolve()), "--entry"]
    for name, piece in CALLGRIND.items():
        one = collected(me + [name, "--passes", "1"])
        five = collected(me + [name, "--passes", "5"])
        out["Python " + name] = (five - one) / (4 * POOL)
    subprocess.run(["cargo", "build", "--release", "--example", "step_profile"], cwd=REPO, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    exe = str(REPO / "target" / "release" / "examples" / "step_profile")
    for piece in [p for p in CALLGRIND.values() if p]:
        ir = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                             "--toggle-collect=*step_profile*measured*", exe, piece, "2560"],
                            cwd=REPO, capture_output=True, text=True, check=True).stderr
        total = int(next(l for l in ir.splitlines() if "Collected :" in l).split("Collected :")[1])
        out[f"Rust step_profile {piece}"] = total / 2560
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--no-rust", action="store_true", help="skip the cargo bench run")
    ap.add_argument("--rounds", type=int, default=200, help="passes over the 256-state pool per entry")
    ap.add_argument("--callgrind", action="store_true",
                    help="also count instructions per call under valgrind (load-independent)")
    ap.add_argument("--entry", help=argparse.SUPPRESS)
    ap.add_argument("--passes", type=int, default=1, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.entry:  # one entry, for the instruction count
        entries, _ = setup(with_pin=a.entry.startswith("Pinocchio"))
        for _ in range(a.passes):
            entries[a.entry]()
        return 0

    rust = None if a.no_rust else rust_figures()
    entries, pin_info = setup()
    if pin_info is None:
        print("pinocchio not installed (pip install pin): its composition is not measured")
    else:
        print(f"Pinocchio + NumPy GIC-1 step agrees with gic's torque on the pool to {pin_info[0]:.1e} N·m")
    both = timed_rounds(entries, a.rounds)
    med = {name: m for name, (m, _) in both.items()}

    print(f"\nµs per call over {POOL} states (UR5e, moving targets): median and best of {a.rounds} rounds")
    if rust is not None:
        print(f"  {'Rust criterion control/gic1_step':38s} {rust['gic1_step']:8.3f}")
        print(f"  {'Rust criterion control/safe_gic1_step_target_jump':38s} {rust['safe_gic1_step_target_jump']:8.3f}")
    for name, (us, best) in both.items():
        print(f"  {'Python ' + name if not name.startswith(' ') else name:38s} {us:8.3f} {best:8.3f}")
    safe_py = med["SafeController.step (GIC-1)"]
    if rust is not None:
        over = safe_py - rust["safe_gic1_step_target_jump"]
        print(f"\nsafe step: Python − Rust = {over:.3f} µs (target ≤ 2): {'met' if over <= 2.0 else 'NOT met'}")
        print(f"torque:    Python − Rust = {med['Controller.torque (GIC-1)'] - rust['gic1_step']:.3f} µs")
    if pin_info is not None:
        ratio = med["Pinocchio + NumPy GIC-1 step"] / safe_py
        print(f"Pinocchio + NumPy step / Python safe step = {ratio:.1f}× (target ≥ 10): {'met' if ratio >= 10 else 'NOT met'}")
        print(f"Pinocchio + NumPy step / Python torque    = {med['Pinocchio + NumPy GIC-1 step'] / med['Controller.torque (GIC-1)']:.1f}×")
    if a.callgrind:
        ir = instruction_counts()
        print("\ninstructions per call (callgrind)")
        for name, n in ir.items():
            print(f"  {name:38s} {n:10.0f}")
        print(f"  binding overhead, safe step: {ir['Python SafeController.step (GIC-1)'] - ir['Rust step_profile safe_gic1']:.0f}"
              f"; torque: {ir['Python Controller.torque (GIC-1)'] - ir['Rust step_profile gic1']:.0f}")
        if pin_info is not None:
            print(f"  Pinocchio + NumPy step / Python safe step: "
                  f"{ir['Python Pinocchio + NumPy GIC-1 step'] / ir['Python SafeController.step (GIC-1)']:.1f}×")
    print(f"numpy {np.__version__}" + (f", pinocchio {pin_info[1]}" if pin_info else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
