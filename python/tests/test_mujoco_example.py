"""The MuJoCo example (python/examples/mujoco_safe_control.py), headless.

- The plant is the controller's model: MuJoCo's mass matrix, bias forces
  and gravity compensation of the models built from the URDFs agree with
  gic's M, C q̇ + G and G (an independent engine).
- The UR5e from the paper's start reaches the paper's target (rotation
  error π − 0.01, 500 Hz, gravity-compensated commands) within the paper's
  5 s, with GIC-2* and with GIC-1 (whose pull near π scales with sin θ):
  position within 2 mm and rotation within 0.01 rad from some time on,
  every torque within the limits, and MuJoCo's actuator clipping never
  acts (the applied torque, command + MuJoCo's gravity compensation, is the
  step's τ to rounding); speeds within 1.2× the limits (the bound the
  library's closed-loop tests state for the governor; measured ≤ 1.04×).
- The Panda at 1 kHz reaches its target likewise, within 3 s.
- The PNG plot is written.
"""

import pathlib
import sys

import mujoco
import numpy as np
import pytest

import gic

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
import mujoco_safe_control as example  # noqa: E402


def check_within_limits(r):
    limits = r["limits"]
    assert np.all(np.abs(r["tau"]) <= limits)
    # The motors never clipped: what MuJoCo applied is the commanded τ.
    assert np.max(np.abs(r["applied"] - r["tau"])) <= 1e-9
    assert np.all(np.abs(r["qd"]) <= 1.2 * r["speed_limits"])
    assert not np.any(r["clamped"])


@pytest.mark.parametrize("robot", ["ur5e", "panda"])
def test_the_mujoco_model_is_the_controllers_model(robot):
    setup = {"ur5e": example.ur5e_setup("reach"), "panda": example.panda_setup("reach")}[robot]
    arm = setup["arm"]
    model = example.build_model(setup["urdf"], setup["limits"].torque, 0.001)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    n = arm.dof
    assert model.nu == n and model.nv == n
    for _ in range(5):
        q = setup["q0"] + rng.uniform(-1.0, 1.0, n)
        qd = rng.uniform(-1.0, 1.0, n)
        data.qpos[:], data.qvel[:] = q, qd
        data.ctrl[:] = 0.0
        mujoco.mj_forward(model, data)
        m = np.zeros((n, n))
        mujoco.mj_fullM(model, data, m)
        assert np.max(np.abs(m - arm.mass_matrix(q))) <= 1e-12 * np.max(np.abs(m))
        bias = arm.inverse_dynamics(q, qd, np.zeros(n))
        assert np.max(np.abs(data.qfrc_bias - bias)) <= 1e-11 * max(1.0, np.max(np.abs(bias)))
        # Gravity compensation through the actuators, with a zero command.
        assert np.max(np.abs(data.qfrc_actuator - arm.gravity(q))) <= 1e-11 * np.max(np.abs(arm.gravity(q)))


def test_ur5e_reaches_the_papers_target_within_the_limits(tmp_path):
    r = example.run("ur5e", "paper", "gic2_exact", duration=8.0)
    assert r["rotation_error"][0] == pytest.approx(np.pi - 0.01, abs=1e-9)
    assert r["converged_at"] is not None and r["converged_at"] < 5.0
    assert r["position_error"][-1] < 1e-3 and r["rotation_error"][-1] < 1e-3
    check_within_limits(r)
    example.plot(r, tmp_path / "ur5e.png")
    png = (tmp_path / "ur5e.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000


def test_ur5e_gic1_reaches_the_papers_target_too():
    r = example.run("ur5e", "paper", "gic1", duration=8.0)
    assert r["rotation_error"][0] == pytest.approx(np.pi - 0.01, abs=1e-9)
    assert r["converged_at"] is not None and r["converged_at"] < 5.0
    assert r["position_error"][-1] < 1e-3 and r["rotation_error"][-1] < 1e-3
    check_within_limits(r)


def test_panda_reaches_its_target_at_1khz_within_the_limits():
    r = example.run("panda", "reach", "gic2_exact", duration=5.0)
    assert r["period"] == 0.001
    assert r["converged_at"] is not None and r["converged_at"] < 3.0
    check_within_limits(r)


def test_the_command_line_writes_the_plot(tmp_path):
    assert example.main(["--robot", "panda", "--duration", "4.5", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "mujoco_panda_reach.png").stat().st_size > 20_000
