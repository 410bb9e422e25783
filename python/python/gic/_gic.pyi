"""Type stubs of the extension module gic._gic (re-exported by gic).

Checked against the built module by mypy's stubtest (.ci/run):
`python -m mypy.stubtest gic`.
"""

from typing import Any, ClassVar, List, Literal, Optional, Tuple, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gic import se3 as se3
from gic import so3 as so3

_FloatArray = NDArray[np.float64]
_PoseLike = Union["Pose", ArrayLike]
_GainLike = Union[float, ArrayLike]

SUPPORTED_DOF: Tuple[int, int]

__all__ = [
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
    "SUPPORTED_DOF",
    "SafeController",
    "SafeStep",
    "UrdfError",
    "se3",
    "so3",
]

class GicError(ValueError):
    kind: str

class GeometryError(GicError): ...
class ControlError(GicError):
    # Set on kind "ArmTooLight" only: what would make the arm usable.
    joint: int
    damping_scale: float
    armature: float
    period: float

class RobotError(GicError): ...
class ModelError(RobotError): ...

class UrdfError(RobotError):
    line: int
    name: str

@final
class Pose:
    """A rigid transformation g = (R, p); p in metres. Checked constructors."""

    def __new__(
        cls, rotation: Optional[ArrayLike] = None, translation: Optional[ArrayLike] = None
    ) -> "Pose": ...
    @staticmethod
    def from_matrix(m: ArrayLike) -> "Pose": ...
    @staticmethod
    def identity() -> "Pose": ...
    @property
    def rotation(self) -> _FloatArray: ...
    @property
    def translation(self) -> _FloatArray: ...
    @property
    def homogeneous(self) -> _FloatArray: ...
    def matrix(self) -> _FloatArray: ...
    def inverse(self) -> "Pose": ...
    def __mul__(self, other: _PoseLike, /) -> "Pose": ...

@final
class JointLimits:
    """A URDF file's joint limits (rad, rad, rad/s, N·m), shape (N,) each."""

    @property
    def lower(self) -> _FloatArray: ...
    @property
    def upper(self) -> _FloatArray: ...
    @property
    def velocity(self) -> _FloatArray: ...
    @property
    def effort(self) -> _FloatArray: ...

@final
class Arm:
    """A serial arm: kinematics and dynamics (rad, rad/s, N·m; J_b rows [v; ω])."""

    @staticmethod
    def ur5e() -> "Arm": ...
    @staticmethod
    def ur5e_seo2024() -> "Arm": ...
    @staticmethod
    def from_urdf(path_or_xml: Any, base: str, tip: str) -> "Arm": ...
    @property
    def dof(self) -> int: ...
    @property
    def armature(self) -> _FloatArray: ...
    @property
    def limits(self) -> Optional[JointLimits]: ...
    def with_armature(self, armature: _GainLike) -> "Arm": ...
    def with_tool(self, tool: _PoseLike) -> "Arm": ...
    def with_payload(self, mass: float, com: ArrayLike, inertia: ArrayLike) -> "Arm": ...
    def joint_names(self) -> List[str]: ...
    def link_names(self) -> List[str]: ...
    def frozen_joints(self) -> List[str]: ...
    def forward_kinematics(self, q: ArrayLike) -> Pose: ...
    def body_jacobian(self, q: ArrayLike) -> _FloatArray: ...
    def body_jacobian_dot(self, q: ArrayLike, qd: ArrayLike) -> _FloatArray: ...
    def mass_matrix(self, q: ArrayLike) -> _FloatArray: ...
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> _FloatArray: ...
    def gravity(self, q: ArrayLike) -> _FloatArray: ...
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> _FloatArray: ...
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> _FloatArray: ...

@final
class Posture:
    """Null-space task τ₀ = −K_n(q − q_n) − D_n q̇ for N > 6 arms."""

    def __new__(cls, q_n: ArrayLike, k_n: _GainLike, d_n: _GainLike) -> "Posture": ...
    @property
    def dof(self) -> int: ...
    @property
    def q_n(self) -> _FloatArray: ...
    @property
    def k_n(self) -> _FloatArray: ...
    @property
    def d_n(self) -> _FloatArray: ...

@final
class Controller:
    """GIC-1, GIC-2 or GIC-2*, and a damping K_d."""

    @staticmethod
    def lie_group(
        kp: _GainLike,
        kr: _GainLike,
        kd: _GainLike,
        *,
        null_space_damping: Optional[float] = None,
        singularity_fallback: Optional[float] = None,
        conditioning_threshold: Optional[float] = None,
    ) -> "Controller": ...
    @staticmethod
    def lie_algebra(
        kb: _GainLike,
        kpsi: _GainLike,
        kd: _GainLike,
        *,
        null_space_damping: Optional[float] = None,
        singularity_fallback: Optional[float] = None,
        conditioning_threshold: Optional[float] = None,
    ) -> "Controller": ...
    @staticmethod
    def lie_algebra_exact(
        kb: _GainLike,
        kpsi: _GainLike,
        kd: _GainLike,
        *,
        null_space_damping: Optional[float] = None,
        singularity_fallback: Optional[float] = None,
        conditioning_threshold: Optional[float] = None,
    ) -> "Controller": ...
    @property
    def law(self) -> str: ...
    @property
    def kd(self) -> _FloatArray: ...
    @property
    def null_space_damping(self) -> float: ...
    def torque(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        posture: Optional[Posture] = None,
    ) -> _FloatArray: ...
    def lyapunov(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        posture: Optional[Posture] = None,
    ) -> float: ...
    def potential_energy(self, g: _PoseLike, g_d: _PoseLike) -> float: ...
    def elastic_force(self, g: _PoseLike, g_d: _PoseLike) -> _FloatArray: ...

@final
class Limits:
    """Per-joint torque (N·m), joint-speed (rad/s) and torque-rate (N·m/s)
    limits, and joint position ranges (rad)."""

    def __new__(
        cls,
        torque: ArrayLike,
        joint_speed: ArrayLike,
        torque_rate: Optional[ArrayLike] = None,
        lower: Optional[ArrayLike] = None,
        upper: Optional[ArrayLike] = None,
    ) -> "Limits": ...
    @staticmethod
    def ur5e() -> "Limits": ...
    @staticmethod
    def from_arm(arm: Arm, torque_rate: Optional[ArrayLike] = None) -> "Limits": ...
    @property
    def dof(self) -> int: ...
    @property
    def torque(self) -> _FloatArray: ...
    @property
    def joint_speed(self) -> _FloatArray: ...
    @property
    def torque_rate(self) -> Optional[_FloatArray]: ...
    @property
    def joint_ranges(self) -> Optional[Tuple[_FloatArray, _FloatArray]]: ...

@final
class SafeStep:
    """What one safe step commanded, and why (N·m, W, J; arrays new float64)."""

    FIELDS: ClassVar[list[str]]
    @property
    def tau(self) -> _FloatArray: ...
    @property
    def gravity(self) -> _FloatArray: ...
    @property
    def feedforward_weight(self) -> float: ...
    @property
    def damping_scale(self) -> float: ...
    @property
    def saturated(self) -> bool: ...
    @property
    def governed(self) -> bool: ...
    @property
    def clamped(self) -> bool: ...
    @property
    def rate_limited(self) -> bool: ...
    @property
    def tank_weight(self) -> float: ...
    @property
    def tank(self) -> float: ...
    @property
    def tank_content(self) -> float: ...
    @property
    def tank_rate(self) -> float: ...
    @property
    def storage(self) -> float: ...
    @property
    def storage_rate(self) -> float: ...
    @property
    def elastic_scale(self) -> float: ...
    @property
    def conditioning(self) -> float: ...
    @property
    def singularity_weight(self) -> float: ...
    @property
    def guard_torque(self) -> _FloatArray: ...
    @property
    def barrier_torque(self) -> _FloatArray: ...
    @property
    def sampled_rate(self) -> float: ...
    @property
    def e_v(self) -> _FloatArray: ...
    @property
    def f_g(self) -> _FloatArray: ...
    @property
    def potential(self) -> float: ...
    @property
    def dissipation(self) -> float: ...
    @property
    def stiffness_margin(self) -> float: ...
    @property
    def dof(self) -> int: ...
    def gravity_compensated(self) -> _FloatArray: ...
    def is_nominal(self) -> bool: ...
    def as_dict(self) -> dict[str, Any]: ...

@final
class SafeController:
    """A controller with actuator limits, a speed guard, joint-range
    barriers and a governor, a singularity blend, a sampled-loop damping
    bound and an energy tank; arm= checks the arm against the period."""

    def __new__(
        cls,
        controller: Controller,
        limits: Limits,
        period: float,
        *,
        arm: Optional[Arm] = None,
        elastic_bound: Optional[float] = None,
        stiffness_scale: Optional[float] = None,
        sampling_margin: Optional[float] = None,
        blend: Optional[Tuple[float, float]] = None,
        tank_reserve: Optional[float] = None,
        initial_torque: Union[Literal["gravity", "zero"], ArrayLike, None] = None,
        posture: Optional[Posture] = None,
    ) -> "SafeController": ...
    def step(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
    ) -> SafeStep: ...
    def reset(self) -> None: ...
    def lyapunov(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
    ) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def period(self) -> float: ...
    @property
    def limits(self) -> Limits: ...
    @property
    def saturation_energy(self) -> float: ...
    @property
    def stiffness_scale(self) -> float: ...
    @property
    def tank_reserve(self) -> float: ...
    @property
    def tank_content(self) -> Optional[float]: ...
