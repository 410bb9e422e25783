"""gic.SafeController driving a MuJoCo arm, as a torque-controlled robot that
compensates gravity itself (UR's direct_torque, Franka's torque interface).

The MuJoCo models are built from the project's own URDFs (tests/data/), with
visual and collision geometry and joint friction/damping stripped, so the
plant has exactly the controller's rigid-body parameters:

- UR5e: ``tests/data/ur5e_dh.urdf`` (REFERENCE §3, the DH link frames),
  0.1 kg·m² armature per joint, torque limits 150/150/150/28/28/28 N·m,
  driven at 500 Hz (UR direct_torque);
- Panda: ``tests/data/panda.urdf`` (panda_link0 to panda_link8; the hand and
  the fingers, made fixed, lumped into link 7 as gic lumps them), 0.1 kg·m²
  armature, the URDF's effort and velocity limits, driven at 1 kHz.

Each joint has a torque motor, MuJoCo's gravity compensation (``gravcomp``)
routed through the actuators (``actuatorgravcomp``), and the joint's total
actuator torque (command + gravity compensation) clipped at ±limit
(``actuatorfrcrange``): the full torque that ``gic.Limits`` bounds (the
command alone is not clipped, so τ − G(q) may exceed the limit by |G(q)|).
The layer is built with ``arm=`` (the arm-aware constructor, which checks
the model against the period). Every control period the example reads
(q, q̇), calls ``SafeController.step`` and sends ``gravity_compensated()``
= τ − G(q); the command is held over the period (two RK4 substeps).

Targets (``--target``):

- ``paper`` (the UR5e's default): the paper's regulation case: start
  q₀ = (0.2, −0.5, 0.4, 0.6, −0.5, 0.2) rad, p_d = (−0.5, 0.3, 0.5) m,
  R_d = Rot((1,1,1)/√3, π − 0.01)·R₀, a rotation error of 3.13 rad. The
  layer applies the wrapped law's own elastic wrench (the saturated pull of
  its passive fallback only when the energy tank runs low), within the
  torque limits and the governor's speed bound, so all three laws converge
  within the paper's 5 s: GIC-2* at about 3.9 s, GIC-2 and GIC-1 at
  4.2 s (the default duration is 8 s). GIC-2 and GIC-2* reach the torque
  limits, GIC-1 peaks at 0.66 of them; joint speeds peak at 1.03–1.04× their
  limits (the governor bounds them per period from the model's M⁻¹; the
  library's closed-loop tests allow 1.2×).
- ``reach`` (the Panda's default): for the UR5e the paper's start and
  target position with a rotation error of 1 rad about the same axis; for
  the Panda, from its ready pose to a pose 0.12 m and 0.6 rad away.

Run ``python python/examples/mujoco_safe_control.py --help``; it prints a
summary and writes ``mujoco_<robot>_<target>.png`` (position and rotation
error, and the joint torques with the limits dashed) into ``--out``.
"""

import argparse
import pathlib
import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

import gic

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"

#: The paper's gains (REFERENCE §5): K_p = K_R = K_b = K_ψ = 100 I, K_d = 50 I.
STIFFNESS, DAMPING = 100.0, 50.0
ARMATURE = 0.1
#: Convergence: position within 2 mm and rotation within 0.01 rad, and staying so.
POSITION_TOLERANCE, ROTATION_TOLERANCE = 2e-3, 1e-2


def strip_for_mujoco(urdf_xml):
    """The URDF without visual and collision geometry (no mesh files needed)
    and without joint dynamics (friction, damping: the plant is the rigid-body
    model), prismatic joints made fixed (the Panda's fingers), with MuJoCo's
    compiler options: keep every body (no fusing of static bodies)."""
    root = ET.fromstring(urdf_xml)
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    for joint in root.iter("joint"):
        for e in joint.findall("dynamics") + joint.findall("mimic"):
            joint.remove(e)
        if joint.get("type") == "prismatic":
            joint.set("type", "fixed")
            for e in joint.findall("limit") + joint.findall("axis"):
                joint.remove(e)
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", {"discardvisual": "true", "fusestatic": "false", "balanceinertia": "false"})
    return ET.tostring(root, encoding="unicode")


def build_model(urdf_xml, torque_limits, timestep):
    """A MuJoCo model of the URDF chain: torque motors whose total torque
    (command + gravity compensation) is clipped at the limits, gravity
    compensated through the actuators, joint armature, RK4."""
    spec = mujoco.MjSpec.from_string(strip_for_mujoco(urdf_xml))
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.gravity = [0.0, 0.0, -9.81]
    for body in spec.bodies:
        body.gravcomp = 1.0
    joints = [j for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE]
    assert len(joints) == len(torque_limits), (len(joints), len(torque_limits))
    for joint, limit in zip(joints, torque_limits):
        joint.armature = ARMATURE
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        joint.actgravcomp = True
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.actfrcrange = [-limit, limit]
        motor = spec.add_actuator()
        motor.name = f"motor_{joint.name}"
        motor.target = joint.name
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        # The command is not clipped by itself: the limit is on the joint's
        # total torque (actfrcrange above), which is what Limits bound.
        motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    return spec.compile()


def ur5e_setup(target):
    arm = gic.Arm.ur5e().with_armature(ARMATURE)
    q0 = np.array([0.2, -0.5, 0.4, 0.6, -0.5, 0.2])
    g0 = arm.forward_kinematics(q0)
    angle = {"paper": np.pi - 0.01, "reach": 1.0}[target]
    axis = np.ones(3) / np.sqrt(3.0)
    rotation = gic.so3.exp(axis * angle) @ g0.rotation
    goal = gic.Pose(rotation, [-0.5, 0.3, 0.5])
    limits = gic.Limits.ur5e()
    return dict(arm=arm, urdf=(DATA / "ur5e_dh.urdf").read_text(), q0=q0, goal=goal, limits=limits, period=0.002)


def panda_setup(target):
    if target != "reach":
        raise SystemExit("the paper's target is the UR5e's; use --robot ur5e or --target reach")
    xml = (DATA / "panda.urdf").read_text()
    arm = gic.Arm.from_urdf(xml, "panda_link0", "panda_link8").with_armature(ARMATURE)
    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    goal = arm.forward_kinematics(q0) * gic.se3.exp([0.08, -0.06, 0.06, 0.3, -0.3, 0.4])
    return dict(arm=arm, urdf=xml, q0=q0, goal=goal, limits=gic.Limits.from_arm(arm), period=0.001)


def controller(law):
    make = {
        "gic1": gic.Controller.lie_group,
        "gic2": gic.Controller.lie_algebra,
        "gic2_exact": gic.Controller.lie_algebra_exact,
    }[law]
    return make(STIFFNESS, STIFFNESS, DAMPING)


def errors(arm, q, goal):
    """‖p − p_d‖ (m) and the rotation angle of R_dᵀR (rad), from gic."""
    g = arm.forward_kinematics(q)
    return (
        float(np.linalg.norm(g.translation - goal.translation)),
        float(np.linalg.norm(gic.so3.log(goal.rotation.T @ g.rotation))),
    )


def run(robot="ur5e", target="paper", law="gic2_exact", duration=8.0):
    """Simulate; returns a dict of arrays (t, position/rotation error, the
    step's τ, the applied actuator torque, q̇) and the setup."""
    setup = {"ur5e": ur5e_setup, "panda": panda_setup}[robot](target)
    arm, limits, period = setup["arm"], setup["limits"], setup["period"]
    substeps = 2
    model = build_model(setup["urdf"], limits.torque, period / substeps)
    data = mujoco.MjData(model)
    data.qpos[:] = setup["q0"]
    data.qvel[:] = 0.0
    safe = gic.SafeController(controller(law), limits, period, arm=arm)
    steps = int(round(duration / period))
    log = {k: [] for k in ("t", "position_error", "rotation_error", "tau", "applied", "qd", "saturated", "clamped")}
    for k in range(steps):
        q, qd = data.qpos.copy(), data.qvel.copy()
        step = safe.step(arm, q, qd, setup["goal"])
        data.ctrl[:] = step.gravity_compensated()
        # The motors' torque at the start of the period: command + gravity
        # compensation, after MuJoCo's clipping.
        mujoco.mj_forward(model, data)
        applied = data.qfrc_actuator.copy()
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        e_p, e_r = errors(arm, q, setup["goal"])
        log["t"].append(k * period)
        log["position_error"].append(e_p)
        log["rotation_error"].append(e_r)
        log["tau"].append(step.tau)
        log["applied"].append(applied)
        log["qd"].append(qd)
        log["saturated"].append(step.saturated)
        log["clamped"].append(step.clamped)
    out = {k: np.array(v) for k, v in log.items()}
    out.update(robot=robot, target=target, law=law, period=period, limits=limits.torque,
               speed_limits=limits.joint_speed, model=model)
    out["converged_at"] = convergence_time(out)
    return out


def convergence_time(r):
    """The first time after which both errors stay within tolerance (s), or None."""
    inside = (r["position_error"] <= POSITION_TOLERANCE) & (r["rotation_error"] <= ROTATION_TOLERANCE)
    if not inside[-1]:
        return None
    outside = np.nonzero(~inside)[0]
    first = 0 if len(outside) == 0 else outside[-1] + 1
    return float(r["t"][first])


def plot(r, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = sorted(set(r["limits"]), reverse=True)
    fig, axes = plt.subplots(1 + len(groups), 1, figsize=(8, 3 + 2.5 * len(groups)), sharex=True)
    ax = axes[0]
    ax.semilogy(r["t"], r["position_error"], label="‖p − p_d‖ [m]")
    ax.semilogy(r["t"], r["rotation_error"], label="rotation error [rad]")
    ax.axhline(POSITION_TOLERANCE, color="C0", ls=":", lw=0.8)
    ax.axhline(ROTATION_TOLERANCE, color="C1", ls=":", lw=0.8)
    if r["converged_at"] is not None:
        ax.axvline(r["converged_at"], color="k", ls="--", lw=0.8, label=f"converged {r['converged_at']:.2f} s")
    ax.set_title(f"{r['robot']}, {r['law']}, target {r['target']}: SafeController at {1 / r['period']:.0f} Hz in MuJoCo")
    ax.legend(loc="upper right")
    for ax, limit in zip(axes[1:], groups):
        for i in np.nonzero(r["limits"] == limit)[0]:
            ax.plot(r["t"], r["applied"][:, i], lw=1.0, label=f"joint {i + 1}")
        ax.axhline(limit, color="k", ls="--", lw=1.0, label=f"±{limit:g} N·m limit")
        ax.axhline(-limit, color="k", ls="--", lw=1.0)
        ax.set_ylim(-1.15 * limit, 1.15 * limit)
        ax.set_ylabel("applied torque [N·m]")
        ax.legend(loc="upper right", ncol=4, fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary(r):
    peak = np.max(np.abs(r["applied"]) / r["limits"])
    peak_speed = np.max(np.abs(r["qd"]) / r["speed_limits"])
    conv = "not converged" if r["converged_at"] is None else f"converged at {r['converged_at']:.3f} s"
    return (
        f"{r['robot']} {r['law']} target={r['target']}: {conv}; final ‖p − p_d‖ = {r['position_error'][-1]:.3e} m, "
        f"rotation {r['rotation_error'][-1]:.3e} rad; peak |τ|/τ_max = {peak:.3f}, peak |q̇|/q̇_max = {peak_speed:.3f}; "
        f"{int(np.sum(r['saturated']))} of {len(r['t'])} steps saturated, {int(np.sum(r['clamped']))} clamped"
    )


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--robot", choices=["ur5e", "panda"], default="ur5e")
    p.add_argument("--target", choices=["reach", "paper"], help="default: paper (UR5e), reach (Panda)")
    p.add_argument("--law", choices=["gic1", "gic2", "gic2_exact"], default="gic2_exact")
    p.add_argument("--duration", type=float, default=8.0, help="simulated time (s), default 8")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results"), help="folder for the PNG")
    a = p.parse_args(argv)
    target = a.target or {"ur5e": "paper", "panda": "reach"}[a.robot]
    r = run(a.robot, target, a.law, a.duration)
    a.out.mkdir(parents=True, exist_ok=True)
    path = a.out / f"mujoco_{a.robot}_{target}.png"
    plot(r, path)
    print(summary(r))
    print(f"wrote {path}")
    return 0 if r["converged_at"] is not None else 1


if __name__ == "__main__":
    sys.exit(main())
