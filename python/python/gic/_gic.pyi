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
    "Trajectory",
    "UrdfError",
    "match_lie_algebra",
    "match_lie_group",
    "scaled_paper_gains",
    "se3",
    "so3",
]

class GicError(ValueError):
    """Base class of the errors the gic library reports (a subclass of ValueError)."""
    kind: str

class GeometryError(GicError):
    """A matrix rejected by a checked constructor: NaN or infinite entries, not orthogonal (carries the deviation), a reflection, a bad last row."""
class ControlError(GicError):
    # Set on kind "ArmTooLight" only: what would make the arm usable.
    """A controller that could not be built (a gain that is not symmetric positive definite, a bad limit, an arm too light for the control period: kind 'ArmTooLight' with attributes armature, period, joint, damping_scale) or a step that was refused (non-finite input, invalid target, ill-conditioned Jacobian, overflow)."""
    joint: int
    damping_scale: float
    armature: float
    period: float

class RobotError(GicError):
    """A robot computation that refused its input: a NaN or infinite joint value (naming the input and the joint), a result that overflowed, a singular mass matrix."""
class ModelError(RobotError):
    """An arm model rejected: a negative or non-finite armature, a tool pose that is not rigid, a payload that is not a physical rigid body."""

class UrdfError(RobotError):
    """A URDF file rejected by Arm.from_urdf: the message names the line, the link or joint and what is wrong; attributes `line` (1-based) and `name`."""
    line: int
    name: str

@final
class Pose:
    """A rigid transformation g = (R, p); p in metres. Checked constructors."""

    def __new__(
        cls, rotation: Optional[ArrayLike] = None, translation: Optional[ArrayLike] = None
    ) -> "Pose":
        """Create and return a new object.  See help(type) for accurate signature."""
    @staticmethod
    def from_matrix(m: ArrayLike) -> "Pose":
        """Pose.from_matrix(m): a checked pose from a 4×4 homogeneous matrix
        [[R, p], [0, 1]] (p in metres). Raises gic.GeometryError for NaN or
        infinite entries, a last row that is not exactly [0, 0, 0, 1], an R
        that is not orthogonal within 1e−6 (the message carries ‖RᵀR − I‖_F)
        or a reflection.
        """
    @staticmethod
    def identity() -> "Pose":
        """The identity pose (I, 0)."""
    @property
    def rotation(self) -> _FloatArray:
        """R, a new 3×3 float64 array."""
    @property
    def translation(self) -> _FloatArray:
        """p (m), a new float64 array of shape (3,)."""
    @property
    def homogeneous(self) -> _FloatArray:
        """The same as matrix(), as a property (Pinocchio's name)."""
    def matrix(self) -> _FloatArray:
        """The 4×4 homogeneous matrix [[R, p], [0, 1]] (p in metres), a new array."""
    def inverse(self) -> "Pose":
        """g⁻¹ = (Rᵀ, −Rᵀp)."""
    def __mul__(self, other: _PoseLike, /) -> "Pose":
        """Return self*value."""

@final
class JointLimits:
    """A URDF file's joint limits (rad, rad, rad/s, N·m), shape (N,) each."""

    @property
    def lower(self) -> _FloatArray:
        """Lower position bounds (rad); −inf for a continuous joint."""
    @property
    def upper(self) -> _FloatArray:
        """Upper position bounds (rad); +inf for a continuous joint."""
    @property
    def velocity(self) -> _FloatArray:
        """Speed bounds |q̇| ≤ velocity (rad/s); +inf where the file gives none."""
    @property
    def effort(self) -> _FloatArray:
        """Torque bounds |τ| ≤ effort (N·m); +inf where the file gives none."""

@final
class Arm:
    """A serial arm: kinematics and dynamics (rad, rad/s, N·m; J_b rows [v; ω])."""

    @staticmethod
    def ur5e() -> "Arm":
        """The UR5e from Universal Robots' published DH table (masses, centres
        of mass) with CAD inertias; no joint armature (add it with
        with_armature(0.1) for the closed-loop model). 6 joints, flange = DH
        frame 6.
        """
    @staticmethod
    def ur5e_seo2024() -> "Arm":
        """The UR5e model of Seo et al.'s published comparison (their values,
        including their link-3 copy slip), for reproducing their figures.
        """
    @staticmethod
    def from_urdf(path_or_xml: Any, base: str, tip: str) -> "Arm":
        """Arm.from_urdf(path_or_xml, base, tip): the chain of revolute,
        continuous and fixed joints from link `base` to link `tip` of a URDF
        file (a path, or the XML text itself when the string contains "<").
        Side branches are lumped into their chain link; the file's joint
        limits are kept (Arm.limits). Poses and J_b are those of the tip
        link's frame in the base link's frame.

        Supports chains of 6 and 7 moving joints. Raises gic.UrdfError (with
        `line` and `name`) for a file the library rejects or another joint
        count, OSError for a path that cannot be read.
        """
    @property
    def dof(self) -> int:
        """The number of joints N."""
    @property
    def armature(self) -> _FloatArray:
        """The joint armature (kg·m²), shape (N,)."""
    @property
    def limits(self) -> Optional[JointLimits]:
        """The URDF file's joint limits (a gic.JointLimits), or None for an arm
        built from a DH table (the UR5e presets: use gic.Limits.ur5e()).
        """
    def with_armature(self, armature: _GainLike) -> "Arm":
        """The same arm with joint armature (reflected rotor inertia, kg·m²)
        added to M's diagonal and every dynamics method: an array of shape
        (N,) or one number for every joint. Raises gic.ModelError for a
        negative or non-finite entry.
        """
    def with_tool(self, tool: _PoseLike) -> "Arm":
        """The same arm controlled at a tool centre point: `tool` is the TCP's
        pose in the flange (tip) frame (a gic.Pose or a 4×4 matrix, metres).
        Kinematics then refer to the TCP; dynamics are unchanged (a tool is
        massless).
        """
    def with_payload(self, mass: float, com: ArrayLike, inertia: ArrayLike) -> "Arm":
        """The same arm carrying a rigid payload on its last link: `mass` (kg),
        centre of mass `com` in the flange frame (m, shape (3,)), inertia
        about that centre of mass in flange axes (kg·m², 3×3). Raises
        gic.ModelError for a body that is not physical.
        """
    def joint_names(self) -> List[str]:
        """The names of the moving joints, in the order of q (entry i is q[i]):
        from the URDF file for Arm.from_urdf, UR's ROS names
        (shoulder_pan_joint, …, wrist_3_joint) for the UR5e presets. To map q
        to a simulator's joint order, look these up there (MuJoCo:
        model.joint(name).qposadr).
        """
    def link_names(self) -> List[str]:
        """The names of the chain's links from the base link to the tip link
        (links after fixed joints included); N + 1 entries for the presets.
        """
    def frozen_joints(self) -> List[str]:
        """The URDF file's moving joints off the chain (a gripper's fingers),
        frozen at 0 and lumped into the chain link they hang from; empty for
        the presets.
        """
    def forward_kinematics(self, q: ArrayLike) -> Pose:
        """forward_kinematics(q) → Pose: the tip frame (flange, or TCP with a
        tool) in the base frame. q: joint values (rad), shape (N,).
        """
    def body_jacobian(self, q: ArrayLike) -> _FloatArray:
        """body_jacobian(q) → J_b, shape (6, N): the tip's body twist
        [v (m/s); ω (rad/s)] in the tip frame is J_b q̇. q (rad), shape (N,).
        """
    def body_jacobian_dot(self, q: ArrayLike, qd: ArrayLike) -> _FloatArray:
        """body_jacobian_dot(q, qd) → J̇_b, shape (6, N): the time derivative of
        J_b along q̇. q (rad), qd (rad/s), shape (N,) each.
        """
    def mass_matrix(self, q: ArrayLike) -> _FloatArray:
        """mass_matrix(q) → M(q) (kg·m²), shape (N, N), armature on the
        diagonal; symmetric positive definite. q (rad), shape (N,).
        """
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> _FloatArray:
        """coriolis_matrix(q, qd) → C(q, q̇) (N·m·s/rad), shape (N, N): the
        Christoffel-consistent Coriolis matrix (Ṁ = C + Cᵀ). q (rad), qd
        (rad/s), shape (N,) each.
        """
    def gravity(self, q: ArrayLike) -> _FloatArray:
        """gravity(q) → G(q) (N·m), shape (N,): the joint torque that holds the
        arm still against gravity (0, 0, −9.81) m/s². q (rad), shape (N,).
        """
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> _FloatArray:
        """inverse_dynamics(q, qd, qdd) → τ = M(q) q̈ + C(q, q̇) q̇ + G(q) (N·m),
        shape (N,), by recursive Newton–Euler, armature included. q (rad),
        qd (rad/s), qdd (rad/s²), shape (N,) each.
        """
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> _FloatArray:
        """forward_dynamics(q, qd, tau) → q̈ = M⁻¹(τ − C q̇ − G) (rad/s²), shape
        (N,). q (rad), qd (rad/s), tau (N·m), shape (N,) each. Raises
        gic.RobotError for non-finite input or a result that overflows.
        """

@final
class Posture:
    """Null-space task τ₀ = −K_n(q − q_n) − D_n q̇ for N > 6 arms."""

    def __new__(cls, q_n: ArrayLike, k_n: _GainLike, d_n: _GainLike) -> "Posture":
        """Create and return a new object.  See help(type) for accurate signature."""
    @property
    def dof(self) -> int:
        """The number of joints N."""
    @property
    def q_n(self) -> _FloatArray:
        """q_n (rad), shape (N,)."""
    @property
    def k_n(self) -> _FloatArray:
        """K_n (N·m/rad), shape (N, N), symmetrised."""
    @property
    def d_n(self) -> _FloatArray:
        """D_n (N·m·s/rad), shape (N, N), symmetrised."""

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
    ) -> "Controller":
        """GIC-1: the Lie-group potential P₁ = tr(K_R(I − R_dᵀR)) + ½ p_eᵀK_p p_e
        with stiffness kp (N/m) and kr (N·m), each 3×3 symmetric positive
        definite, a diagonal (shape (3,)) or a number k for k·I; damping kd
        (6×6 or a diagonal of 6, translation first,
        N·s/m and N·m·s/rad, or a number). Options: null_space_damping
        (N·m·s/rad, the default posture of N > 6 arms, default 1),
        singularity_fallback (the authors' |det J_b| threshold, off by
        default), conditioning_threshold (default 2.16e−8). Raises
        gic.ControlError for a gain that is not symmetric positive definite.
        """
    @staticmethod
    def lie_algebra(
        kb: _GainLike,
        kpsi: _GainLike,
        kd: _GainLike,
        *,
        null_space_damping: Optional[float] = None,
        singularity_fallback: Optional[float] = None,
        conditioning_threshold: Optional[float] = None,
    ) -> "Controller":
        """GIC-2 as published: P₂ = ½ ξᵀK_ξ ξ, ξ = log(g_d⁻¹g), K_ξ =
        blkdiag(kb, kpsi), force f_G2 = K_ξ ξ (not the gradient of P₂ on
        SE(3)). kb (N/m), kpsi (N·m/rad): 3×3 or numbers; kd and the options
        as Controller.lie_group.
        """
    @staticmethod
    def lie_algebra_exact(
        kb: _GainLike,
        kpsi: _GainLike,
        kd: _GainLike,
        *,
        null_space_damping: Optional[float] = None,
        singularity_fallback: Optional[float] = None,
        conditioning_threshold: Optional[float] = None,
    ) -> "Controller":
        """GIC-2*: P₂ as Controller.lie_algebra with its exact gradient
        f_G2* = 𝓑_ξᵀK_ξ ξ (V̇ = −e_VᵀK_d e_V holds exactly). Arguments as
        Controller.lie_algebra.
        """
    @property
    def law(self) -> str:
        """"gic1", "gic2" or "gic2_exact"."""
    @property
    def kd(self) -> _FloatArray:
        """K_d (symmetrised), shape (6, 6)."""
    @property
    def null_space_damping(self) -> float:
        """The null-space damping of N > 6 arms without a posture (N·m·s/rad)."""
    def torque(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        posture: Optional[Posture] = None,
        *,
        wrench: Optional[ArrayLike] = None,
    ) -> _FloatArray:
        """torque(arm, q, qd, pose, velocity=None, acceleration=None, posture=None,
        *, wrench=None) → τ (N·m), shape (N,).

        arm: a gic.Arm of N joints; q (rad), qd (rad/s): shape (N,); pose: the
        desired pose g_d (gic.Pose or 4×4); velocity: its body twist
        V_d = [v; ω] (m/s, rad/s), acceleration: V̇_d (m/s², rad/s²), shape
        (6,) each, None for zero (regulation, which needs no J_b⁻¹ and is
        never refused for conditioning); posture: a gic.Posture for N > 6;
        wrench: the feed-forward wrench F_ff = [f; m] the tool is to exert
        (body frame; N, N·m), shape (6,), None for zero, added as J_bᵀF_ff.

        Raises gic.ControlError: non-finite input, an invalid target
        rotation, an ill-conditioned J_b (moving targets), an overflowed
        torque. On an error a real arm should get the passive law of
        gic.SafeController, which never refuses a finite state.
        """
    def lyapunov(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        posture: Optional[Posture] = None,
        *,
        wrench: Optional[ArrayLike] = None,
    ) -> float:
        """lyapunov(arm, q, qd, pose, velocity=None, acceleration=None, posture=None,
        *, wrench=None) → V (J): ½ e_Vᵀ M̃ e_V + P (with ½(q − q_n)ᵀK_n(q − q_n) for a posture).
        Arguments and errors as torque().
        """
    def potential_energy(self, g: _PoseLike, g_d: _PoseLike) -> float:
        """potential_energy(g, g_d) → P(g, g_d) (J) of this controller's
        potential; g, g_d: gic.Pose or 4×4.
        """
    def elastic_force(self, g: _PoseLike, g_d: _PoseLike) -> _FloatArray:
        """elastic_force(g, g_d) → f_G (body frame; N, N·m), shape (6,)."""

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
    ) -> "Limits":
        """Create and return a new object.  See help(type) for accurate signature."""
    @staticmethod
    def ur5e() -> "Limits":
        """The UR5e's published limits: torque 150, 150, 150, 28, 28, 28 N·m
        (base, shoulder, elbow, wrists 1–3), π rad/s on every joint, and the
        joint ranges of UR's joint_limits.yaml: ±2π rad on every joint but
        the elbow, ±π rad there. No torque-rate limit.
        """
    @staticmethod
    def ur10e() -> "Limits":
        """The UR10e's published limits (UR's e-Series figures, as in UR's ROS 2
        description config/ur10e/joint_limits.yaml): torque 330, 330, 150,
        56, 56, 56 N·m (base, shoulder, elbow, wrists 1–3), 2π/3 rad/s
        (120°/s) on the base and shoulder and π rad/s (180°/s) on the
        others, and the joint ranges ±2π rad, the elbow ±π rad. UR publishes
        no torque-rate limit.
        """
    @staticmethod
    def franka_panda() -> "Limits":
        """Franka Emika Panda's published limits (7 joints): torque 87, 87, 87,
        87, 12, 12, 12 N·m, joint speed 2.175 rad/s (joints 1–4) and 2.61
        rad/s (joints 5–7), torque rate 1000 N·m/s (libfranka aborts a
        torque command that changes faster) and the documented joint ranges
        (rad). The rate bounds the command libfranka is sent, τ_d = τ − G
        (SafeController(..., robot_gravity="arm_and_payload"), the default;
        "arm" when the payload was not given to setLoad).
        """
    @staticmethod
    def from_arm(arm: Arm, torque_rate: Optional[ArrayLike] = None) -> "Limits":
        """The limits of an arm loaded from URDF (gic::control::Limits::from_arm):
        its joints' effort (N·m) and velocity (rad/s) bounds and their lower
        and upper position bounds (rad) as the joint ranges (±inf for a
        continuous joint), optionally with torque_rate (N·m/s, shape (N,)).
        Raises ValueError for an arm without URDF limits (the DH presets: use
        Limits.ur5e()), gic.ControlError for a joint whose file gives no (or
        a non-positive) effort or velocity, or a lower bound not below its
        upper one.
        """
    @property
    def dof(self) -> int:
        """The number of joints N."""
    @property
    def torque(self) -> _FloatArray:
        """Torque limits (N·m), shape (N,)."""
    @property
    def joint_speed(self) -> _FloatArray:
        """Joint-speed limits (rad/s), shape (N,)."""
    @property
    def torque_rate(self) -> Optional[_FloatArray]:
        """Torque-rate limits (N·m/s), shape (N,), or None."""
    @property
    def joint_ranges(self) -> Optional[Tuple[_FloatArray, _FloatArray]]:
        """Joint position ranges (lower, upper) (rad), each shape (N,), or None."""

@final
class SafeStep:
    """What one safe step commanded, and why (N·m, W, J; arrays new float64)."""

    FIELDS: ClassVar[list[str]]
    @property
    def tau(self) -> _FloatArray:
        """The full joint torque τ (N·m), shape (N,), |τᵢ| ≤ limitᵢ."""
    @property
    def gravity(self) -> _FloatArray:
        """The model's gravity torque G(q) (N·m), shape (N,), payload included."""
    @property
    def arm_gravity(self) -> _FloatArray:
        """The gravity torque of the arm alone, without the model's payload (N·m), shape (N,): gravity when the arm has none. command("arm") is tau − arm_gravity."""
    @property
    def feedforward_weight(self) -> float:
        """Weight w of the feed-forward M q̈_r + C q̇_r: 1 nominal, 0 the passive law. The singularity blend times the reference-speed fade."""
    @property
    def damping_scale(self) -> float:
        """Scale s of K_d from the sampled-loop bound: 1 means the full K_d."""
    @property
    def saturated(self) -> bool:
        """Whether the governor or the torque limits cut a joint's torque, the tank blended toward the passive law, or the torque-rate limit acted."""
    @property
    def governed(self) -> bool:
        """Whether the governor or the torque limits cut a joint's torque."""
    @property
    def clamped(self) -> bool:
        """Whether a joint had to be clamped because its gravity and elastic torque alone exceeded the limit in the passive law, the elastic wrench overflowed and was dropped, or the tank was empty and the torque still drew on it (only in tracking with w < 1; the content is held at −c(P − Φ)): outside the energy argument."""
    @property
    def rate_limited(self) -> bool:
        """Whether the torque-rate limit acted. It bounds the change of the command sent, command() of the SafeController's robot_gravity (τ − G by default, libfranka's τ_d), from one step() to the next."""
    @property
    def tank_weight(self) -> float:
        """The weight α ∈ [0, 1] of the main torque against the passive law: 1 unless the tank is low."""
    @property
    def tank(self) -> float:
        """The tank's level T = F + c(P − Φ) (J), ≥ 0: what the layer may still add beyond the passive law."""
    @property
    def tank_content(self) -> float:
        """The tank's content F (J) at this step, kept in [−c(P − Φ), reserve] (the gap c(P − Φ) is tank − tank_content)."""
    @property
    def tank_rate(self) -> float:
        """Ḟ = −V̇ − dissipation (W): the rate step() integrates over the period, so that V + F changes only by the spill and by the work of forces from outside (a payload, a contact); while the tank is overdrawn (flagged in clamped), −d(c(P − Φ))/dt, the level staying at 0."""
    @property
    def storage(self) -> float:
        """The plain law's storage at this state (J): V = ½ėᵀMė + cP + B (+ ½(q − q_n)ᵀK_n(q − q_n) with a posture), ė = q̇ − w q̇_r, B the joint-range barrier."""
    @property
    def storage_rate(self) -> float:
        """V̇ (W) under the commanded torque, from the power balance ėᵀ(τ − M q̈_r − C q̇_r − G) + ∂(cP)·e_V + q̇ᵀ∂B − ẇ ėᵀM q̇_r (exact under continuous control)."""
    @property
    def elastic_scale(self) -> float:
        """The smaller of φ_t'(P_t), φ_r'(P_r) of the passive fallback's saturated potential, in (0, 1] (1 inside its quadratic region); 0 only where an overflowed wrench was dropped."""
    @property
    def conditioning(self) -> float:
        """The dimensionless conditioning of J_b (length-scaled; 0 at a singularity)."""
    @property
    def singularity_weight(self) -> float:
        """The singularity part of the feed-forward weight, before the speed fade (1 in regulation)."""
    @property
    def guard_torque(self) -> _FloatArray:
        """The joint-speed guard's torque (N·m), shape (N,): −ψᵢ(q̇ᵢ), zero while |q̇ᵢ| ≤ 0.8 × limitᵢ, opposing q̇ᵢ."""
    @property
    def barrier_torque(self) -> _FloatArray:
        """The joint-range barrier's torque (N·m), shape (N,): −∂B/∂q and its damping near the ends of the ranges; zero away from them."""
    @property
    def brake_torque(self) -> _FloatArray:
        """The impact brake's joint torque (N·m), shape (N,): J_vᵀF_b, zero without SafeController(..., impact_energy=...)."""
    @property
    def sampled_rate(self) -> float:
        """period · u, u ≥ λ_max(M⁻¹D) for the applied incremental damping D (K_d through J_b, the guard's and the barrier's): below the sampling margin by construction (stable below 2)."""
    @property
    def e_v(self) -> _FloatArray:
        """Velocity error e_V = V − V*_d (body frame; m/s, rad/s), shape (6,)."""
    @property
    def f_g(self) -> _FloatArray:
        """The applied elastic wrench (body frame; N, N·m), shape (6,): c f_G, blended toward the saturated one by 1 − tank_weight."""
    @property
    def potential(self) -> float:
        """The potential cP of the wrapped law at this state (J)."""
    @property
    def dissipation(self) -> float:
        """Power the tank spills at its top (W), ≥ 0: under continuous control V + F + ∫dissipation changes only by the external work."""
    @property
    def stiffness_margin(self) -> float:
        """s·λ_min(K_d)/(c·κ·period/2): the sampled loop's stiffness check (Jury's condition for the stiffest mode with the weakest damping); the arm-aware constructor fixes c so that it stays ≥ 2."""
    @property
    def barrier_acted(self) -> bool:
        """Whether the joint-range barrier acted at this step (barrier_torque ≠ 0). One flag per stage that acted, with governed (governor or torque limits), rate_limited, guard_acted, singularity_blended and tank_blended: what to log."""
    @property
    def guard_acted(self) -> bool:
        """Whether the joint-speed guard acted (guard_torque ≠ 0)."""
    @property
    def singularity_blended(self) -> bool:
        """Whether the singularity blend acted (singularity_weight < 1: the feed-forward faded near a singularity)."""
    @property
    def tank_blended(self) -> bool:
        """Whether the tank blended toward the passive law (tank_weight < 1)."""
    @property
    def position_error(self) -> float:
        """The position error ‖p − p_d‖ (m) of the controlled frame to the applied target (target), p and p_d in the base frame."""
    @property
    def rotation_error(self) -> float:
        """The rotation error θ ∈ [0, π] (rad), the angle of R_dᵀR (R_d the applied target's rotation)."""
    @property
    def target(self) -> Pose:
        """The target applied at this step, g_d of the law and of the pose errors (a gic.Pose, base frame): the requested one unless step() is still paying a change of target or gains toward it."""
    @property
    def requested_target(self) -> Pose:
        """The target requested at this step, the pose given to step() (a gic.Pose, base frame)."""
    @property
    def stiffness(self) -> float:
        """The applied stiffness κ (N/m; GIC-1: max(λ_max K_p, 2λ_max K_R), GIC-2: λ_max K_ξ; the stiffest direction)."""
    @property
    def requested_stiffness(self) -> float:
        """κ (N/m) of the gains requested by SafeController.set_controller() (the applied ones without a change)."""
    @property
    def change_energy(self) -> float:
        """The energy (J) the change of target or gains put into the storage at this step, paid from the tank (negative: released into it)."""
    @property
    def change_spill(self) -> float:
        """What a released change could not put into the full tank (J, ≥ 0): V + F drops by it."""
    @property
    def change_pending(self) -> bool:
        """Whether the applied target or gains still differ from the requested ones (the tank could not pay the whole change yet)."""
    @property
    def dof(self) -> int:
        """The number of joints N."""
    def gravity_compensated(self) -> _FloatArray:
        """τ − G(q) (N·m), shape (N,): the command for a robot that compensates
        the gravity of its links and of the model's payload itself (UR
        direct_torque with the payload set on the pendant, libfranka told
        the load with setLoad); the same as command("arm_and_payload").
        """
    def command(
        self, robot: Literal["arm", "arm_and_payload", "none"] = "arm_and_payload"
    ) -> _FloatArray:
        """command(robot="arm_and_payload") → the command (N·m), shape (N,),
        for a robot that adds robot's gravity itself: "arm_and_payload"
        τ − G(q) (UR direct_torque with the model's payload set on the
        pendant or by set_target_payload; libfranka's τ_d after setLoad
        with the model's payload), "arm" τ − G_arm(q), the payload's
        gravity left in the command (MuJoCo's gravcomp, a UR told no
        payload, libfranka not told the load), "none" τ (a torque
        interface or simulator without gravity compensation). Send the
        one of SafeController's robot_gravity, which the torque-rate
        limit bounds. Raises ValueError naming robot for another string.
        """
    def is_nominal(self) -> bool:
        """Whether no limit, blend, guard, barrier, tank or damping adjustment
        acted: then tau is bit for bit Controller.torque (for N = 6).
        """
    def as_dict(self) -> dict[str, Any]:
        """Every field in a new dict (arrays as new float64 arrays)."""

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
        robot_gravity: Optional[Literal["arm", "arm_and_payload", "none"]] = None,
        max_wrench: Optional[Tuple[float, float]] = None,
        impact_energy: Optional[float] = None,
        modal_damping: Optional[bool] = None,
    ) -> "SafeController":
        """Create and return a new object.  See help(type) for accurate signature."""
    def step(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        *,
        wrench: Optional[ArrayLike] = None,
    ) -> SafeStep:
        """step(arm, q, qd, pose, velocity=None, acceleration=None, *, wrench=None)
        → SafeStep.

        One step of the safety layer at the joint state q (rad), qd (rad/s),
        shape (N,) each, towards the desired pose g_d (gic.Pose or 4×4) with
        body twist velocity = V_d (m/s, rad/s) and acceleration = V̇_d
        (m/s², rad/s²), shape (6,), None for zero (regulation); wrench: the
        feed-forward wrench F_ff = [f; m] the tool is to exert (body frame;
        N, N·m), shape (6,), None for zero, added as J_bᵀF_ff with its power
        booked in the tank. The torque (for the next step's torque-rate
        limit), the energy tank's content (tank_content) and the applied
        target are carried to the next step; reset() forgets them. A new
        target may come at any step: the energy its jump puts into the
        storage is paid from the tank, and while the tank cannot pay it the
        applied target (SafeStep.target) moves toward the requested one.

        Returns a gic.SafeStep: tau (N·m, |τᵢ| ≤ limitᵢ), gravity G(q), the
        stage weights, flags and the tank; command(robot) is what to send a
        robot that adds the given gravity itself (τ − G by default, for UR
        direct_torque and libfranka).

        Total on finite input. Raises gic.ControlError for a NaN or infinite
        input (command the previous torque at most one more period, then
        stop the arm) or a desired rotation that is not orthogonal (keep the
        previous target); nothing is carried then.
        """
    def reset(self) -> None:
        """Forget the previous torque, the tank and the applied target: the next
        step starts afresh (the torque-rate limit from the initial torque, a
        full tank; gains still pending from set_controller are taken whole).
        """
    def lyapunov(
        self,
        arm: Arm,
        q: ArrayLike,
        qd: ArrayLike,
        pose: _PoseLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        *,
        wrench: Optional[ArrayLike] = None,
    ) -> float:
        """lyapunov(arm, q, qd, pose, velocity=None, acceleration=None, *,
        wrench=None) → V_sat
        (J) = ½ q̇_eᵀM q̇_e + cΦ + B, the passive law's storage (q̇_e = q̇ −
        q̇_r, q̇ in regulation; cΦ = c(φ_t(P_t) + φ_r(P_r)) the saturated
        potential; B the joint-range barrier). With the tank, V_sat + tank =
        storage + tank_content (SafeStep). Arguments as step(); raises
        gic.ControlError as Controller.lyapunov for moving targets.
        """
    def set_controller(self, controller: Controller) -> None:
        """set_controller(controller): change the gains at run time, without a
        bump (SafeController::set_controller). From the next step() the
        applied stiffness and damping move from the present ones toward
        controller's (a gic.Controller), keeping the tank and the previous
        torque. The energy the change puts into the storage at the current
        state, c·(P_new − P_old) (J, SafeStep.change_energy), is paid from
        the tank; what it cannot pay yet is applied at the following steps
        as the damping refills it (SafeStep.stiffness against
        requested_stiffness, change_pending). Softer gains are applied at
        once; a potential of another kind is switched whole when the tank
        can pay it. The stiffness scale c is kept (check a much stiffer law
        with SafeController(..., arm=...) first). Before the first step or
        after reset() the gains are taken whole. Raises gic.ControlError
        (kind BadGain) if its K_d does not factor; the layer is then
        unchanged.
        """
    @property
    def controller(self) -> Controller:
        """The applied controller, a gic.Controller (the gains step() uses now)."""
    @property
    def requested_controller(self) -> Controller:
        """The controller requested by the last set_controller() (the applied
        one, controller, once reached), a gic.Controller.
        """
    @property
    def robot_gravity(self) -> Literal["arm", "arm_and_payload", "none"]:
        """Which gravity the robot adds to the command: "arm_and_payload" (the
        default), "arm" or "none" (the robot_gravity keyword).
        """
    @property
    def max_wrench(self) -> Optional[Tuple[float, float]]:
        """The force cap (force, moment) (N, N·m) of the max_wrench keyword, or
        None.
        """
    @property
    def dof(self) -> int:
        """The number of joints N."""
    @property
    def period(self) -> float:
        """The control period (s)."""
    @property
    def limits(self) -> Limits:
        """The limits, a gic.Limits."""
    @property
    def saturation_energy(self) -> float:
        """The saturation energy (J) of the passive fallback's potential: below
        it Φ = P.
        """
    @property
    def stiffness_scale(self) -> float:
        """The constant stiffness scale c ∈ (0, 1]."""
    @property
    def tank_reserve(self) -> float:
        """The energy tank's reserve (J): its starting content and the most it
        holds beyond the gap c(P − Φ).
        """
    @property
    def tank_content(self) -> Optional[float]:
        """The tank's content F (J) carried to the next step; None before the
        first step and after reset() (a full tank: tank_reserve).
        """

@final
class Trajectory:
    """A desired motion t ↦ (g_d, V_d, V̇_d) with exact body-frame twist V_d
    (m/s, rad/s; ġ_d = g_d V̂_d) and its derivative V̇_d, translation first
    (gic::sim's trajectories). Build one with Trajectory.constant,
    Trajectory.paper_cubic, Trajectory.minimum_jerk or Trajectory.circle;
    desired(t) returns (pose, velocity, acceleration) for SafeController.step.
    """

    @staticmethod
    def constant(pose: _PoseLike) -> "Trajectory":
        """Hold pose (V_d = V̇_d = 0)."""
    @staticmethod
    def paper_cubic(start: _PoseLike, goal: _PoseLike, duration: float) -> "Trajectory":
        """The paper's cubic from start to goal over duration (s): position
        and rotation (along log(R₀ᵀR_f)) scaled by s = 3τ² − 2τ³, τ = t/T;
        V̇_d jumps at both ends. Raises ValueError for a duration that is not
        finite and > 0.
        """
    @staticmethod
    def minimum_jerk(start: _PoseLike, goal: _PoseLike, duration: float) -> "Trajectory":
        """A minimum-jerk move from start to goal over duration (s): the
        quintic s = 10τ³ − 15τ⁴ + 6τ⁵ along the SE(3) geodesic, at rest
        (V_d = V̇_d = 0) at both ends. Raises ValueError for a duration that
        is not finite and > 0.
        """
    @staticmethod
    def circle(start: _PoseLike, center: ArrayLike, axis: ArrayLike, period: float) -> "Trajectory":
        """A circle at constant speed from start's position about the line
        through center (m, shape (3,)) along axis (shape (3,), right-hand
        rule), one turn per period seconds (negative: the other way), with
        start's orientation held. V_d jumps from rest at t = 0 (lead in with
        a minimum_jerk). Raises ValueError for a zero or non-finite axis or
        period.
        """
    def desired(self, t: float) -> Tuple[Pose, _FloatArray, _FloatArray]:
        """desired(t) → (pose, velocity, acceleration) at time t (s): g_d as a
        gic.Pose, V_d and V̇_d as arrays of shape (6,).
        """

def match_lie_group(k_star: ArrayLike) -> Tuple[_FloatArray, _FloatArray]:
    """match_lie_group(k_star) → (kp, kr): the GIC-1 gains whose static
    stiffness at the goal is the 6×6 k_star (translation first, N/m and
    N·m/rad): kp = K*_pp, kr = ½tr(K*_rr)I − K*_rr. Raises gic.ControlError
    when k_star is not symmetric positive definite, couples translation and
    rotation, or its rotational eigenvalues break the triangle inequality.
    """
def match_lie_algebra(k_star: ArrayLike) -> _FloatArray:
    """match_lie_algebra(k_star) → k_xi: the GIC-2 / GIC-2* gain for the
    static stiffness k_star (K_ξ = K*, symmetrised). Raises gic.ControlError
    when k_star is not symmetric positive definite.
    """
def scaled_paper_gains(
    arm: Arm,
    q: ArrayLike,
    torque_limits: ArrayLike,
    position_error: float,
    rotation_error: float,
    share: float = 0.5,
) -> dict[str, Any]:
    """scaled_paper_gains(arm, q, torque_limits, position_error, rotation_error,
    share=0.5) → dict(scale, stiffness, damping, joint, paper_pull): the
    paper's GIC-1 gains (K_p = K_R = 100, K_d = 50) scaled by
    c = min(1, minᵢ share·τᵢ / (100(‖vᵢ‖e_p + 2‖ωᵢ‖e_R))) so that a pose
    error of position_error (m) and rotation_error (rad), in any direction,
    pulls every joint with at most share of its torque limit (N·m) at q;
    stiffness = 100c, damping = 50√c (the damping ratio kept). Build the
    controller with gic.Controller.lie_group(stiffness, stiffness, damping).
    """
