"""The Python API: names, shapes, conventions, errors and docstrings, with
values checked against independent references where one exists (the golden
state of REFERENCE §3, computed by another rigid-body library; NumPy's own
matrix products)."""

import pathlib
import re

import numpy as np
import pytest

import gic

from conftest import DATA, laws

PI = np.pi
Q6 = np.array([0.2, -0.5, 0.4, 0.6, -0.5, 0.2])
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def test_golden_state_of_an_independent_library():
    """REFERENCE §3: the bare UR5e table at one state, by another engine."""
    arm = gic.Arm.ur5e()
    q = np.array([0, -PI / 2, PI / 2, 0, PI / 2, 0])
    qd = np.array([0.029372429605269534, 1.0414507390976082, 0.4191515008275788,
                   0.7253128420855712, -1.225513184810863, 0.12343146412946626])
    qdd = np.array([0.03108894520139982, 1.4853575067715226, -0.5549437639433696,
                    0.39273626882885226, -1.7629934306179855, -0.4494727955570852])
    g = [0, -19.000019428650003, -19.000019428650003, -0.56086678665, 0, 0]
    np.testing.assert_allclose(arm.gravity(q), g, rtol=0, atol=1e-12)
    m = arm.mass_matrix(q)
    np.testing.assert_allclose(
        np.diag(m),
        [0.9444255305872653, 2.380824530513565, 0.780367128013565, 0.023240554227564998,
         0.005351524405565001, 0.00025756], rtol=1e-12)
    assert m[0, 1] == pytest.approx(-0.3724113271499995, rel=1e-12)
    assert m[1, 2] == pytest.approx(0.7012974505135651, rel=1e-12)
    assert m[0, 4] == pytest.approx(-0.027774761278565006, rel=1e-12)
    tau = [-0.011919298300120227, -17.028034204381573, -17.663940445899236,
           -0.43495737845982935, -0.010964153193962947, 0.0005618530566127371]
    np.testing.assert_allclose(arm.inverse_dynamics(q, qd, qdd), tau, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(arm.mass_matrix(q) @ qdd + arm.coriolis_matrix(q, qd) @ qd + arm.gravity(q),
                               tau, rtol=1e-12, atol=1e-14)
    g0 = arm.forward_kinematics(q)
    np.testing.assert_allclose(g0.translation, [-0.4918, -0.1333, 0.4878], atol=1e-12)
    np.testing.assert_allclose(g0.rotation, [[0, 0, -1], [-1, 0, 0], [0, 1, 0]], atol=1e-15)
    jb = [[0.4918, 0, 0, 0, -0.0996, 0],
          [0, -0.4918, -0.4918, -0.0996, 0, 0],
          [-0.1333, 0.3253, -0.0997, -0.0997, 0, 0],
          [0, 1, 1, 1, 0, 0],
          [1, 0, 0, 0, -1, 0],
          [0, 0, 0, 0, 0, 1]]
    np.testing.assert_allclose(arm.body_jacobian(q), jb, atol=1e-12)


def test_seo2024_check_value():
    """REFERENCE §4: the authors' model's gravity at their state."""
    q = [-0.742731889, -1.296449607, 1.698448623, -3.325640054, -1.79093171, -0.571383098]
    np.testing.assert_allclose(gic.Arm.ur5e_seo2024().gravity(q),
                               [0, -34.5935, -22.7070, -0.66581, -0.015871, 0], atol=5e-4)


def test_array_likes_give_the_same_bits():
    arm = gic.Arm.ur5e()
    want = arm.gravity(Q6)
    strided = np.zeros(12)
    strided[::2] = Q6
    fortran = np.asfortranarray(np.tile(Q6, (2, 1)))[0]
    for q in [list(Q6), tuple(Q6), strided[::2], fortran, np.array(Q6, dtype=">f8")]:
        assert np.array_equal(arm.gravity(q).view(np.uint64), want.view(np.uint64)), type(q)
    ints = np.array([0, -1, 1, 0, 1, 0])
    assert np.array_equal(arm.gravity(ints), arm.gravity(ints.astype(float)))
    out = arm.mass_matrix(Q6)
    assert out.dtype == np.float64 and out.flags.c_contiguous and out.flags.writeable
    out[0, 0] = 1e9  # a new array: the library is not affected
    assert arm.mass_matrix(Q6)[0, 0] != 1e9
    rot = np.asfortranarray(gic.so3.exp([0.1, 0.2, 0.3]))
    assert np.array_equal(gic.so3.log(rot), gic.so3.log(np.ascontiguousarray(rot)))


def test_pose():
    r = gic.so3.exp([0.3, -0.2, 0.1])
    g = gic.Pose(r, [1.0, 2.0, 3.0])
    m = g.matrix()
    assert m.shape == (4, 4) and np.array_equal(m, g.homogeneous)
    assert np.array_equal(m[:3, :3], g.rotation) and np.array_equal(m[:3, 3], g.translation)
    assert np.array_equal(m[3], [0, 0, 0, 1])
    h = gic.se3.exp([0.1, 0.0, -0.2, 0.5, 0.1, -0.3])
    np.testing.assert_allclose((g * h).matrix(), m @ h.matrix(), atol=1e-15)
    np.testing.assert_allclose((g * g.inverse()).matrix(), np.eye(4), atol=1e-15)
    assert np.array_equal(gic.Pose.from_matrix(m).matrix(), m)
    assert np.array_equal(gic.Pose().matrix(), np.eye(4))
    assert np.array_equal(gic.Pose.identity().matrix(), np.eye(4))
    skew = m.copy()
    skew[0, 0] += 1e-3
    with pytest.raises(gic.GeometryError, match="not orthogonal") as e:
        gic.Pose.from_matrix(skew)
    assert e.value.kind == "NotOrthogonal"
    with pytest.raises(gic.GeometryError, match="last row"):
        gic.Pose.from_matrix(m.T)
    with pytest.raises(gic.GeometryError, match="reflection"):
        gic.Pose(np.diag([1.0, 1.0, -1.0]))
    assert "rotation=" in repr(g) and "translation=" in repr(g)


def test_lie_functions():
    psi = np.array([0.0, 0.0, 3.0])
    r = gic.so3.exp(psi)
    np.testing.assert_allclose(r, [[np.cos(3), -np.sin(3), 0], [np.sin(3), np.cos(3), 0], [0, 0, 1]], atol=1e-15)
    assert gic.so3.log(r)[2] == pytest.approx(3.0, abs=1e-15)
    xi = np.array([0.1, -0.2, 0.3, 0.0, 0.0, 3.0])
    assert np.max(np.abs(gic.se3.log(gic.se3.exp(xi)) - xi)) < 1e-14
    # se3.log takes a Pose or a checked 4×4.
    assert np.array_equal(gic.se3.log(gic.se3.exp(xi)), gic.se3.log(gic.se3.exp(xi).matrix()))
    with pytest.raises(gic.GeometryError):
        gic.so3.log(np.eye(3) * 1.01)


def test_urdf_loading(ur5e_urdf_path, panda_xml):
    by_path = gic.Arm.from_urdf(ur5e_urdf_path, "base", "flange")
    by_str = gic.Arm.from_urdf(str(ur5e_urdf_path), "base", "flange")
    by_xml = gic.Arm.from_urdf(ur5e_urdf_path.read_text(), "base", "flange")
    dh = gic.Arm.ur5e()
    for arm in (by_path, by_str, by_xml):
        assert arm.dof == 6
        assert np.max(np.abs(arm.forward_kinematics(Q6).matrix() - dh.forward_kinematics(Q6).matrix())) < 1e-14
    assert np.array_equal(by_path.gravity(Q6), by_xml.gravity(Q6))
    panda = gic.Arm.from_urdf(panda_xml, "panda_link0", "panda_link8")
    assert panda.dof == 7 and panda.body_jacobian(READY).shape == (6, 7)
    lim = panda.limits
    np.testing.assert_array_equal(lim.effort, [87, 87, 87, 87, 12, 12, 12])
    assert lim.lower.shape == (7,) and np.all(lim.lower < lim.upper)
    assert dh.limits is None
    with pytest.raises(gic.UrdfError, match="supports 6 and 7 joints") as e:
        gic.Arm.from_urdf(ur5e_urdf_path, "base", "link5")
    assert "found 5 moving joints" in str(e.value) and e.value.kind == "WrongJointCount"
    assert e.value.line > 0 and e.value.name == "link5"
    bad = ur5e_urdf_path.read_text().splitlines()
    line = next(i for i, s in enumerate(bad) if "<mass value" in s)
    bad[line] = bad[line].replace("value=", "valeur=")
    with pytest.raises(gic.UrdfError, match=f"^URDF line {line + 1}: ") as e:
        gic.Arm.from_urdf("\n".join(bad), "base", "flange")
    assert e.value.line == line + 1 and e.value.kind == "MissingAttribute"
    with pytest.raises(gic.UrdfError, match="no <link> has this name") as e:
        gic.Arm.from_urdf(panda_xml, "panda_link0", "nowhere")
    assert e.value.name == "nowhere"
    with pytest.raises(FileNotFoundError):
        gic.Arm.from_urdf(pathlib.Path("no/such.urdf"), "a", "b")


def test_exception_hierarchy():
    assert issubclass(gic.GicError, ValueError)
    for e in (gic.GeometryError, gic.ControlError, gic.RobotError):
        assert issubclass(e, gic.GicError)
    assert issubclass(gic.UrdfError, gic.RobotError) and issubclass(gic.ModelError, gic.RobotError)
    assert gic.SUPPORTED_DOF == (6, 7)


def test_arm_variants():
    arm = gic.Arm.ur5e()
    with_a = arm.with_armature(0.1)
    np.testing.assert_allclose(with_a.mass_matrix(Q6) - arm.mass_matrix(Q6), np.eye(6) * 0.1, atol=1e-15)
    np.testing.assert_array_equal(with_a.armature, np.full(6, 0.1))
    assert np.array_equal(arm.with_armature(np.full(6, 0.1)).mass_matrix(Q6), with_a.mass_matrix(Q6))
    with pytest.raises(gic.ModelError, match="armature"):
        arm.with_armature(-1.0)
    tool = gic.se3.exp([0, 0, 0.1, 0, 0, 0.5])
    np.testing.assert_allclose(arm.with_tool(tool).forward_kinematics(Q6).matrix(),
                               arm.forward_kinematics(Q6).matrix() @ tool.matrix(), atol=1e-15)
    loaded = arm.with_payload(1.2, [0, 0, 0.06], np.eye(3) * 1e-3)
    assert loaded.gravity(Q6)[1] < arm.gravity(Q6)[1]
    with pytest.raises(gic.ModelError, match="payload"):
        arm.with_payload(-1.0, np.zeros(3), np.zeros((3, 3)))
    # Ṁ = C + Cᵀ (Christoffel-consistent C), by central differences along q̇.
    qd = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.2])
    h = 1e-6
    mdot = (arm.mass_matrix(Q6 + h * qd) - arm.mass_matrix(Q6 - h * qd)) / (2 * h)
    c = arm.coriolis_matrix(Q6, qd)
    np.testing.assert_allclose(mdot, c + c.T, atol=1e-8)
    jdot = (arm.body_jacobian(Q6 + h * qd) - arm.body_jacobian(Q6 - h * qd)) / (2 * h)
    np.testing.assert_allclose(arm.body_jacobian_dot(Q6, qd), jdot, atol=1e-8)
    tau = arm.inverse_dynamics(Q6, qd, np.ones(6))
    np.testing.assert_allclose(arm.forward_dynamics(Q6, qd, tau), np.ones(6), atol=1e-9)


def test_controllers(panda_xml):
    arm = gic.Arm.ur5e().with_armature(0.1)
    c = laws()
    target = arm.forward_kinematics(Q6 + 0.2)
    for name, law in c.items():
        assert law.law == name and np.array_equal(law.kd, np.eye(6) * 50)
        # At rest: V = P.
        v = law.lyapunov(arm, Q6, np.zeros(6), target)
        p = law.potential_energy(arm.forward_kinematics(Q6), target)
        assert v == pytest.approx(p, rel=1e-12) and p > 0
        assert law.elastic_force(target, target).shape == (6,)
    # The README's any-arm example: the Panda holding its own pose at rest, τ = G.
    panda = gic.Arm.from_urdf(panda_xml, "panda_link0", "panda_link8").with_armature(0.1)
    hold = panda.forward_kinematics(READY)
    tau = c["gic1"].torque(panda, READY, np.zeros(7), hold)
    assert np.max(np.abs(tau - panda.gravity(READY))) < 1e-9
    posture = gic.Posture(READY, 10.0, 2.0)
    assert posture.dof == 7 and np.array_equal(posture.k_n, np.eye(7) * 10)
    moved = READY + 0.1
    with_p = c["gic1"].torque(panda, moved, np.zeros(7), hold, posture=posture)
    assert not np.array_equal(with_p, c["gic1"].torque(panda, moved, np.zeros(7), hold))
    with pytest.raises(gic.ControlError, match="K_n"):
        gic.Posture(READY, -1.0, 2.0)
    with pytest.raises(gic.ControlError, match="K_d") as e:
        gic.Controller.lie_group(100.0, 100.0, -np.eye(6))
    assert e.value.kind == "BadGain"
    with pytest.raises(gic.ControlError, match="K_R"):
        gic.Controller.lie_group(100.0, [[1, 2, 0], [0, 1, 0], [0, 0, 1]], 50.0)
    assert gic.Controller.lie_group(1.0, 1.0, 1.0, null_space_damping=3.0).null_space_damping == 3.0
    # A moving target at an exactly singular wrist is refused by the plain law.
    singular = Q6.copy()
    singular[4] = 0.0
    with pytest.raises(gic.ControlError, match="ill-conditioned") as e:
        c["gic1"].torque(arm, singular, np.zeros(6), target, np.full(6, 0.1), np.zeros(6))
    assert e.value.kind == "IllConditionedJacobian"


def test_safe_controller(panda_xml):
    arm = gic.Arm.ur5e().with_armature(0.1)
    c = laws()
    target = arm.forward_kinematics(Q6 + 0.05)
    safe = gic.SafeController(c["gic1"], gic.Limits.ur5e(), 0.002, arm=arm)
    assert safe.period == 0.002 and safe.dof == 6 and safe.stiffness_scale == 1.0
    np.testing.assert_array_equal(safe.limits.torque, [150, 150, 150, 28, 28, 28])
    assert safe.tank_reserve == 5.0 and safe.tank_content is None
    step = safe.step(arm, Q6, np.zeros(6), target)
    assert np.array_equal(step.gravity_compensated(), step.tau - step.gravity)
    d = step.as_dict()
    assert list(d) == gic.SafeStep.FIELDS and np.array_equal(d["tau"], step.tau)
    assert repr(step).startswith("SafeStep(tau=array(")
    # At 500 Hz the sampled-loop bound halves K_d on this arm; at 1 kHz, near
    # the goal and at rest, nothing acts: the plain law's torque bit for bit.
    assert step.damping_scale < 1.0 and not step.is_nominal()
    near = arm.forward_kinematics(Q6 + 0.002)
    nominal = gic.SafeController(c["gic1"], gic.Limits.ur5e(), 0.001, arm=arm).step(arm, Q6, np.zeros(6), near)
    assert nominal.is_nominal() and not nominal.saturated and nominal.tank_weight == 1.0
    assert np.array_equal(nominal.tau, c["gic1"].torque(arm, Q6, np.zeros(6), near))
    # The storage at rest, away from the ranges' ends, is the wrapped law's
    # potential, which is the controller's own P (stiffness scale 1).
    assert step.storage == step.potential
    assert step.potential == pytest.approx(c["gic1"].potential_energy(arm.forward_kinematics(Q6), target), rel=1e-12)
    # V_sat + T = V + F: the passive law's storage and the tank's level.
    v_sat = safe.lyapunov(arm, Q6, np.zeros(6), target)
    assert v_sat + step.tank == pytest.approx(step.storage + step.tank_content, rel=1e-12)
    assert step.tank >= 0.0 and step.tank_content == safe.tank_reserve and v_sat < step.storage
    # The tank is carried: its content after the step is F + period·Ḟ (within its bounds).
    assert safe.tank_content == pytest.approx(step.tank_content + 0.002 * step.tank_rate, rel=1e-12)
    assert step.tank_rate == pytest.approx(-step.storage_rate - step.dissipation, rel=1e-12)
    safe.reset()
    assert safe.tank_content is None
    # The torque-rate limit remembers the previous step until reset().
    lim = gic.Limits.ur5e()
    rate = gic.Limits(lim.torque, lim.joint_speed, torque_rate=np.full(6, 100.0))
    assert np.array_equal(rate.torque_rate, np.full(6, 100.0)) and lim.torque_rate is None
    far = arm.forward_kinematics(Q6 + 1.0)
    limited = gic.SafeController(c["gic2"], rate, 0.002, arm=arm)
    first = limited.step(arm, Q6, np.zeros(6), far)
    second = limited.step(arm, Q6 + 0.5, np.zeros(6), target)
    # The limit bounds the command sent, tau - G (libfranka's tau_d): here q
    # jumps, so tau itself also moves by the change of G.
    sent = second.gravity_compensated() - first.gravity_compensated()
    assert second.rate_limited and np.all(np.abs(sent) <= 100.0 * 0.002 + 1e-12)
    limited.reset()
    fresh = gic.SafeController(c["gic2"], rate, 0.002, arm=arm).step(arm, Q6 + 0.5, np.zeros(6), target)
    assert np.array_equal(limited.step(arm, Q6 + 0.5, np.zeros(6), target).tau, fresh.tau)
    # Options and their checks.
    # The passive fallback's elastic bound: GIC-2's K_ξ = 100 I saturates at
    # P₀ = bound²/(2·100) J (21 N by default: 0.75 × the smallest torque limit).
    default = gic.SafeController(c["gic2"], lim, 0.002, arm=arm)
    bounded = gic.SafeController(c["gic2"], lim, 0.002, arm=arm, elastic_bound=5.0)
    assert default.saturation_energy == pytest.approx(21.0**2 / 200.0, rel=1e-12)
    assert bounded.saturation_energy == pytest.approx(5.0**2 / 200.0, rel=1e-12)
    scales = [s.step(arm, Q6, np.zeros(6), far).elastic_scale for s in (default, bounded)]
    assert 0.0 < scales[1] < scales[0] < 1.0
    with pytest.raises(gic.ControlError, match="control period"):
        gic.SafeController(c["gic1"], lim, 0.0)
    with pytest.raises(gic.ControlError, match="control period"):
        gic.SafeController(c["gic1"], lim, 0.0, arm=arm)
    with pytest.raises(gic.ControlError, match="blend"):
        gic.SafeController(c["gic1"], lim, 0.002, blend=(0.1, 0.01))
    assert gic.SafeController(c["gic1"], lim, 0.002, tank_reserve=0.5).tank_reserve == 0.5
    with pytest.raises(gic.ControlError, match="energy tank reserve") as e:
        gic.SafeController(c["gic1"], lim, 0.002, arm=arm, tank_reserve=0.0)
    assert e.value.kind == "BadLimit"
    # The Panda with its URDF limits, ranges included.
    panda = gic.Arm.from_urdf(panda_xml, "panda_link0", "panda_link8").with_armature(0.1)
    limits7 = gic.Limits.from_arm(panda)
    np.testing.assert_array_equal(limits7.torque, panda.limits.effort)
    np.testing.assert_array_equal(limits7.joint_speed, panda.limits.velocity)
    lower, upper = limits7.joint_ranges
    np.testing.assert_array_equal(lower, panda.limits.lower)
    np.testing.assert_array_equal(upper, panda.limits.upper)
    s7 = gic.SafeController(c["gic1"], limits7, 0.001, arm=panda).step(
        panda, READY, np.zeros(7), panda.forward_kinematics(READY + 0.3))
    assert s7.dof == 7 and s7.tau.shape == (7,) and s7.e_v.shape == (6,) and s7.barrier_torque.shape == (7,)
    assert np.all(np.abs(s7.tau) <= limits7.torque)
    with pytest.raises(ValueError, match="no URDF joint limits"):
        gic.Limits.from_arm(arm)
    rated = gic.Limits.from_arm(panda, np.full(7, 1000.0))
    assert np.array_equal(rated.torque_rate, np.full(7, 1000.0)) and rated.joint_ranges is not None


def test_the_arm_check_refuses_an_arm_too_light_and_says_what_would_do():
    """The bare UR5e table (no rotor inertia) at 1 kHz: refused, with the
    armature on every joint and the period that would do; each of them
    then passes, and 90 % of that armature is still refused."""
    c = laws()["gic1"]
    lim = gic.Limits.ur5e()
    bare = gic.Arm.ur5e()
    with pytest.raises(gic.ControlError, match="too light for this control period") as e:
        gic.SafeController(c, lim, 0.001, arm=bare)
    err = e.value
    assert isinstance(err, gic.GicError) and isinstance(err, ValueError)
    assert err.kind == "ArmTooLight" and 0 <= err.joint < 6
    assert 0.0 <= err.damping_scale < 0.08 and err.armature > 0.0 and 0.0 < err.period < 0.001
    # The Rust message names both, to the four digits it prints.
    said = re.search(r"armature of at least (\S+) kg·m² .* period of at most (\S+) s$", str(err))
    assert float(said[1]) == pytest.approx(err.armature, rel=1e-3)
    assert float(said[2]) == pytest.approx(err.period, rel=1e-3)
    assert gic.SafeController(c, lim, 0.001, arm=bare.with_armature(err.armature)).stiffness_scale > 0.0
    assert gic.SafeController(c, lim, err.period, arm=bare).period == err.period
    with pytest.raises(gic.ControlError, match="too light"):
        gic.SafeController(c, lim, 0.001, arm=bare.with_armature(0.9 * err.armature))
    # Without the arm nothing is checked: the same table is accepted, stiffness scale 1.
    assert gic.SafeController(c, lim, 0.001).stiffness_scale == 1.0


def test_the_initial_torque_starts_the_rate_limit():
    """The first step of a rate-limited layer moves from the initial torque
    by at most rate · period: G(q) by default, zero, or a given torque."""
    arm = gic.Arm.ur5e().with_armature(0.1)
    c = laws()["gic2"]
    lim = gic.Limits.ur5e()
    rate = gic.Limits(lim.torque, lim.joint_speed, np.full(6, 100.0), *lim.joint_ranges)
    far = arm.forward_kinematics(Q6 + 1.0)
    bound = 100.0 * 0.002 * (1 + 1e-12)
    given = np.array([10.0, -20.0, 5.0, 1.0, -1.0, 0.5])
    for initial, start in [(None, arm.gravity(Q6)), ("gravity", arm.gravity(Q6)), ("zero", np.zeros(6)),
                           (given, given), (list(given), given)]:
        safe = gic.SafeController(c, rate, 0.002, arm=arm, initial_torque=initial)
        step = safe.step(arm, Q6, np.zeros(6), far)
        assert step.rate_limited and np.all(np.abs(step.tau - start) <= bound), initial
    # Without a rate limit the initial torque does not matter.
    free = [gic.SafeController(c, lim, 0.002, arm=arm, initial_torque=i).step(arm, Q6, np.zeros(6), far).tau
            for i in ("zero", given)]
    assert np.array_equal(free[0], free[1])
    with pytest.raises(ValueError, match="initial_torque: expected \"gravity\", \"zero\" or an array"):
        gic.SafeController(c, rate, 0.002, initial_torque="Gravity")
    with pytest.raises(ValueError, match=r"^initial_torque: expected shape \(6,\), got \(7,\)$"):
        gic.SafeController(c, rate, 0.002, initial_torque=np.zeros(7))
    with pytest.raises(ValueError, match="initial_torque: entry 3 .* not finite"):
        gic.SafeController(c, rate, 0.002, initial_torque=[0, 0, 0, np.nan, 0, 0])


def test_the_posture_reaches_the_null_space(panda_xml):
    """A 7-joint layer with a posture: a different torque than without, and
    the same as without when the arm sits at the posture at rest; the
    posture's energy joins the storage."""
    panda = gic.Arm.from_urdf(panda_xml, "panda_link0", "panda_link8").with_armature(0.1)
    c = laws()["gic1"]
    limits = gic.Limits.from_arm(panda)
    posture = gic.Posture(READY, 10.0, 2.0)
    q = READY + 0.1
    hold = panda.forward_kinematics(q)
    plain = gic.SafeController(c, limits, 0.001, arm=panda).step(panda, q, np.zeros(7), hold)
    with_p = gic.SafeController(c, limits, 0.001, arm=panda, posture=posture).step(panda, q, np.zeros(7), hold)
    assert not np.array_equal(plain.tau, with_p.tau)
    # At rest on the target the storage is the posture's energy ½(q − q_n)ᵀK_n(q − q_n).
    assert plain.storage == pytest.approx(0.0, abs=1e-20)
    assert with_p.storage == pytest.approx(0.5 * 10.0 * 7 * 0.1**2, rel=1e-12)
    with pytest.raises(ValueError, match="^posture has 6 joints but the limits have 7$"):
        gic.SafeController(c, limits, 0.001, posture=gic.Posture(Q6, 1.0, 1.0))


def test_limits_with_joint_ranges():
    lim = gic.Limits.ur5e()
    lower, upper = lim.joint_ranges
    two_pi = 2 * PI
    np.testing.assert_array_equal(lower, [-two_pi, -two_pi, -PI, -two_pi, -two_pi, -two_pi])
    np.testing.assert_array_equal(upper, -lower)
    assert "joint_ranges=([" in repr(lim)
    plain = gic.Limits(lim.torque, lim.joint_speed)
    assert plain.joint_ranges is None and "joint_ranges=None" in repr(plain)
    lo = np.array([-1.0, -2.0, -np.inf, -1.0, -1.0, -1.0])
    ranged = gic.Limits(lim.torque, lim.joint_speed, lower=lo, upper=-lo)
    assert np.array_equal(ranged.joint_ranges[0], lo) and np.array_equal(ranged.joint_ranges[1], -lo)
    assert "-math.inf" in repr(ranged)
    with pytest.raises(ValueError, match="give both"):
        gic.Limits(lim.torque, lim.joint_speed, lower=lo)
    with pytest.raises(ValueError, match=r"^upper: expected shape \(6,\) like torque, got \(5,\)$"):
        gic.Limits(lim.torque, lim.joint_speed, lower=lo, upper=np.ones(5))
    bad = -lo
    bad[4] = -1.0
    with pytest.raises(gic.ControlError, match="joint range .* joint index 4") as e:
        gic.Limits(lim.torque, lim.joint_speed, lower=lo, upper=bad)
    assert e.value.kind == "BadLimit"
    with pytest.raises(gic.ControlError, match="joint index 0"):
        gic.Limits(lim.torque, lim.joint_speed, lower=np.full(6, np.nan), upper=np.ones(6))


def test_the_barrier_holds_a_joint_off_the_end_of_its_range():
    """The elbow 0.05 rad from the end of its range (π), moving towards it:
    the barrier's torque opposes the motion; without ranges there is none."""
    arm = gic.Arm.ur5e().with_armature(0.1)
    c = laws()["gic1"]
    q = Q6.copy()
    q[2] = PI - 0.05
    qd = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    target = arm.forward_kinematics(q)
    lim = gic.Limits.ur5e()
    step = gic.SafeController(c, lim, 0.002, arm=arm).step(arm, q, qd, target)
    assert step.barrier_torque[2] < 0.0 and np.all(np.delete(step.barrier_torque, 2) == 0.0)
    free = gic.SafeController(c, gic.Limits(lim.torque, lim.joint_speed), 0.002, arm=arm).step(arm, q, qd, target)
    assert np.all(free.barrier_torque == 0.0) and step.tau[2] < free.tau[2]


def public_callables():
    for cls in [gic.Arm, gic.Pose, gic.Controller, gic.Limits, gic.SafeController, gic.SafeStep,
                gic.Posture, gic.JointLimits]:
        for attr, value in vars(cls).items():
            if not attr.startswith("_"):
                yield f"{cls.__name__}.{attr}", value
    for mod in (gic.so3, gic.se3):
        for attr in mod.__all__:
            yield f"{mod.__name__}.{attr}", getattr(mod, attr)


def test_every_public_name_has_a_docstring():
    docs = dict(public_callables())
    assert len(docs) > 60
    for name, value in docs.items():
        if name.endswith("FIELDS"):
            continue
        doc = getattr(value, "__doc__", None)
        assert doc and len(doc.strip()) > 10, name
    # The arguments that carry units say them.
    for name in ["SafeController.step", "Controller.torque", "Arm.inverse_dynamics", "Arm.body_jacobian",
                 "Arm.gravity", "so3.exp", "se3.exp", "Arm.with_payload"]:
        doc = docs.get(name.replace("so3.", "gic.so3.").replace("se3.", "gic.se3."), docs.get(name)).__doc__
        assert "rad" in doc or "N·m" in doc or " m" in doc, name
    assert "N·m" in gic.SafeStep.tau.__doc__ and "(N,)" in gic.SafeStep.tau.__doc__
    assert "m/s" in gic.SafeController.step.__doc__ and "rad/s" in gic.SafeController.step.__doc__
    assert "(s;" in gic.SafeController.__doc__


def test_the_readmes_python_example_runs():
    """The README's Python section: its code block runs as written."""
    text = (DATA.parents[1] / "README.md").read_text()
    section = text[text.index("## Python"):]
    code = section[section.index("```python") + len("```python"):]
    code = code[: code.index("```")]
    scope = {}
    exec(compile(code, "README.md", "exec"), scope)
    step, command = scope["step"], scope["command"]
    assert np.all(np.abs(step.tau) <= gic.Limits.ur5e().torque)
    assert np.array_equal(command, step.tau - step.gravity)
