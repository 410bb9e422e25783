"""gic: verified numerics for geometric impedance control (GIC) on SE(3).

NumPy arrays in, new float64 arrays out; every number comes from the Rust
library `gic`. Conventions: 6-vectors translation first (twists [v; ω],
wrenches [f; m]); body-frame velocities (Pinocchio's LOCAL); g_de = g_d⁻¹ g;
SI units (m, rad, s, kg, N, N·m); gravity (0, 0, −9.81) m/s² in the base frame.

- ``gic.so3``, ``gic.se3``: exp and log; ``gic.Pose``.
- ``gic.Arm``: the UR5e presets or any 6- or 7-joint URDF chain; kinematics
  and dynamics.
- ``gic.Controller``: GIC-1 (Lie group), GIC-2 (Lie algebra, as published),
  GIC-2* (exact gradient); ``gic.Posture`` for the null space of a 7-joint arm.
- ``gic.Limits``, ``gic.SafeController``, ``gic.SafeStep``: the safety layer.
- ``gic.Trajectory``: desired motions with exact V_d, V̇_d (constant,
  the paper's cubic, minimum-jerk, circle); ``gic.match_lie_group``,
  ``gic.match_lie_algebra`` (gains for a stiffness), ``gic.scaled_paper_gains``
  (the paper's gains for another arm's torque limits).
- Errors: ``gic.GicError`` (a ``ValueError``) and its subclasses
  ``GeometryError``, ``ControlError``, ``RobotError``, ``ModelError``,
  ``UrdfError``.
"""

from ._gic import (
    SUPPORTED_DOF,
    Arm,
    ControlError,
    Controller,
    GeometryError,
    GicError,
    JointLimits,
    Limits,
    ModelError,
    Pose,
    Posture,
    RobotError,
    SafeController,
    SafeStep,
    Trajectory,
    UrdfError,
    match_lie_algebra,
    match_lie_group,
    scaled_paper_gains,
)
from . import se3, so3

__all__ = [
    "SUPPORTED_DOF",
    "Arm",
    "ControlError",
    "Controller",
    "GeometryError",
    "GicError",
    "JointLimits",
    "Limits",
    "ModelError",
    "Pose",
    "Posture",
    "RobotError",
    "SafeController",
    "SafeStep",
    "Trajectory",
    "UrdfError",
    "match_lie_algebra",
    "match_lie_group",
    "scaled_paper_gains",
    "se3",
    "so3",
]
