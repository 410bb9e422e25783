"""What new users tripped on (issue 26): joint and link names, diagonal
gains, an arm other than the checked one refused by step(), and the
defaults the docstrings state against the values the code uses."""

import re

import numpy as np
import pytest

import gic

from conftest import DATA

Q6 = np.array([0.2, -0.5, 0.4, 0.6, -0.5, 0.2])


def test_joint_and_link_names():
    panda = gic.Arm.from_urdf(str(DATA / "panda.urdf"), "panda_link0", "panda_link8")
    assert panda.joint_names() == [f"panda_joint{i}" for i in range(1, 8)]
    links = panda.link_names()
    assert links[0] == "panda_link0" and links[-1] == "panda_link8"
    assert [f"panda_link{i}" for i in range(9)] == links
    assert panda.frozen_joints() == ["panda_finger_joint1", "panda_finger_joint2"]
    # Names survive a changed model.
    assert panda.with_armature(0.1).joint_names() == panda.joint_names()
    ur = gic.Arm.ur5e()
    assert ur.joint_names()[0] == "shoulder_pan_joint" and len(ur.joint_names()) == 6
    assert len(ur.link_names()) == 7 and ur.frozen_joints() == []
    ur10 = gic.Arm.from_urdf(str(DATA / "ur10_robot.urdf"), "base_link", "tool0")
    assert ur10.joint_names() == [
        "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
        "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]


def test_diagonal_gains_equal_the_matrices():
    kp, kr, kd = [400.0, 300.0, 200.0], [40.0, 30.0, 20.0], [60, 60, 40, 8, 8, 4]
    a = gic.Controller.lie_group(kp, kr, kd)
    b = gic.Controller.lie_group(np.diag(kp), np.diag(kr), np.diag(kd))
    np.testing.assert_array_equal(a.kd, np.diag(np.array(kd, dtype=float)))
    arm = gic.Arm.ur5e().with_armature(0.1)
    target = arm.forward_kinematics(Q6) * gic.se3.exp([0.05, 0, 0, 0, 0, 0.3])
    qd = np.full(6, 0.1)
    np.testing.assert_array_equal(a.torque(arm, Q6, qd, target), b.torque(arm, Q6, qd, target))
    # A wrong length names the accepted shapes.
    with pytest.raises(ValueError, match=r"diagonal, shape \(6,\)"):
        gic.Controller.lie_group(kp, kr, [1.0, 2.0])
    with pytest.raises(gic.ControlError, match="not positive definite"):
        gic.Controller.lie_group([1.0, -1.0, 1.0], kr, kd)


def test_step_refuses_an_arm_other_than_the_checked_one():
    arm = gic.Arm.ur5e().with_armature(0.1)
    safe = gic.SafeController(gic.Controller.lie_group(100.0, 100.0, 50.0),
                              gic.Limits.ur5e(), 0.002, arm=arm)
    target = arm.forward_kinematics(Q6)
    safe.step(arm, Q6, np.zeros(6), target)
    # An equal model built again passes; a different one is refused.
    safe.step(gic.Arm.ur5e().with_armature(0.1), Q6, np.zeros(6), target)
    for other in [gic.Arm.ur5e(), arm.with_armature(0.2),
                  arm.with_payload(1.0, [0, 0, 0.05], np.eye(3) * 1e-3)]:
        with pytest.raises(ValueError, match="not the model"):
            safe.step(other, Q6, np.zeros(6), target)
    # Unchecked (no arm=): any arm is taken, as before.
    free = gic.SafeController(gic.Controller.lie_group(100.0, 100.0, 50.0),
                              gic.Limits.ur5e(), 0.002)
    free.step(gic.Arm.ur5e(), Q6, np.zeros(6), target)


def _stated_default(doc, option):
    """The number a docstring gives as `option`'s default."""
    m = re.search(re.escape(option) + r"[^.]*?default (-?[0-9.e−]+)", doc.replace("\n", " "))
    assert m, f"no default stated for {option} in: {doc}"
    return float(m.group(1).replace("−", "-").rstrip("."))


def test_stated_defaults_are_the_code_s():
    c = gic.Controller.lie_group(100.0, 100.0, 50.0)
    for build in (gic.Controller.lie_group, gic.Controller.lie_algebra,
                  gic.Controller.lie_algebra_exact):
        doc = build.__doc__ or ""
        if "null_space_damping" in doc and "default" in doc:
            assert _stated_default(doc, "null_space_damping") == c.null_space_damping
    assert c.null_space_damping == 1.0
    arm = gic.Arm.ur5e().with_armature(0.1)
    safe = gic.SafeController(c, gic.Limits.ur5e(), 0.002, arm=arm)
    doc = gic.SafeController.__doc__ or ""
    assert _stated_default(doc, "tank_reserve") == safe.tank_reserve


def test_stubs_carry_the_runtime_docstrings():
    """Every class, method and property in _gic.pyi has a docstring (what
    editors show), and it is the extension's own (regenerate the stubs'
    docstrings when a Rust doc comment changes)."""
    import ast
    import inspect
    import pathlib

    stub = pathlib.Path(gic.__file__).with_name("_gic.pyi")
    tree = ast.parse(stub.read_text())
    checked = 0
    for cls in [n for n in tree.body if isinstance(n, ast.ClassDef)]:
        runtime = getattr(gic._gic, cls.name)
        assert ast.get_docstring(cls), f"{cls.name} has no docstring in the stub"
        for f in [n for n in cls.body if isinstance(n, ast.FunctionDef)]:
            if f.name.startswith("__") and f.name != "__new__":
                continue
            obj = runtime.__dict__.get(f.name)
            obj = getattr(obj, "__func__", obj)
            want = inspect.cleandoc(obj.__doc__ or "") if obj is not None else ""
            if f.name == "__new__" or not want:
                continue
            assert ast.get_docstring(f) == want, f"{cls.name}.{f.name}: stub docstring differs"
            checked += 1
    assert checked >= 80, checked


def _group_velocity(tr, t, h=1e-4):
    a, b = tr.desired(t - h)[0], tr.desired(t + h)[0]
    return gic.se3.log(a.inverse() * b) / (2 * h)


def test_trajectories_match_finite_differences():
    start = gic.Pose(gic.so3.exp([0.3, -1.1, 0.7]), [0.5, 0.1, 0.4])
    goal = gic.Pose(gic.so3.exp([-0.9, 0.4, 1.6]), [-0.5, 0.3, 0.5])
    for tr in [gic.Trajectory.minimum_jerk(start, goal, 2.0),
               gic.Trajectory.paper_cubic(start, goal, 2.0),
               gic.Trajectory.circle(start, [0.4, 0.0, 0.35], [0.2, -0.3, 1.0], 4.0)]:
        for t in np.linspace(0.1, 1.9, 10):
            pose, v, a = tr.desired(t)
            assert isinstance(pose, gic.Pose) and v.shape == (6,) and a.shape == (6,)
            np.testing.assert_allclose(v, _group_velocity(tr, t), rtol=0, atol=1e-7 * max(1, np.linalg.norm(v)))
            h = 1e-5
            fd_a = (tr.desired(t + h)[1] - tr.desired(t - h)[1]) / (2 * h)
            np.testing.assert_allclose(a, fd_a, rtol=0, atol=1e-7 * max(1, np.linalg.norm(a)))
    mj = gic.Trajectory.minimum_jerk(start, goal, 2.0)
    for t in [0.0, 2.0, 3.0]:
        assert not mj.desired(t)[1].any() and not mj.desired(t)[2].any()
    held = gic.Trajectory.constant(goal).desired(5.0)
    np.testing.assert_array_equal(held[0].matrix(), goal.matrix())
    with pytest.raises(ValueError, match="duration"):
        gic.Trajectory.minimum_jerk(start, goal, 0.0)
    with pytest.raises(ValueError, match="axis"):
        gic.Trajectory.circle(start, [0, 0, 0], [0, 0, 0], 1.0)


def test_stiffness_matching_and_scaled_gains():
    kp, kr = np.diag([300.0, 200.0, 100.0]), np.diag([30.0, 20.0, 25.0])
    k_star = np.zeros((6, 6))
    k_star[:3, :3] = kp
    k_star[3:, 3:] = np.trace(kr) * np.eye(3) - kr   # GIC-1's static stiffness
    got_kp, got_kr = gic.match_lie_group(k_star)
    np.testing.assert_allclose(got_kp, kp, rtol=1e-15)
    np.testing.assert_allclose(got_kr, kr, rtol=1e-14)
    np.testing.assert_array_equal(gic.match_lie_algebra(k_star), k_star)
    coupled = k_star.copy()
    coupled[0, 3] = coupled[3, 0] = 5.0
    with pytest.raises(gic.ControlError, match="stiffness"):
        gic.match_lie_group(coupled)
    panda = gic.Arm.from_urdf(str(DATA / "panda.urdf"), "panda_link0", "panda_link8")
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    g = gic.scaled_paper_gains(panda, q, panda.limits.effort, 0.1, 0.5)
    assert 0 < g["scale"] < 1 and g["joint"] >= 4
    assert g["stiffness"] == 100 * g["scale"] and g["damping"] == pytest.approx(50 * g["scale"] ** 0.5, rel=1e-15)
    # The rule: the bound on every joint's pull is share · limit at the worst joint.
    jb = panda.body_jacobian(q)
    pull = g["stiffness"] * (np.linalg.norm(jb[:3], axis=0) * 0.1 + 2 * np.linalg.norm(jb[3:], axis=0) * 0.5)
    assert np.all(pull <= 0.5 * panda.limits.effort * (1 + 1e-12))
    assert np.max(pull / panda.limits.effort) == pytest.approx(0.5, rel=1e-12)
    with pytest.raises(gic.ControlError):
        gic.scaled_paper_gains(panda, q, panda.limits.effort, 0.1, 0.5, share=2.0)
