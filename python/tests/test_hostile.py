"""No input reaches a Rust panic, and bad input gets a named error.

Every entry of the module is called with each argument in turn replaced by
a hostile value: wrong shapes (empty, short, long, 2-D, 0-d), wrong types
and dtypes (strings, complex, objects, None), NaN, ±inf, huge and
subnormal values, wrong-size arms. A pyo3 `PanicException` (a
`BaseException`, not an `Exception`) fails the test wherever it comes from;
the only exceptions allowed are `ValueError` (which `gic.GicError` and its
subclasses are), `TypeError`, and `OSError` for a URDF path that cannot be
read. Then the promises on finite input:
`SafeController.step` returns finite torques within the limits for every
finite state (Hypothesis), and NaN gets the library's error.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import gic

from conftest import laws

UR5E = gic.Arm.ur5e().with_armature(0.1)
Q6 = np.array([0.2, -0.5, 0.4, 0.6, -0.5, 0.2])
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
TARGET = UR5E.forward_kinematics(Q6 + 0.1)


@pytest.fixture(scope="module")
def panda(panda_xml):
    return gic.Arm.from_urdf(panda_xml, "panda_link0", "panda_link8").with_armature(0.1)


def hostile_vectors(n):
    """Values that are not a float vector of length n, or are hostile ones."""
    return [
        [],
        np.zeros(0),
        np.zeros(max(n - 1, 1)),
        np.zeros(n + 1),
        np.zeros((n, 1)),
        np.zeros((1, n)),
        np.zeros((n, n)),
        np.float64(1.0),
        np.array(1.0),
        1.0,
        None,
        "abc",
        ["a"] * n,
        [[1.0]] * n,
        np.full(n, 1j),
        np.array([object()] * n),
        [10**400] * n,
        {"q": 1},
        object(),
        np.full(n, np.nan),
        np.full(n, np.inf),
        np.full(n, -np.inf),
        np.full(n, 1e300),
        np.full(n, -1e300),
        np.full(n, 1e-320),
        np.full(n, np.finfo(float).max),
        np.arange(n, dtype=np.int64),
        np.ones(n, dtype=bool),
        np.ones(2 * n)[::2],
    ]


def hostile_matrices(r, c):
    return [
        np.zeros((r, c + 1)),
        np.zeros((r * c,)),
        np.zeros((0, 0)),
        np.zeros((r, c, 1)),
        np.full((r, c), np.nan),
        np.full((r, c), np.inf),
        np.full((r, c), 1e300),
        np.full((r, c), -1e300),
        -np.eye(r, c),
        np.zeros((r, c)),
        np.eye(r, c) * 1.0001,
        np.ones((r, c)),
        "matrix",
        [[1.0, 2.0], [3.0]],
        np.eye(r, c, dtype=np.complex128),
        np.eye(2 * r, 2 * c)[::2, ::2],
        -1.0,
        math.nan,
        math.inf,
        1e300,
    ]


def hostile_poses():
    skew = np.eye(4)
    skew[0, 1] = 0.5
    reflect = np.diag([1.0, 1.0, -1.0, 1.0])
    last = np.eye(4)
    last[3, 0] = 1e-9
    huge = np.eye(4)
    huge[:3, 3] = 1e300
    return hostile_matrices(4, 4) + [skew, reflect, last, huge, np.eye(4).T.copy(), gic.Arm.ur5e()]


def hostile_arms(panda):
    return [None, "ur5e", 1.0, np.zeros(6), panda, gic.Limits.ur5e()]


def call_all(name, f, args, slots):
    """Call f with each slot's every hostile value; returns the count."""
    calls = 0
    for i, values in slots.items():
        for h in values:
            a = list(args)
            a[i] = h
            calls += 1
            try:
                f(*a)
            except (ValueError, TypeError, OSError):
                pass
            except BaseException as e:  # a PanicException lands here
                raise AssertionError(f"{name}: argument {i} = {h!r:.60} raised {type(e).__name__}: {e}") from e
    return calls


def entries(panda, xml):
    """(name, callable, good arguments, {slot: hostile values})."""
    c = laws()
    arm7 = panda
    hv6, hv7, hv3 = hostile_vectors(6), hostile_vectors(7), hostile_vectors(3)
    hp = hostile_poses()
    ha = hostile_arms(panda)
    safe6 = gic.SafeController(c["gic2"], gic.Limits.ur5e(), 0.002)
    safe7 = gic.SafeController(c["gic1"], gic.Limits.from_arm(arm7), 0.001)
    posture = gic.Posture(READY, 10.0, 2.0)  # 7 joints
    t7 = arm7.forward_kinematics(READY + 0.1)
    v = np.full(6, 0.1)
    out = [
        ("so3.exp", gic.so3.exp, [np.zeros(3)], {0: hv3}),
        ("so3.log", gic.so3.log, [np.eye(3)], {0: hostile_matrices(3, 3)}),
        ("se3.exp", gic.se3.exp, [np.zeros(6)], {0: hv6}),
        ("se3.log", gic.se3.log, [TARGET], {0: hp}),
        ("Pose", gic.Pose, [np.eye(3), np.zeros(3)], {0: hostile_matrices(3, 3), 1: hv3}),
        ("Pose.from_matrix", gic.Pose.from_matrix, [np.eye(4)], {0: hp}),
        ("Pose.__mul__", lambda a, b: a * b, [TARGET, TARGET], {1: hp}),
        ("Arm.from_urdf", gic.Arm.from_urdf, [xml, "panda_link0", "panda_link8"],
         {0: ["", "<", "<robot", "<robot name='x'/>", "no/such/file.urdf", None, 1.0, b"<robot/>"],
          1: [None, 1.0, ""], 2: [None, ""]}),
        ("Arm.with_armature", UR5E.with_armature, [0.1], {0: hv6}),
        ("Arm.with_tool", UR5E.with_tool, [TARGET], {0: hp}),
        ("Arm.with_payload", UR5E.with_payload, [1.0, np.zeros(3), np.eye(3) * 1e-3],
         {0: [math.nan, -1.0, math.inf, 1e300, "1", None], 1: hv3, 2: hostile_matrices(3, 3)}),
        ("Controller.lie_group", gic.Controller.lie_group, [100.0, 100.0, 50.0],
         {0: hostile_matrices(3, 3), 1: hostile_matrices(3, 3), 2: hostile_matrices(6, 6)}),
        ("Controller.lie_algebra", gic.Controller.lie_algebra, [100.0, 100.0, 50.0],
         {0: hostile_matrices(3, 3), 2: hostile_matrices(6, 6)}),
        ("Controller.lie_algebra_exact", gic.Controller.lie_algebra_exact, [100.0, 100.0, 50.0],
         {1: hostile_matrices(3, 3), 2: hostile_matrices(6, 6)}),
        ("Posture", gic.Posture, [READY, 10.0, 2.0], {0: hv7, 1: hostile_matrices(7, 7), 2: hostile_matrices(7, 7)}),
        ("Limits", gic.Limits, [np.full(6, 28.0), np.full(6, 3.0), None, np.full(6, -1.0), np.ones(6)],
         {0: hv6 + hv7, 1: hv6 + hv7, 2: hv6, 3: hv6 + hv7, 4: hv6 + [-np.ones(6), np.full(6, -np.inf)]}),
        ("Limits.from_arm", gic.Limits.from_arm, [arm7, None], {0: ha, 1: hv7}),
        ("SafeController", gic.SafeController, [c["gic1"], gic.Limits.ur5e(), 0.002],
         {0: [None, 1.0, UR5E], 1: [None, np.zeros(6), UR5E], 2: [math.nan, 0.0, -1.0, math.inf, 1e300, 1e-320, "x", None]}),
        ("SafeController(arm=)", lambda a: gic.SafeController(c["gic1"], gic.Limits.ur5e(), 0.002, arm=a),
         [UR5E], {0: ha + [gic.Arm.ur5e(), gic.Arm.ur5e_seo2024()]}),
        ("SafeController(options)",
         lambda e, s, m, b: gic.SafeController(c["gic1"], gic.Limits.ur5e(), 0.002,
                                               elastic_bound=e, stiffness_scale=s, sampling_margin=m, blend=b),
         [21.0, 1.0, 1.0, (3e-4, 3e-3)],
         {0: [math.nan, 0.0, -1.0, math.inf, "x"], 1: [math.nan, 0.0, 2.0, -1.0], 2: [math.nan, 0.0, 2.0, 3.0],
          3: [(math.nan, 1.0), (1.0, 0.5), (0.0, 0.0), (0.1,), "x", (1e-300, 1e300)]}),
    ]
    # The newer options, each then stepped (an accepted value must still step
    # within the limits): 6 joints with a rate limit, and 7 with a posture.
    rate6 = gic.Limits(np.full(6, 28.0), np.full(6, 3.0), np.full(6, 100.0))
    rate7 = gic.Limits.from_arm(arm7, np.full(7, 100.0))
    hostile_reserves = [math.nan, 0.0, -1.0, math.inf, -math.inf, 1e-320, 1e300, "x", "5", [5.0], np.zeros(6)]
    hostile_initial = ["Gravity", "", "zero ", "gravity\0", b"zero", ["zero"], np.array("zero"), np.full(6, np.nan).tolist()]
    hostile_postures = [1.0, "x", UR5E, posture, gic.Posture(Q6, 1.0, 1.0), np.zeros(7), gic.Limits.ur5e()]

    def stepped(safe, arm, q, target):
        step = safe.step(arm, q, np.zeros(arm.dof), target, v, v)
        assert np.all(np.isfinite(step.tau)) and np.all(np.abs(step.tau) <= safe.limits.torque)
        return step

    def stepped_with(safe, arm, q, target, wrench):
        step = safe.step(arm, q, np.zeros(arm.dof), target, v, v, wrench=wrench)
        assert np.all(np.isfinite(step.tau)) and np.all(np.abs(step.tau) <= safe.limits.torque)
        assert np.isfinite(safe.lyapunov(arm, q, np.zeros(arm.dof), target, wrench=wrench))
        return step

    def set_then_step(safe, law, arm, q, target):
        stepped(safe, arm, q, target)
        safe.set_controller(law)
        assert safe.requested_controller.law == law.law
        return stepped(safe, arm, q, target)

    for tag, arm, limits, q, target, hv, good_posture in [
        ("6", UR5E, rate6, Q6, TARGET, hv6, None),
        ("7", arm7, rate7, READY, t7, hv7, posture),
    ]:
        out.append((
            f"SafeController{tag}(tank_reserve=, initial_torque=, posture=).step",
            lambda r, i, p, arm=arm, limits=limits, q=q, target=target: stepped(
                gic.SafeController(c["gic2"], limits, 0.002, arm=arm, tank_reserve=r, initial_torque=i, posture=p),
                arm, q, target),
            [0.5, "zero", good_posture],
            {0: hostile_reserves, 1: hv + hostile_initial, 2: hostile_postures},
        ))
    # Issue 23 and 24's keywords, each then stepped with a feed-forward wrench.
    hostile_gravity = ["Arm", "", "arm ", "payload", b"arm", 1, ["arm"], np.array("arm"), "arm\0"]
    hostile_caps = [(math.nan, 1.0), (1.0, math.nan), (0.0, 1.0), (1.0, -1.0), (1.0,), (1.0, 2.0, 3.0), "x", 5.0,
                    (-math.inf, 1.0), ("1", 1.0)]
    hostile_energy = [math.nan, 0.0, -1.0, math.inf, -math.inf, "x", [1.0], np.zeros(6)]
    hostile_modal = ["x", [True], np.zeros(6), object()]
    for tag, arm, limits, q, target, hv in [("6", UR5E, rate6, Q6, TARGET, hv6), ("7", arm7, rate7, READY, t7, hv7)]:
        out.append((
            f"SafeController{tag}(robot_gravity=, max_wrench=, impact_energy=, modal_damping=).step",
            lambda g, w, e, m, f, arm=arm, limits=limits, q=q, target=target: stepped_with(
                gic.SafeController(c["gic1"], limits, 0.002, arm=arm, robot_gravity=g, max_wrench=w,
                                   impact_energy=e, modal_damping=m),
                arm, q, target, f),
            ["arm", (30.0, 5.0), 0.52, True, np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.5])],
            {0: hostile_gravity, 1: hostile_caps, 2: hostile_energy, 3: hostile_modal, 4: hv6},
        ))
        out.append((
            f"SafeController{tag}.set_controller",
            lambda law, arm=arm, limits=limits, q=q, target=target: set_then_step(
                gic.SafeController(c["gic1"], limits, 0.002, arm=arm), law, arm, q, target),
            [c["gic2"]],
            {0: [None, 1.0, "gic2", UR5E, gic.Limits.ur5e(), posture, [c["gic2"]]]},
        ))
    out.append(("SafeStep.command", safe6.step(UR5E, Q6, np.zeros(6), TARGET).command, ["arm"],
                {0: hostile_gravity}))
    for arm, q, hv, target, tag in [(UR5E, Q6, hv6, TARGET, "6"), (arm7, READY, hv7, t7, "7")]:
        qd = np.zeros(arm.dof)
        for meth in ["forward_kinematics", "body_jacobian", "mass_matrix", "gravity"]:
            out.append((f"Arm{tag}.{meth}", getattr(arm, meth), [q], {0: hv}))
        for meth in ["body_jacobian_dot", "coriolis_matrix"]:
            out.append((f"Arm{tag}.{meth}", getattr(arm, meth), [q, qd], {0: hv, 1: hv}))
        for meth in ["inverse_dynamics", "forward_dynamics"]:
            out.append((f"Arm{tag}.{meth}", getattr(arm, meth), [q, qd, qd], {0: hv, 1: hv, 2: hv}))
        for name, law in c.items():
            for meth in ["torque", "lyapunov"]:
                out.append((f"{name}.{meth} ({tag} joints)", getattr(law, meth), [arm, q, qd, target, v, v],
                            {0: ha, 1: hv, 2: hv, 3: hp, 4: hv6, 5: hv6}))
                out.append((f"{name}.{meth} wrench ({tag} joints)",
                            lambda w, f=getattr(law, meth), arm=arm, q=q, qd=qd, target=target: f(
                                arm, q, qd, target, v, v, wrench=w),
                            [v], {0: hv6}))
        out.append((f"gic1.torque posture ({tag} joints)",
                    lambda a, q, qd, p, post: c["gic1"].torque(a, q, qd, p, posture=post),
                    [arm, q, qd, target, gic.Posture(q, 10.0, 2.0)],
                    {0: ha, 1: hv, 4: [None, 1.0, UR5E, gic.Posture(Q6, 1.0, 1.0), posture]}))
        safe = safe6 if arm.dof == 6 else safe7
        for meth in ["step", "lyapunov"]:
            out.append((f"SafeController{tag}.{meth}", getattr(safe, meth), [arm, q, qd, target, v, v],
                        {0: ha, 1: hv, 2: hv, 3: hp, 4: hv6, 5: hv6}))
            out.append((f"SafeController{tag}.{meth} wrench",
                        lambda w, f=getattr(safe, meth), arm=arm, q=q, qd=qd, target=target: f(
                            arm, q, qd, target, v, v, wrench=w),
                        [v], {0: hv6}))
    for name in ["potential_energy", "elastic_force"]:
        out.append((f"gic2.{name}", getattr(c["gic2"], name), [TARGET, TARGET], {0: hp, 1: hp}))
    return out


def test_hostile_inputs_never_panic(panda, panda_xml):
    calls = 0
    names = set()
    for name, f, args, slots in entries(panda, panda_xml):
        f(*args)  # the good arguments work
        calls += call_all(name, f, args, slots)
        names.add(name)
    assert len(names) >= 50 and calls > 2000


def test_every_public_callable_is_in_the_hostile_table(panda, panda_xml):
    """The table covers every method and function of the module."""
    covered = {n.split(" ")[0].split("(")[0] for n, *_ in entries(panda, panda_xml)}
    covered = {n.replace("Arm6", "Arm").replace("Arm7", "Arm").replace("SafeController6", "SafeController")
               .replace("SafeController7", "SafeController") for n in covered}
    covered |= {"gic1.torque", "gic1.lyapunov"}
    methods = {"torque", "lyapunov", "potential_energy", "elastic_force"}
    for cls in [gic.Arm, gic.Pose, gic.Controller, gic.Limits, gic.SafeController, gic.SafeStep, gic.Posture]:
        for attr, value in vars(cls).items():
            if attr.startswith("_") or not callable(value):
                continue
            if cls is gic.Controller and attr in methods:
                assert f"gic2.{attr}" in covered or f"gic1.{attr}" in covered, attr
                continue
            # Constructors without arguments and argument-free accessors cannot take hostile input.
            if attr in {"ur5e", "ur10e", "franka_panda", "ur5e_seo2024", "identity", "matrix", "inverse", "reset",
                        "joint_names", "link_names", "frozen_joints", "as_dict", "gravity_compensated",
                        "is_nominal"}:
                continue
            assert f"{cls.__name__}.{attr}" in covered, f"{cls.__name__}.{attr} is not tested"


def test_nan_gives_the_library_errors(panda):
    c = laws()["gic1"]
    nan_q = Q6.copy()
    nan_q[3] = np.nan
    with pytest.raises(gic.ControlError, match=r"joint position q entry 3 \(0-based\) is NaN") as e:
        c.torque(UR5E, nan_q, np.zeros(6), TARGET)
    assert e.value.kind == "NonFiniteInput"
    safe = gic.SafeController(c, gic.Limits.ur5e(), 0.002)
    with pytest.raises(gic.ControlError) as e:
        safe.step(UR5E, Q6, np.full(6, np.inf), TARGET)
    assert e.value.kind == "NonFiniteInput"
    with pytest.raises(gic.RobotError, match="Position entry 3") as e:
        UR5E.gravity(nan_q)
    assert e.value.kind == "NonFinite"
    with pytest.raises(gic.RobotError, match="Velocity entry 0"):
        UR5E.coriolis_matrix(Q6, [np.nan] + [0.0] * 5)
    with pytest.raises(gic.RobotError, match="Acceleration entry 5"):
        UR5E.inverse_dynamics(Q6, np.zeros(6), [0.0] * 5 + [np.inf])
    with pytest.raises(gic.RobotError, match="Torque entry 1"):
        UR5E.forward_dynamics(Q6, np.zeros(6), [0.0, np.nan, 0, 0, 0, 0])
    with pytest.raises(gic.GeometryError, match="NaN or infinite"):
        gic.Pose.from_matrix(np.full((4, 4), np.nan))
    with pytest.raises(gic.GeometryError):
        gic.so3.exp([np.nan, 0, 0])
    with pytest.raises(gic.ControlError, match="K_p") as e:
        gic.Controller.lie_group(np.full((3, 3), np.nan), 1.0, 1.0)
    assert e.value.kind == "BadGain"
    with pytest.raises(gic.ControlError, match="joint index 2"):
        gic.Limits([1, 1, np.nan, 1, 1, 1], np.ones(6))


def test_huge_values_overflow_into_the_library_error():
    """Finite but absurd speeds: the plain law refuses (NonFiniteTorque, or
    the dynamics' Overflow), the safety layer still commands a torque within
    the limits."""
    c = laws()["gic2"]
    qd = np.full(6, 1e308)
    with pytest.raises(gic.RobotError, match="overflowed") as e:
        UR5E.inverse_dynamics(Q6, qd, np.zeros(6))  # quadratic in q̇
    assert e.value.kind == "Overflow"
    with pytest.raises(gic.ControlError) as e:
        c.torque(UR5E, Q6, qd, TARGET)
    assert e.value.kind == "NonFiniteTorque"
    step = gic.SafeController(c, gic.Limits.ur5e(), 0.002).step(UR5E, Q6, qd, TARGET)
    assert np.all(np.isfinite(step.tau)) and np.all(np.abs(step.tau) <= gic.Limits.ur5e().torque)


def test_shape_errors_name_the_argument_and_the_shape():
    c = laws()["gic1"]
    with pytest.raises(ValueError, match=r"^qd: expected shape \(6,\), got \(7,\)$"):
        c.torque(UR5E, Q6, np.zeros(7), TARGET)
    with pytest.raises(ValueError, match=r"^q: expected shape \(6,\), got \(2, 3\)$"):
        UR5E.gravity(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"^velocity: expected shape \(6,\), got \(0,\)$"):
        c.torque(UR5E, Q6, Q6, TARGET, [])
    with pytest.raises(ValueError, match=r"^kd \(or its diagonal, shape \(6,\), or a number k for k·I\): expected shape \(6, 6\), got \(3, 3\)$"):
        gic.Controller.lie_group(1.0, 1.0, np.eye(3))
    with pytest.raises(TypeError, match=r"^q: expected a real-valued array-like of shape \(6,\).*complex128"):
        UR5E.gravity(np.full(6, 1j))
    with pytest.raises(TypeError, match=r"^pose \(a gic.Pose or a 4×4 matrix\): expected a real-valued"):
        c.torque(UR5E, Q6, Q6, "target")



def test_joint_count_mismatches_name_both_counts(panda):
    c = laws()["gic1"]
    with pytest.raises(ValueError, match="^posture has 6 joints but the arm has 7$"):
        c.torque(panda, READY, np.zeros(7), TARGET, posture=gic.Posture(Q6, 1.0, 1.0))
    safe = gic.SafeController(c, gic.Limits.ur5e(), 0.002)
    with pytest.raises(ValueError, match="^the safe controller has 6 joints but the arm has 7$"):
        safe.step(panda, READY, np.zeros(7), TARGET)
    with pytest.raises(ValueError, match="^limits has 6 joints but the arm has 7$"):
        gic.SafeController(c, gic.Limits.ur5e(), 0.002, arm=panda)

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    q=hnp.arrays(np.float64, 6, elements=finite),
    qd=hnp.arrays(np.float64, 6, elements=finite),
    xi=hnp.arrays(np.float64, 6, elements=st.floats(-3.0, 3.0)),
    v=hnp.arrays(np.float64, 6, elements=finite),
    law=st.sampled_from(["gic1", "gic2", "gic2_exact"]),
)
def test_safe_step_is_total_and_within_limits_on_finite_input(q, qd, xi, v, law):
    safe = gic.SafeController(laws()[law], gic.Limits.ur5e(), 0.002, arm=UR5E)
    target = gic.se3.exp(xi)
    for _ in range(2):  # the second step with the tank the first one left
        step = safe.step(UR5E, q, qd, target, v, v)
        assert np.all(np.isfinite(step.tau))
        assert np.all(np.abs(step.tau) <= gic.Limits.ur5e().torque)
        assert np.all(np.isfinite(step.gravity_compensated()))
        assert step.tank >= 0.0 and 0.0 <= step.tank_weight <= 1.0 and step.dissipation >= 0.0
        assert np.all(np.isfinite(step.guard_torque))  # (the barrier's damping is not capped)
        assert safe.tank_content is not None and math.isfinite(safe.tank_content)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    q=hnp.arrays(np.float64, 7, elements=st.floats(-4.0, 4.0)),
    qd=hnp.arrays(np.float64, 7, elements=finite),
    initial=hnp.arrays(np.float64, 7, elements=finite),
    reserve=st.floats(min_value=1e-300, max_value=1e300),
)
def test_the_options_keep_the_step_total(panda, q, qd, initial, reserve):
    """Any finite initial torque and any positive tank reserve: the first
    rate-limited step of the 7-joint layer with a posture is still within
    the limits."""
    limits = gic.Limits.from_arm(panda, np.full(7, 1000.0))
    safe = gic.SafeController(laws()["gic1"], limits, 0.001, tank_reserve=reserve, initial_torque=initial,
                              posture=gic.Posture(READY, 10.0, 2.0))
    step = safe.step(panda, q, qd, panda.forward_kinematics(READY))
    assert np.all(np.isfinite(step.tau)) and np.all(np.abs(step.tau) <= limits.torque)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    q=hnp.arrays(np.float64, 6, elements=finite),
    qd=hnp.arrays(np.float64, 6, elements=finite),
    xi=hnp.arrays(np.float64, 6, elements=st.floats(-3.0, 3.0)),
    wrench=hnp.arrays(np.float64, 6, elements=finite),
    cap=st.tuples(st.floats(1e-3, 1e6), st.floats(1e-3, 1e6)),
    energy=st.floats(1e-6, 1e6),
    modal=st.booleans(),
    robot=st.sampled_from(["arm", "arm_and_payload", "none"]),
    law=st.sampled_from(["gic1", "gic2", "gic2_exact"]),
    other=st.sampled_from(["gic1", "gic2", "gic2_exact"]),
)
def test_contact_options_and_run_time_changes_keep_the_step_total(
        q, qd, xi, wrench, cap, energy, modal, robot, law, other):
    """Issues 23 and 24's options, any finite feed-forward wrench, a target
    jump and a change of law between steps: a finite torque within the
    limits, a tank ≥ 0, and (GIC-1, GIC-2) the elastic wrench within the cap."""
    rate = gic.Limits(gic.Limits.ur5e().torque, gic.Limits.ur5e().joint_speed, np.full(6, 1000.0))
    safe = gic.SafeController(laws()[law], rate, 0.002, arm=UR5E, max_wrench=cap, impact_energy=energy,
                              modal_damping=modal, robot_gravity=robot)
    for i, target in enumerate([gic.se3.exp(xi), TARGET, gic.se3.exp(-xi)]):
        if i == 1:
            safe.set_controller(laws()[other])
        step = safe.step(UR5E, q, qd, target, wrench=wrench)
        assert np.all(np.isfinite(step.tau)) and np.all(np.abs(step.tau) <= rate.torque)
        assert np.all(np.isfinite(step.command(robot)))
        assert step.tank >= 0.0 and step.change_spill >= 0.0 and np.isfinite(step.change_energy)
        assert np.isfinite(step.position_error) and 0.0 <= step.rotation_error <= math.pi
        if safe.controller.law != "gic2_exact" and not step.clamped:
            assert np.linalg.norm(step.f_g[:3]) <= cap[0] * (1 + 1e-9)
            assert np.linalg.norm(step.f_g[3:]) <= cap[1] * (1 + 1e-9)


@settings(max_examples=200, deadline=None)
@given(
    q=hnp.arrays(np.float64, 6, elements=st.floats(allow_infinity=True, allow_nan=True, width=64)),
    qd=hnp.arrays(np.float64, 6, elements=st.floats(allow_infinity=True, allow_nan=True, width=64)),
)
def test_any_float_state_is_a_torque_or_the_library_error(q, qd):
    safe = gic.SafeController(laws()["gic1"], gic.Limits.ur5e(), 0.002)
    if np.all(np.isfinite(q)) and np.all(np.isfinite(qd)):
        assert np.all(np.abs(safe.step(UR5E, q, qd, TARGET).tau) <= gic.Limits.ur5e().torque)
    else:
        with pytest.raises(gic.ControlError, match=r"entry \d \(0-based\) is (NaN|inf|-inf): every input must be finite"):
            safe.step(UR5E, q, qd, TARGET)


@settings(max_examples=200, deadline=None)
@given(psi=hnp.arrays(np.float64, 3, elements=st.floats(-1.8, 1.8)))
def test_so3_log_inverts_exp(psi):
    assert np.max(np.abs(gic.so3.log(gic.so3.exp(psi)) - psi)) <= 1e-14


@settings(max_examples=200, deadline=None)
@given(xi=hnp.arrays(np.float64, 6, elements=st.floats(-1.8, 1.8)))
def test_se3_log_inverts_exp(xi):
    assert np.max(np.abs(gic.se3.log(gic.se3.exp(xi)) - xi)) <= 1e-13
