"""Issue 23 and 24 from Python: which gravity the robot adds, targets and
gains changed at run time, the force cap, the feed-forward wrench, the
impact brake and the vendors' presets.

Each check compares a SafeStep field with an independent computation (FK,
the model's gravity, J_bᵀF, the potential's formula) or with the change it
reports, on a simple plant: semi-implicit Euler of the model's own
forward dynamics (`Arm.forward_dynamics`) at the control period.
"""

import math

import numpy as np
import pytest

import gic

UR5E = gic.Arm.ur5e().with_armature(0.1)
Q6 = np.array([0.2, -0.5, 0.4, 0.6, -0.5, 0.2])
PAYLOAD = (1.0, np.array([0.0, 0.0, 0.05]), np.eye(3) * 1e-3)
H = 0.002  # UR's 500 Hz


def gic1(kp, kr=10.0, kd=40.0):
    return gic.Controller.lie_group(kp, kr, kd)


def shifted(pose, dp=(0.0, 0.0, 0.0), rotvec=(0.0, 0.0, 0.0)):
    """pose moved by dp (m, base frame) and turned by rotvec (rad, body frame)."""
    return gic.Pose(pose.rotation @ gic.so3.exp(np.asarray(rotvec, float)), pose.translation + np.asarray(dp, float))


def run(safe, arm, q, qd, target, steps, wrench=None):
    """Step the layer on the model's forward dynamics (semi-implicit Euler,
    period safe.period); returns the SafeSteps, the final state and the
    joint positions each step was computed at."""
    out, at = [], []
    for _ in range(steps):
        s = safe.step(arm, q, qd, target, wrench=wrench)
        at.append(q)
        qd = qd + safe.period * arm.forward_dynamics(q, qd, s.tau)
        q = q + safe.period * qd
        out.append(s)
    return out, q, qd, at


def pose_errors(arm, q, target):
    g = arm.forward_kinematics(q)
    return (np.linalg.norm(g.translation - target.translation),
            np.linalg.norm(gic.so3.log(target.rotation.T @ g.rotation)))


# ---- 23.3: which gravity the robot compensates ------------------------------

def test_command_sends_the_gravity_the_robot_does_not_add():
    arm = UR5E.with_payload(*PAYLOAD)
    safe = gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, arm=arm, robot_gravity="arm")
    assert safe.robot_gravity == "arm"
    s = safe.step(arm, Q6, np.zeros(6), shifted(arm.forward_kinematics(Q6), (0.02, 0.0, 0.0)))
    # The model's gravity with the payload, the arm's without: independent models.
    np.testing.assert_allclose(s.gravity, arm.gravity(Q6), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(s.arm_gravity, UR5E.gravity(Q6), rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(s.gravity - s.arm_gravity)) > 0.1  # a 1 kg payload weighs
    assert np.array_equal(s.command("arm"), s.tau - s.arm_gravity)
    assert np.array_equal(s.command("arm_and_payload"), s.tau - s.gravity)
    assert np.array_equal(s.command(), s.gravity_compensated())
    assert np.array_equal(s.command("none"), s.tau)
    with pytest.raises(ValueError, match=r"robot: .*'Arm'|robot: .*\"Arm\""):
        s.command("Arm")
    with pytest.raises(TypeError):
        s.command(None)
    with pytest.raises(ValueError, match="robot_gravity"):
        gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, robot_gravity="payload")
    assert gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H).robot_gravity == "arm_and_payload"


@pytest.mark.parametrize("robot", ["arm", "arm_and_payload", "none"])
def test_the_rate_limit_bounds_the_command_sent(robot):
    """With 1000 N·m/s, the command for the layer's robot_gravity moves by at
    most rate·h between steps while the arm moves (so G changes)."""
    arm = UR5E.with_payload(*PAYLOAD)
    rate = 1000.0
    lim = gic.Limits.ur5e()
    limits = gic.Limits(lim.torque, lim.joint_speed, np.full(6, rate), *lim.joint_ranges)
    safe = gic.SafeController(gic1(100.0), limits, H, arm=arm, robot_gravity=robot)
    target = shifted(arm.forward_kinematics(Q6), (0.1, 0.0, -0.05), (0.0, 0.0, 0.5))
    steps, _, _, _ = run(safe, arm, Q6.copy(), np.zeros(6), target, 150)
    sent = np.array([s.command(robot) for s in steps])
    jumps = np.abs(np.diff(sent, axis=0)).max()
    assert jumps <= rate * H * (1 + 1e-9), jumps
    assert any(s.rate_limited for s in steps)  # the bound is the rate's, not slack


def test_command_arm_holds_a_payload_the_robot_does_not_know():
    """A robot that adds only its links' gravity (MuJoCo gravcomp): sent
    command("arm") it holds the declared 1 kg; sent τ − G it sags m·g/k."""
    arm = UR5E.with_payload(*PAYLOAD)
    target = arm.forward_kinematics(Q6)
    k = 100.0
    sag = {}
    for robot in ["arm", "arm_and_payload"]:
        safe = gic.SafeController(gic1(k), gic.Limits.ur5e(), H, arm=arm, robot_gravity="arm")
        q, qd = Q6.copy(), np.zeros(6)
        for _ in range(1500):  # 3 s
            s = safe.step(arm, q, qd, target)
            # The robot adds G_arm to what it is sent; the real arm carries the payload.
            tau = s.command(robot) + UR5E.gravity(q)
            qd = qd + H * arm.forward_dynamics(q, qd, tau)
            q = q + H * qd
        sag[robot] = pose_errors(arm, q, target)[0]
    assert sag["arm"] < 1e-3, sag
    # m·g/k_t = 98 mm: the payload's weight against the translational stiffness (±20 %: K_R and the arm's posture).
    assert abs(sag["arm_and_payload"] - 9.81 / k) < 0.2 * 9.81 / k, sag


# ---- 23.2: targets and gains changed at run time ----------------------------

def test_a_target_jump_is_paid_from_the_tank_and_reached():
    arm = UR5E
    safe = gic.SafeController(gic1(100.0, 100.0, 50.0), gic.Limits.ur5e(), H, arm=arm)
    start = arm.forward_kinematics(Q6)
    held, q, qd, _ = run(safe, arm, Q6.copy(), np.zeros(6), start, 5)
    assert not any(s.change_pending for s in held)
    jump = shifted(start, (0.1, 0.0, 0.0), (0.0, 0.0, math.radians(30)))
    steps, q, qd, at = run(safe, arm, q, qd, jump, 1500)  # 3 s
    first = steps[0]
    # 10 cm / 30° at 100 N/m: ½·100·0.01 + 100·(3 − (1 + 2cos 30°)) ≈ 27.7 J against a 5 J tank.
    assert first.change_pending and first.change_energy > 0.0
    assert not np.array_equal(first.target.matrix(), first.requested_target.matrix())
    assert np.array_equal(first.requested_target.matrix(), jump.matrix())
    assert first.tank >= 0.0
    # The applied target never runs away from the requested one, and gets there.
    gap = [np.linalg.norm(s.target.translation - jump.translation) for s in steps]
    assert all(b <= a + 1e-12 for a, b in zip(gap, gap[1:]))
    done = next(i for i, s in enumerate(steps) if not s.change_pending)
    assert done * H < 2.0, done * H
    assert all(not s.change_pending for s in steps[done:])
    assert all(np.array_equal(s.target.matrix(), jump.matrix()) for s in steps[done:])
    assert all(s.tank >= 0.0 for s in steps)
    # The pose errors are to the applied target (moving, then the requested one), from FK.
    for s, q_at in list(zip(steps, at))[::25]:
        p_err, r_err = pose_errors(arm, q_at, s.target)
        assert abs(s.position_error - p_err) < 1e-12 and abs(s.rotation_error - r_err) < 1e-9


def test_pose_errors_are_those_of_forward_kinematics():
    safe = gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, arm=UR5E)
    target = shifted(UR5E.forward_kinematics(Q6), (0.03, -0.04, 0.0), (0.1, 0.0, 0.0))
    q, qd = Q6.copy(), np.zeros(6)
    for _ in range(50):
        s = safe.step(UR5E, q, qd, target)
        p_err, r_err = pose_errors(UR5E, q, s.target)
        assert abs(s.position_error - p_err) <= 1e-12 and abs(s.rotation_error - r_err) <= 1e-9
        qd = qd + H * UR5E.forward_dynamics(q, qd, s.tau)
        q = q + H * qd
    # The first step was a 5 cm / 0.1 rad request from rest (0.17 J): paid at once.
    assert abs(pose_errors(UR5E, Q6, target)[0] - 0.05) < 1e-12


def test_set_controller_changes_the_gains_at_once_when_the_tank_pays():
    """The Rust doc's case: 1 cm from the target, 100 → 1000 N/m costs
    c·½·900·0.01² J, paid at once; the softer way back releases it."""
    safe = gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, arm=UR5E)
    target = shifted(UR5E.forward_kinematics(Q6), (0.0, 0.0, 0.01))
    before = safe.step(UR5E, Q6, np.zeros(6), target)
    assert before.stiffness == before.requested_stiffness == 100.0
    stiff = gic1(1000.0)
    safe.set_controller(stiff)
    assert safe.requested_controller.law == "gic1"
    assert np.array_equal(safe.requested_controller.kd, stiff.kd)
    s = safe.step(UR5E, Q6, np.zeros(6), target)
    assert s.requested_stiffness == 1000.0
    want = safe.stiffness_scale * 0.5 * 900.0 * 0.01**2
    assert abs(s.change_energy - want) <= 1e-9 * want, (s.change_energy, want)
    assert s.stiffness == 1000.0 and not s.change_pending
    assert safe.controller.law == "gic1"
    safe.set_controller(gic1(100.0))
    back = safe.step(UR5E, Q6, np.zeros(6), target)
    assert back.stiffness == back.requested_stiffness == 100.0
    assert abs(back.change_energy + want) <= 1e-9 * want
    with pytest.raises(TypeError):
        safe.set_controller(gic.Limits.ur5e())


def test_a_stiffness_step_the_tank_cannot_pay_is_applied_as_it_refills():
    safe = gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, arm=UR5E, tank_reserve=0.5)
    target = shifted(UR5E.forward_kinematics(Q6), (0.0, 0.0, 0.1))
    q, qd = Q6.copy(), np.zeros(6)
    safe.step(UR5E, q, qd, target)  # the first step: the gains below are not taken whole
    safe.set_controller(gic1(1000.0))
    steps, q, qd, _ = run(safe, UR5E, q, qd, target, 1500)
    first = steps[0]
    # c·½·900·(0.1)² ≈ 4.5 J against a 0.5 J tank: applied in part.
    assert first.requested_stiffness == 1000.0 and first.change_pending
    assert 100.0 <= first.stiffness < 1000.0
    kappa = [s.stiffness for s in steps]
    assert all(b >= a for a, b in zip(kappa, kappa[1:]))  # toward the requested gains only
    done = next(i for i, s in enumerate(steps) if not s.change_pending)
    assert steps[done].stiffness == 1000.0 and done * H < 3.0
    assert all(s.tank >= 0.0 for s in steps)


# ---- 24: the force cap, the feed-forward wrench, the impact brake ------------

@pytest.mark.parametrize("law", ["gic1", "gic2"])
def test_max_wrench_caps_the_elastic_wrench(law):
    build = gic.Controller.lie_group if law == "gic1" else gic.Controller.lie_algebra
    c = build(1000.0, 100.0, 50.0)
    capped = gic.SafeController(c, gic.Limits.ur5e(), H, arm=UR5E, max_wrench=(30.0, 5.0))
    free = gic.SafeController(c, gic.Limits.ur5e(), H, arm=UR5E)
    assert capped.max_wrench == (30.0, 5.0) and free.max_wrench is None
    rng = np.random.default_rng(24)
    g = UR5E.forward_kinematics(Q6)
    pressed = 0
    for _ in range(40):
        target = shifted(g, rng.uniform(-0.3, 0.3, 3), rng.uniform(-1.0, 1.0, 3))
        capped.reset()
        free.reset()
        s, f = capped.step(UR5E, Q6, np.zeros(6), target), free.step(UR5E, Q6, np.zeros(6), target)
        assert np.linalg.norm(s.f_g[:3]) <= 30.0 * (1 + 1e-12), s.f_g
        assert np.linalg.norm(s.f_g[3:]) <= 5.0 * (1 + 1e-12), s.f_g
        pressed += np.linalg.norm(f.f_g[:3]) > 30.0
    assert pressed > 20  # the cap acted: without it the pull is larger
    with pytest.raises(gic.ControlError, match="force cap"):
        gic.SafeController(c, gic.Limits.ur5e(), H, max_wrench=(0.0, 5.0))
    with pytest.raises(gic.ControlError, match="force cap"):
        gic.SafeController(c, gic.Limits.ur5e(), H, max_wrench=(30.0, math.nan))


def test_the_feed_forward_wrench_is_added_through_the_jacobian():
    rng = np.random.default_rng(7)
    target = shifted(UR5E.forward_kinematics(Q6), (0.01, 0.0, 0.0))
    for law in [gic1(100.0), gic.Controller.lie_algebra(100.0, 100.0, 50.0)]:
        for _ in range(5):
            w = rng.uniform(-10.0, 10.0, 6)
            qd = rng.uniform(-0.2, 0.2, 6)
            jt_w = UR5E.body_jacobian(Q6).T @ w
            delta = law.torque(UR5E, Q6, qd, target, wrench=w) - law.torque(UR5E, Q6, qd, target)
            np.testing.assert_allclose(delta, jt_w, rtol=1e-9, atol=1e-9)
            # The layer adds it too where nothing limits it (its first, nominal step).
            a = gic.SafeController(law, gic.Limits.ur5e(), 0.001).step(UR5E, Q6, qd, target, wrench=w)
            b = gic.SafeController(law, gic.Limits.ur5e(), 0.001).step(UR5E, Q6, qd, target)
            np.testing.assert_allclose(a.tau - b.tau, jt_w, rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="wrench"):
        gic1(100.0).torque(UR5E, Q6, np.zeros(6), target, wrench=np.zeros(3))
    with pytest.raises(gic.ControlError):
        gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H).step(
            UR5E, Q6, np.zeros(6), target, wrench=[0, 0, math.nan, 0, 0, 0])


def test_the_impact_brake_takes_energy_out():
    """A tool moving fast toward its target: with impact_energy the brake's
    torque opposes the joints' motion (a damper: q̇ᵀτ_b < 0); without it, zero."""
    qd = np.array([0.0, -1.5, 1.5, 0.0, 0.0, 0.0])
    target = shifted(UR5E.forward_kinematics(Q6), (0.2, 0.0, 0.0))
    braked = gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, arm=UR5E, impact_energy=0.52)
    free = gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, arm=UR5E)
    s = braked.step(UR5E, Q6, qd, target)
    assert np.any(s.brake_torque != 0.0) and qd @ s.brake_torque < 0.0
    assert not s.is_nominal()
    assert np.all(free.step(UR5E, Q6, qd, target).brake_torque == 0.0)
    with pytest.raises(gic.ControlError, match="impact"):
        gic.SafeController(gic1(100.0), gic.Limits.ur5e(), H, impact_energy=0.0)


def test_modal_damping_keeps_the_damping_where_the_scalar_bound_cuts():
    """A K_d too fast for 500 Hz on the light wrists: the scalar bound scales
    all of K_d; the modal one cuts only the fast modes, so the step differs."""
    c = gic.Controller.lie_group(100.0, 100.0, [400, 400, 400, 60, 60, 60])
    scalar = gic.SafeController(c, gic.Limits.ur5e(), H, arm=UR5E)
    modal = gic.SafeController(c, gic.Limits.ur5e(), H, arm=UR5E, modal_damping=True)
    qd = np.full(6, 0.3)
    target = UR5E.forward_kinematics(Q6)
    s, m = scalar.step(UR5E, Q6, qd, target), modal.step(UR5E, Q6, qd, target)
    assert s.damping_scale < 1.0
    assert not np.array_equal(s.tau, m.tau)
    for x in (s, m):
        assert x.sampled_rate <= 1.0 + 1e-9


# ---- 23.1: the vendors' presets ----------------------------------------------

def test_the_vendors_presets():
    panda = gic.Limits.franka_panda()
    assert panda.dof == 7
    assert np.array_equal(panda.torque, [87, 87, 87, 87, 12, 12, 12])
    assert np.array_equal(panda.joint_speed, [2.175] * 4 + [2.61] * 3)
    assert np.array_equal(panda.torque_rate, np.full(7, 1000.0))
    lo, hi = panda.joint_ranges
    assert np.all(lo < hi) and hi[3] == -0.0698
    ur10e = gic.Limits.ur10e()
    assert np.array_equal(ur10e.torque, [330, 330, 150, 56, 56, 56])
    np.testing.assert_allclose(ur10e.joint_speed, np.radians([120, 120, 180, 180, 180, 180]), rtol=1e-15)
    assert ur10e.torque_rate is None
    lo, hi = ur10e.joint_ranges
    np.testing.assert_allclose(hi, [2 * np.pi, 2 * np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi], rtol=1e-15)


@pytest.mark.parametrize("rate", [None, 1000.0])
def test_a_10_hz_target_stream_is_followed(rate):
    """Issue 23's stream: targets zero-order held at 10 Hz along a 20 cm
    line. Each new target is applied within its 0.1 s hold, the tank never
    goes negative, the command never steps by more than the rate allows,
    and the arm ends at the last target."""
    lim = gic.Limits.ur5e()
    limits = gic.Limits(lim.torque, lim.joint_speed, None if rate is None else np.full(6, rate), *lim.joint_ranges)
    safe = gic.SafeController(gic1(100.0, 100.0, 50.0), limits, H, arm=UR5E)
    start = UR5E.forward_kinematics(Q6)
    q, qd = Q6.copy(), np.zeros(6)
    hold = round(0.1 / H)
    sent = []
    for k in range(1, 21):
        target = shifted(start, (0.2 * k / 20, 0.0, 0.0))
        steps, q, qd, _ = run(safe, UR5E, q, qd, target, hold)
        assert not steps[-1].change_pending, k
        assert np.array_equal(steps[-1].target.matrix(), target.matrix()), k
        assert all(s.tank >= 0.0 for s in steps)
        sent += [s.command() for s in steps]
    # The last target, held 4 s: within 3 mm over the last second (2.3 mm
    # measured: a slow swing at the damping scale 0.51; 1 cm is one stream step).
    steps, q, qd, at = run(safe, UR5E, q, qd, target, round(4.0 / H))
    assert max(pose_errors(UR5E, q_at, target)[0] for q_at in at[-round(1.0 / H):]) < 3e-3
    if rate is not None:
        assert np.abs(np.diff(np.array(sent), axis=0)).max() <= rate * H * (1 + 1e-9)


def test_a_stiffness_step_while_pressing_on_a_surface():
    """Issue 23's case: the target 2 cm behind a table (10⁴ N/m, damped), the
    stiffness 100 → 1000 N/m and back while pressing. The pressing force
    follows the series springs' k·k_w/(k + k_w)·2 cm each time, the applied
    gains reach the requested ones, and the command steps by ≤ r·h."""
    k_w, d_w, rate = 1e4, 100.0, 1000.0
    lim = gic.Limits.ur5e()
    limits = gic.Limits(lim.torque, lim.joint_speed, np.full(6, rate), *lim.joint_ranges)
    law = lambda k: gic.Controller.lie_group(k, 10.0, 50.0)  # noqa: E731  (κ = k)
    safe = gic.SafeController(law(100.0), limits, H, arm=UR5E)
    g0 = UR5E.forward_kinematics(Q6)
    table = g0.translation[2]  # the tool starts touching it, pressing down
    target = shifted(g0, (0.0, 0.0, -0.02))

    def push(q, qd):
        """The table's force on the tool (base z, N) and its joint torque J_bᵀ[Rᵀf; 0]."""
        g = UR5E.forward_kinematics(q)
        depth = table - g.translation[2]
        if depth <= 0.0:
            return 0.0, np.zeros(6)
        vz = (g.rotation @ (UR5E.body_jacobian(q) @ qd)[:3])[2]
        fz = max(k_w * depth - d_w * vz, 0.0)
        return fz, UR5E.body_jacobian(q).T @ np.concatenate([g.rotation.T @ [0.0, 0.0, fz], np.zeros(3)])

    q, qd = Q6.copy(), np.zeros(6)
    sent, forces = [], {}
    for k in [100.0, 1000.0, 100.0]:
        if sent:
            safe.set_controller(law(k))
        steps = []
        for _ in range(round(3.0 / H)):
            s = safe.step(UR5E, q, qd, target)
            fz, tau_ext = push(q, qd)
            qd = qd + H * UR5E.forward_dynamics(q, qd, s.tau + tau_ext)
            q = q + H * qd
            steps.append(s)
            sent.append(s.command())
        assert steps[-1].stiffness == steps[-1].requested_stiffness == k
        assert all(s.tank >= 0.0 for s in steps)
        forces[k] = forces.get(k, []) + [fz]
    for k, f in forces.items():
        want = k * k_w / (k + k_w) * 0.02
        for fz in f:
            assert abs(fz - want) < 0.05 * want, (k, fz, want)
    assert np.abs(np.diff(np.array(sent), axis=0)).max() <= rate * H * (1 + 1e-9)
