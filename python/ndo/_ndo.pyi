"""Native core of ndo (the Rust crate ndo-core through PyO3).

Conventions shared by every function here:

* d is the disturbance that acts on the arm, in M(q) q̈ + C(q, q̇) q̇ + g(q)
  = τ + d (the paper's J(θ) θ̈ + G(θ, θ̇) = T + d). Friction opposes motion,
  so it is negative when θ̇ > 0.
* A per-joint argument is any length-n sequence of floats (tuple, list) or a
  1-D float64 numpy array, n the arm's joint count. Tuples are the fastest.
* Arrays are time-first: shape (T, n), row k at t_k.
* Bad values raise subclasses of NdoError (a ValueError) whose message names
  the argument and its value; an observer that raised is unchanged.
"""

import os
from collections.abc import Sequence
from typing import Final, Literal, Self, TypeAlias, final

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

__version__: Final[str]
#: The discretizations, default first.
METHODS: Final[list[str]]
#: The fault policies, default first.
FAULT_POLICIES: Final[list[str]]
#: The velocity filter kinds.
FILTER_KINDS: Final[list[str]]
#: The default gain: the paper's simulation, c = 50.
DEFAULT_C: Final[float]
#: The default sample time, s.
DEFAULT_DT: Final[float]
#: The most joints an arm may have.
MAX_JOINTS: Final[int]
__all__ = [
    "DEFAULT_C",
    "DEFAULT_DT",
    "FAULT_POLICIES",
    "FILTER_KINDS",
    "MAX_JOINTS",
    "METHODS",
    "Arm",
    "Certificate",
    "ConcurrentUseError",
    "ContactEvent",
    "ContactMonitor",
    "CoulombViscous",
    "Fourier",
    "Health",
    "InputError",
    "LoadStep",
    "NdoError",
    "Observer",
    "ParameterError",
    "RegionCertificate",
    "RevisedFriction",
    "SerialArm",
    "SimResult",
    "SimulationError",
    "Sine",
    "Square",
    "TwoLinkArm",
    "UnstableMethodError",
    "UrdfError",
    "VelocityFilter",
    "__version__",
    "_expm",
    "_heap_allocations",
    "_rebuild",
    "certificate",
    "design_gain",
    "estimate_error",
    "gain_for_rate",
    "lyapunov",
    "lyapunov_rate",
    "region_certificate",
    "simulate",
    "stability_limit",
    "steady_state_error",
]

_Pair: TypeAlias = Sequence[float] | npt.NDArray[np.float64]
_Joints: TypeAlias = Sequence[float] | npt.NDArray[np.float64]
_Array: TypeAlias = npt.ArrayLike
_Arm: TypeAlias = Arm
_Method: TypeAlias = Literal["foh", "zoh", "rk4", "euler"]
_Vector: TypeAlias = npt.NDArray[np.float64]
_Matrix: TypeAlias = npt.NDArray[np.float64]

class NdoError(ValueError):
    """Base class of every error ndo raises for a bad value.

    The error's fields, None where they do not apply: argument (the
    argument or parameter, as the API names it), joint (0-based), value,
    limit (the limit crossed) and row (the row of a batch).
    """

    argument: str | None
    joint: int | None
    value: float | None
    limit: float | None
    row: int | None

class ParameterError(NdoError):
    """A constructor or function parameter is invalid."""

class UrdfError(ParameterError):
    """A URDF model, or the chain asked of it, is unusable (element, line, problem)."""

class UnstableMethodError(ParameterError):
    """The method cannot keep the observer stable at this gain and sample time.

    The message names the largest stable sample time.
    """

class InputError(NdoError):
    """A sample or array is unusable: wrong shape, wrong type or not finite."""

class SimulationError(NdoError):
    """A simulation failed: the plant state stopped being finite."""

class ConcurrentUseError(NdoError):
    """The object is in use by another call (a run() on another thread,
    which releases the GIL). The object is unchanged."""

@disjoint_base
class Arm:
    """The base class of the arms: M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d for n
    joints. It has no constructor of its own."""

    @property
    def dof(self) -> int:
        """The number of joints n."""
    @property
    def inertia_bounds(self) -> tuple[float, float]:
        """Bounds on M(q)'s eigenvalues over the arm's range."""
    def inertia(self, theta: _Joints) -> _Matrix:
        """M(q), shape (n, n)."""
    def gravity_torque(self, theta: _Joints) -> _Vector:
        """g(q), shape (n,)."""
    def inertia_rate(self, theta: _Joints, dtheta: _Joints) -> _Matrix:
        """Ṁ(q, q̇) = Σ ∂M/∂q_i q̇_i, (n, n)."""
    def coriolis_torque(self, theta: _Joints, dtheta: _Joints) -> _Vector:
        """C(q, q̇) q̇, shape (n,)."""
    def coriolis_transpose_torque(self, theta: _Joints, dtheta: _Joints) -> _Vector:
        """Cᵀ(q, q̇) q̇, shape (n,)."""
    def bias(self, theta: _Joints, dtheta: _Joints) -> _Vector:
        """G = C(q, q̇) q̇ + g(q), shape (n,)."""
    def forward_dynamics(
        self, theta: _Joints, dtheta: _Joints, u: _Joints, d: _Joints | None = None
    ) -> _Vector:
        """q̈ = M(q)⁻¹ (u + d − G), shape (n,); d defaults to zeros."""
    @property
    def parameters(self) -> _Vector:
        """π, the parameters the dynamics are linear in, shape (P,): (j1, j2,
        j3, x, g1, g2), or per body m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy,
        I_xz, I_yz, I_zz about its frame's origin, then the armature."""
    @property
    def parameter_names(self) -> list[str]:
        """The names of π's entries: "j1" …, or "m_1", "mcx_1", … "armature_n"."""
    def regressor(self, theta: _Array, dtheta: _Array, ddtheta: _Array) -> _Matrix:
        """Φ with M q̈ + C q̇ + g = Φ π: (n, P) for (n,) states, (T, n, P) for
        time-first (T, n) ones."""
    def momentum_regressor(self, theta: _Array, dtheta: _Array) -> tuple[_Matrix, _Matrix]:
        """(Y_p, Y_beta) with M q̇ = Y_p π and g − Cᵀ q̇ = Y_beta π, each (n, P)
        or (T, n, P)."""

@final
class TwoLinkArm(Arm):
    """A two-link planar arm (eq. 15), θ1 from the horizontal, θ2 relative.

    J(θ) = [[j1 + 2x cos θ2, j2 + x cos θ2], [j2 + x cos θ2, j3]], and G adds
    the Coriolis terms and the gravity torques g1 cos θ1 + g2 cos(θ1 + θ2),
    g2 cos(θ1 + θ2). Construction raises ParameterError unless J(θ) is
    positive definite for every θ.
    """

    def __new__(
        cls, j1: float, j2: float, j3: float, x: float, g1: float = 0.0, g2: float = 0.0
    ) -> Self: ...
    @classmethod
    def from_links(
        cls,
        *,
        m1: float,
        m2: float,
        l1: float,
        lc1: float,
        lc2: float,
        i1: float,
        i2: float,
        a1: float = 0.0,
        a2: float = 0.0,
        g: float = 0.0,
    ) -> TwoLinkArm:
        """An arm from masses (kg), lengths (m), link inertias about their
        centres of mass and reflected rotor inertias (kg·m²) and gravity (m/s²)."""
    @classmethod
    def default(cls) -> TwoLinkArm:
        """The default arm: a small laboratory arm (j1 ≈ 0.130, j2 ≈ 0.0167,
        j3 ≈ 0.0217, x = 0.03 kg·m², horizontal)."""
    @property
    def j1(self) -> float: ...
    @property
    def j2(self) -> float: ...
    @property
    def j3(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def g1(self) -> float: ...
    @property
    def g2(self) -> float: ...
    def inertia_bar(self, theta: _Pair) -> _Matrix:
        """J̄(θ) of eq. (21), with J = [[1, 1], [0, 1]] J̄ [[1, 0], [1, 1]]."""
    def coriolis(self, theta: _Pair, dtheta: _Pair) -> _Matrix:
        """C(θ, θ̇) with C θ̇ the velocity part of G and J̇ − 2C skew, (2, 2)."""
    def with_parameters(self, parameters: _Array) -> TwoLinkArm:
        """The arm of the parameters (j1, j2, j3, x, g1, g2)."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class SerialArm(Arm):
    """A serial chain of 1 to MAX_JOINTS revolute or prismatic joints with
    URDF's joint frames: joint i sits at xyz[i] turned by rpy[i] in body
    i−1's frame and moves body i about or along axis[i]. mass is (n,), com
    and axis (n, 3), inertia (n, 3, 3) or (n, 6) rows of ixx, ixy, ixz, iyy,
    iyz, izz about the centre of mass. ParameterError names the argument and
    joint of a bad value (an inertia that breaks the triangle inequality, a
    joint that moves nothing).
    """

    def __new__(
        cls,
        axis: _Array,
        xyz: _Array,
        rpy: _Array,
        mass: _Array,
        com: _Array | None = None,
        inertia: _Array | None = None,
        *,
        joint_type: Sequence[Literal["revolute", "continuous", "prismatic"]] | None = None,
        gravity: _Array | None = None,
        armature: _Array | None = None,
        lower: _Array | None = None,
        upper: _Array | None = None,
        velocity: _Array | None = None,
        effort: _Array | None = None,
    ) -> Self: ...
    @classmethod
    def from_dh(
        cls,
        a: _Array,
        alpha: _Array,
        d: _Array,
        theta: _Array,
        mass: _Array,
        com: _Array | None = None,
        inertia: _Array | None = None,
        *,
        convention: Literal["modified", "standard"] = "modified",
        joint_type: Sequence[Literal["revolute", "continuous", "prismatic"]] | None = None,
        gravity: _Array | None = None,
        armature: _Array | None = None,
        lower: _Array | None = None,
        upper: _Array | None = None,
        velocity: _Array | None = None,
        effort: _Array | None = None,
    ) -> SerialArm:
        """A chain from a Denavit–Hartenberg table (a, alpha, d, theta per joint)."""
    @classmethod
    def from_urdf(
        cls,
        path: str | os.PathLike[str],
        base: str | None = None,
        tip: str | None = None,
        *,
        armature: _Array | None = None,
        gravity: _Array | None = None,
    ) -> SerialArm:
        """The chain of a URDF file from `base` to `tip`, fixed links merged."""
    @classmethod
    def from_urdf_string(
        cls,
        text: str,
        base: str | None = None,
        tip: str | None = None,
        *,
        armature: _Array | None = None,
        gravity: _Array | None = None,
    ) -> SerialArm:
        """As from_urdf, from the document's text."""
    @property
    def joint_names(self) -> list[str] | None: ...
    @property
    def links(self) -> tuple[str, str] | None:
        """(base, tip) link names of a URDF chain."""
    @property
    def body_links(self) -> list[list[str]] | None: ...
    @property
    def locked_joints(self) -> list[str]: ...
    @property
    def damping(self) -> _Vector: ...
    @property
    def friction(self) -> _Vector: ...
    @property
    def joint_type(self) -> list[str]: ...
    @property
    def mass(self) -> _Vector: ...
    @property
    def com(self) -> _Matrix: ...
    @property
    def body_inertia(self) -> npt.NDArray[np.float64]:
        """(n, 3, 3) inertias about the centres of mass."""
    @property
    def gravity(self) -> _Vector:
        """Gravity in the base frame, m/s², (3,)."""
    @property
    def armature(self) -> _Vector: ...
    @property
    def limits(self) -> _Matrix:
        """(n, 4): lower, upper, velocity, effort per joint."""
    def inverse_dynamics(self, theta: _Joints, dtheta: _Joints, ddtheta: _Joints) -> _Vector:
        """τ = M q̈ + C q̇ + g by Newton–Euler, shape (n,)."""
    @property
    def joint_origins(self) -> npt.NDArray[np.float64]:
        """(n, 4, 4): each joint's frame at q = 0 in the body before it."""
    @property
    def joint_axes(self) -> _Matrix:
        """(n, 3): each joint's unit axis in its own frame."""
    def body_pose(self, theta: _Joints, body: int) -> _Matrix:
        """Body `body`'s frame in the base frame at q, 4×4 homogeneous."""
    def jacobian(
        self,
        theta: _Array,
        body: int | str,
        point: _Array | None = None,
        frame: Literal["world", "body"] = "world",
    ) -> _Matrix:
        """The geometric Jacobian [v; ω] = J q̇ of `point` (m) fixed to `body`
        (index or URDF link name, the point in its frame), in world or body
        axes: (6, n) for (n,) theta, (T, 6, n) for (T, n); zero columns after
        the body."""
    def wrench(
        self,
        theta: _Array,
        tau_ext: _Array,
        body: int | str,
        point: _Array | None = None,
        frame: Literal["world", "body"] = "world",
        damping: float = 0.0,
        threshold: float | None = None,
    ) -> _Vector:
        """The wrench [f; m] (N, N·m about `point`) with tau_ext = Jᵀ F, by
        damped least squares (J Jᵀ + λ² I)⁻¹ J τ, λ = damping (adaptive below
        σ_min = threshold if given): (6,) or (T, 6)."""
    def with_parameters(self, parameters: _Array) -> SerialArm:
        """The same joints, limits, gravity and URDF data with the bodies and
        armature of `parameters` (ordered as `parameters`)."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class CoulombViscous:
    """Coulomb plus viscous friction per joint, F = z sign(θ̇) + k θ̇ (eq. 30).

    Calling it returns the disturbance d = −F.
    """

    def __new__(cls, z: _Joints, k: _Joints) -> Self: ...
    @classmethod
    def paper(cls) -> CoulombViscous:
        """The paper's values (31)–(32)."""
    @property
    def z(self) -> tuple[float, ...]: ...
    @property
    def k(self) -> tuple[float, ...]: ...
    def __call__(self, dtheta: _Pair) -> _Vector:
        """The friction disturbance d at velocity dtheta, shape (2,)."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class RevisedFriction:
    """The paper's revised friction model (eqs. 33–34).

    F_a = F + (T_a − F) exp(−(θ̇/l)²) with T_a = clip(held, −z, z): stiction
    within about l rad/s of rest, Coulomb plus viscous beyond.
    """

    def __new__(cls, z: _Joints, k: _Joints, l: float) -> Self: ...
    @classmethod
    def paper(cls) -> RevisedFriction:
        """The paper's simulation friction: (31)–(32) with l = 0.001 rad/s."""
    @property
    def z(self) -> tuple[float, ...]: ...
    @property
    def k(self) -> tuple[float, ...]: ...
    @property
    def l(self) -> float: ...  # noqa: E743 (the paper names it l)
    def __call__(self, dtheta: _Pair, held: _Pair | None = None) -> _Vector:
        """d = −F_a at velocity dtheta, with held the torque friction must
        hold at rest (applied torque minus G); shape (2,)."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class Certificate:
    """What the Lyapunov analysis guarantees for |θ̇2| ≤ dtheta2_max
    (eqs. 17, 27–29) with a constant disturbance."""

    @property
    def c(self) -> float: ...
    @property
    def dtheta2_max(self) -> float: ...
    @property
    def c_min(self) -> float:
        """|x| θ̇2m; the guarantee needs c > c_min (17)."""
    @property
    def q1(self) -> float:
        """c − |x| θ̇2m (27)."""
    @property
    def q2(self) -> float:
        """max over θ of λmax(J̄(θ))."""
    @property
    def q3(self) -> float:
        """min over θ of λmin(J̄(θ))."""
    @property
    def rate(self) -> float:
        """Guaranteed decay rate of V, q1/q2 (29), 1/s; 0 if not certified."""
    @property
    def error_rate(self) -> float:
        """Guaranteed decay rate of ‖e‖, q1/(2 q2), 1/s; 0 if not certified."""
    @property
    def error_overshoot(self) -> float:
        """√(q2/q3): ‖e(t)‖ ≤ √(q2/q3) ‖e(0)‖ exp(−error_rate · t)."""
    @property
    def holds(self) -> bool:
        """Whether c > |x| θ̇2m."""
    def error_bound(self, e0: float, t: float) -> float:
        """The bound on ‖e(t)‖ after a start at ‖e(0)‖ = e0; inf if not certified."""

@final
class Observer:
    """The nonlinear disturbance observer with Y = c [[1, 0], [1, 1]] (eq. 16)
    on the two-link arm and Y = c·I on other arms, or, with
    observer="momentum", the momentum observer (p = c M(q) θ̇: every error
    decays as e^(−ct) at any velocity; exact for a held disturbance, stable
    at every c·dt; it takes no method, gain or certified_dtheta2_max).
    c may give one value per joint: Y = diag(c) for Chen's observer, and
    joint i's own rate c_i for the momentum observer.

    observer="kalman" is the disturbance Kalman filter on the momentum
    dynamics: d a random walk (disturbance="random_walk", the default) or an
    integrated random walk, weighed against the velocity noise. It takes
    velocity_noise (RMS on θ̇, rad/s; ndo.noise_level measures it) and
    disturbance_rate (σ_w: d wanders by σ_w √t, N·m/√s; for the integrated
    random walk its rate does), each one value or one per joint, and
    reference, the configuration at which the measurement noise M R M is
    taken (default: zero, moved into the joint limits). It takes no c,
    method, gain or certified_dtheta2_max; its steady-state gain is
    computed once, and an irregular period gets an exact Kalman step.
    per_configuration=True takes the measurement noise at every sample's
    configuration instead and carries the full covariance (the time-varying
    filter, for either model of d; more accurate where the inertia varies).

    With position_noise (σ_q, RMS on θ, rad; one value or one per joint) the
    Kalman filter measures θ as well as θ̇, on the velocity dynamics: far
    more accurate where θ is clean and θ̇ noisy (encoders, θ̇ from
    differences), at the cost of Chen's step. Its disturbance rate is taken
    to accelerations at reference; it does not take per_configuration.

    method is the discretization: "foh" (exact with a first-order hold, the
    default, stable for every dt), "zoh" (exact with everything held: stable
    but biased by about (dt/2) Y θ̈), "rk4" and "euler" (explicit; refused
    with UnstableMethodError where they would diverge). d0 is the initial
    estimate.

    The guard, all off by default: a sample with |θ̇_i| > dtheta_max[i] or
    |u_i| > u_max[i] (use inf for no limit on a joint), or a step_dt period
    more than dt_ratio_max times away from dt, is rejected like a NaN.
    on_fault="raise" raises InputError and leaves the observer unchanged;
    on_fault="hold" returns the held estimate instead and counts the fault
    in health (the next good sample restarts the hold). Samples with
    |θ̇2| > certified_dtheta2_max are accepted but counted as uncertified.
    saturation clamps each estimate to ±saturation[i].

    Observers pickle and copy: a restored one continues bit-identically
    (health.last_fault is not kept).
    """

    def __new__(
        cls,
        arm: _Arm,
        c: float | Sequence[float] | None = None,
        dt: float | None = None,
        method: _Method | None = None,
        d0: _Pair | None = None,
        *,
        observer: Literal["chen", "momentum", "kalman"] = "chen",
        gain: npt.ArrayLike | None = None,
        dtheta_max: _Pair | None = None,
        u_max: _Pair | None = None,
        dt_ratio_max: float | None = None,
        certified_dtheta2_max: float | None = None,
        saturation: _Pair | None = None,
        on_fault: Literal["raise", "hold"] = "raise",
        velocity_noise: float | Sequence[float] | None = None,
        disturbance_rate: float | Sequence[float] | None = None,
        disturbance: Literal["random_walk", "integrated_random_walk"] | None = None,
        reference: Sequence[float] | None = None,
        per_configuration: bool = False,
        position_noise: float | Sequence[float] | None = None,
    ) -> Self: ...
    @staticmethod
    def auto(
        arm: _Arm,
        dt: float,
        noise: float | Sequence[float] | object | None = None,
        *,
        log: tuple[npt.ArrayLike, ...] | None = None,
        **guard: object,
    ) -> Observer:
        """The observer and gains ndo picks: tuned on log = (theta, dtheta, u[, periods])
        if given (ndo.choose_observer), else the Kalman filter told the velocity noise."""
    @property
    def health(self) -> Health:
        """Accepted, rejected, held, uncertified and saturated samples, and
        the largest λ(L)·h seen."""
    def reset_health(self) -> None:
        """Start a new health record."""
    @property
    def on_fault(self) -> Literal["raise", "hold"]: ...
    @property
    def dof(self) -> int:
        """The number of joints."""
    @property
    def gain(self) -> _Matrix:
        """The gain matrix Y, shape (N, N); ParameterError for the momentum
        observer and the Kalman filter, which have none."""
    @property
    def observer(self) -> Literal["chen", "momentum", "kalman"]:
        """Which observer this is."""
    @property
    def velocity_noise(self) -> tuple[float, ...] | None:
        """The Kalman filter's σ_v per joint, rad/s; None for the others."""
    @property
    def disturbance_rate(self) -> tuple[float, ...] | None:
        """The Kalman filter's σ_w per joint; None for the others."""
    @property
    def disturbance(self) -> Literal["random_walk", "integrated_random_walk"] | None:
        """The Kalman filter's model of d; None for the others."""
    @property
    def reference(self) -> tuple[float, ...] | None:
        """Where the Kalman filter takes its measurement noise, rad; None
        for the others."""
    @property
    def per_configuration(self) -> bool | None:
        """Whether the Kalman filter takes its measurement noise at every
        sample's configuration; None for the others."""
    @property
    def position_noise(self) -> tuple[float, ...] | None:
        """σ_q per joint, rad, when the Kalman filter measures θ too; None
        otherwise."""
    def __copy__(self) -> Observer: ...
    def __deepcopy__(self, memo: object, /) -> Observer: ...
    def __reduce__(self) -> tuple[object, ...]: ...
    def __setstate__(self, state: object, /) -> None: ...
    def step(self, theta: _Joints, dtheta: _Joints, u: _Joints) -> tuple[float, ...]:
        """One sample: d̂_k = step(θ_k, θ̇_k, u_{k−1}).

        theta and dtheta are sampled at t_k; u is the input that acted over
        the period just ended. Returns d̂_k as a plain tuple (the fastest
        return for a Python control loop). The first call returns d0 and
        ignores u. Raises InputError for a bad or non-finite value, leaving
        the observer unchanged.
        """
    def step_dt(self, theta: _Joints, dtheta: _Joints, u: _Joints, dt: float) -> tuple[float, ...]:
        """step() over a period of length dt, for irregular sampling."""
    @property
    def estimate(self) -> _Vector:
        """The current estimate d̂, shape (2,)."""
    def reset(self, d0: _Pair | None = None) -> None:
        """Forget the past; the next step starts from d0 (default: the
        initial estimate given at construction). The health record is kept."""
    def run(
        self,
        theta: npt.ArrayLike,
        dtheta: npt.ArrayLike,
        u: npt.ArrayLike,
        dt: npt.ArrayLike | None = None,
        u0: _Pair | None = None,
    ) -> _Matrix:
        """Run over a time-first log and return d̂ as a (T, 2) array.

        Row k holds θ_k, θ̇_k and the input u_k applied from t_k on, so row k
        of the result is step(theta[k], dtheta[k], u[k-1]), bit for bit.
        dt[k] = t_k − t_{k−1} selects a per-row period; dt[0] is the period
        since the observer's last sample (unused when it has none). u0 is the
        input applied before row 0; by default the one carried from the
        previous run(), so a log run in chunks equals the log run whole.
        After a step(), u0 is required. Continues from the current state;
        releases the GIL. A rejected row raises (err.row names it) and
        leaves the observer as it was before the call.
        """
    def certificate(self, dtheta2_max: float) -> Certificate:
        """The guarantee of this gain for |θ̇2| ≤ dtheta2_max (Chen's
        observer on the two-link arm)."""
    @property
    def c(self) -> float | tuple[float, ...] | None:
        """The gain c: one number, one per joint (Y = diag(c) for Chen's
        observer, a rate per joint for the momentum observer), or None when
        the observer was given a whole matrix Y, and for the Kalman filter."""
    @property
    def dt(self) -> float: ...
    @property
    def method(self) -> _Method | Literal["exact"]:
        """Chen's discretization, or "exact" for the momentum observer and
        the Kalman filter."""
    @property
    def arm(self) -> _Arm: ...
    @property
    def max_stable_dt(self) -> float | None:
        """The method's largest stable sample time at this gain; None for
        foh, zoh, the momentum observer and the Kalman filter, which are
        stable for every dt."""
    @property
    def max_error_gain_eigenvalue(self) -> float:
        """Largest |λ(L(θ))| over the arm's configurations, 1/s."""

@final
class VelocityFilter:
    """A per-joint low-pass filter for measured velocities, as the paper puts
    in front of the NDO: kind "lowpass" (first order, exact for held input),
    "butterworth" (second order, bilinear with prewarping) or "none", with
    cutoff_hz below the Nyquist frequency 1/(2 dt). It starts at steady state
    on its first sample."""

    def __new__(
        cls,
        kind: Literal["none", "lowpass", "first-order", "butterworth"],
        cutoff_hz: float,
        dt: float,
    ) -> Self: ...
    def process(self, x: _Pair) -> tuple[float, float]:
        """Filter one sample."""
    def run(self, x: npt.ArrayLike) -> _Matrix:
        """Filter a time-first (T, n) array, continuing from the current state."""
    def reset(self) -> None:
        """Forget the past."""

def certificate(arm: _Arm, c: float, dtheta2_max: float) -> Certificate:
    """The paper's guarantee (eqs. 17, 23–29) for the gain c on a two-link
    arm while |θ̇2| ≤ dtheta2_max (rad/s)."""

def stability_limit(arm: _Arm, c: float, method: _Method = "foh") -> tuple[float | None, float]:
    """(max_stable_dt, max_eigenvalue): the largest sample time at which the
    method keeps every mode of ė = −L e decaying (None for foh and zoh) and
    the largest |λ(L)| over the arm's configurations, 1/s."""

def estimate_error(
    t: npt.NDArray[np.float64], d: npt.ArrayLike, d_hat: npt.ArrayLike, t0: float = 0.0
) -> tuple[_Vector, _Vector]:
    """Per-joint RMS and peak of d − d_hat over the rows with t ≥ t0."""

def steady_state_error(theta_ref: npt.ArrayLike, theta: npt.ArrayLike) -> _Vector:
    """Per-joint RMS of theta_ref − theta over the final quarter of every
    finished interval in which the reference is constant (NaN if none)."""

@final
class RegionCertificate:
    """Chen's observer on a SerialArm over its position limits × a velocity box:
    V = eᵀ Wᵀ M W e, V̇ = −eᵀ (W + Wᵀ − Wᵀ Ṁ W) e. *_bound holds everywhere,
    *_sampled is the worst the sample saw; the truth lies between."""

    @property
    def dtheta_max(self) -> list[float]: ...
    @property
    def inertia_max_bound(self) -> float: ...
    @property
    def inertia_max_sampled(self) -> float: ...
    @property
    def inertia_rate_max_bound(self) -> float: ...
    @property
    def inertia_rate_max_sampled(self) -> float: ...
    @property
    def margin_bound(self) -> float: ...
    @property
    def margin_sampled(self) -> float: ...
    @property
    def rate_bound(self) -> float: ...
    @property
    def rate_sampled(self) -> float: ...
    @property
    def holds(self) -> bool: ...
    @property
    def holds_sampled(self) -> bool: ...

def region_certificate(
    arm: SerialArm,
    dtheta_max: _Array | None = None,
    *,
    c: float | None = None,
    gain: _Array | None = None,
) -> RegionCertificate:
    """The n-joint certificate for Y = c·I or the matrix gain."""

def gain_for_rate(
    arm: SerialArm, rate: float, dtheta_max: _Array | None = None
) -> tuple[float, float]:
    """(c_bound, c_sampled) of Y = c·I for the decay rate of V, 1/s."""

@final
class ContactEvent:
    """One contact: start (first sample over on), detected (confirmation), end (first
    quiet sample), s; peak |τ_ext|, N·m; joints 1-based."""

    @property
    def start(self) -> float: ...
    @property
    def detected(self) -> float: ...
    @property
    def end(self) -> float: ...
    @property
    def peak(self) -> float: ...
    @property
    def peak_joint(self) -> int: ...
    @property
    def joints(self) -> list[int]: ...
    @property
    def distal_joint(self) -> int: ...
    @property
    def duration(self) -> float: ...
    @property
    def delay(self) -> float: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class ContactMonitor:
    """Contact detection on τ_ext = d̂ + F(θ̇) of a copy of an Observer: an event starts
    when a joint's |τ_ext| stays over on for min_on s, ends when every joint stays below
    off for min_off s."""

    def __new__(
        cls,
        observer: Observer,
        on: float | _Joints,
        off: float | _Joints | None = None,
        *,
        min_on: float = 0.0,
        min_off: float = 0.0,
        friction: object | None = None,
    ) -> Self: ...
    def step(
        self, t: float, theta: _Joints, dtheta: _Joints, u: _Joints
    ) -> tuple[tuple[float, ...], bool, ContactEvent | None]:
        """One sample at time t: (tau_ext, in_contact, the event that ended or None)."""
    def run(
        self,
        t: _Array,
        theta: _Array,
        dtheta: _Array,
        u: _Array,
        u0: _Joints | None = None,
    ) -> tuple[_Matrix, list[ContactEvent]]:
        """Over a time-first log (row k: the input applied from t_k on): (τ_ext (T, N),
        the events that ended)."""
    @property
    def events(self) -> list[ContactEvent]: ...
    @property
    def ongoing(self) -> ContactEvent | None: ...
    @property
    def in_contact(self) -> bool: ...
    @property
    def on(self) -> tuple[float, ...]: ...
    @property
    def off(self) -> tuple[float, ...]: ...
    @property
    def min_on(self) -> float: ...
    @property
    def min_off(self) -> float: ...
    @property
    def dof(self) -> int: ...
    def reset(self) -> None:
        """Forgets the past: observer, ongoing event and event list."""

@final
class Health:
    """What an observer has seen since it was built or reset_health()."""

    @property
    def accepted(self) -> int: ...
    @property
    def rejected(self) -> int: ...
    @property
    def held(self) -> int: ...
    @property
    def uncertified(self) -> int: ...
    @property
    def saturated(self) -> int: ...
    @property
    def max_lambda_h(self) -> float: ...
    @property
    def last_fault(self) -> str | None: ...

def _rebuild(cls: object, args: tuple[object, ...], kwargs: dict[str, object]) -> object: ...
def _expm(a: npt.NDArray[np.float64]) -> _Matrix:
    """exp(a) of a square float64 array, 1×1 to 7×7 (the core's, for tests)."""

def _heap_allocations() -> int:
    """Rust heap allocations the extension has made so far (a diagnostic:
    a step makes none; Python objects are not counted)."""

def design_gain(arm: TwoLinkArm, dtheta2_max: float, rate: float) -> float:
    """The c that guarantees V decays at rate (1/s) while |θ̇2| ≤ dtheta2_max:
    c = |x| θ̇2m + rate · q2, (29) inverted. ‖e‖ then decays at rate/2."""

def lyapunov(arm: TwoLinkArm, theta: _Pair, e: _Pair) -> float:
    """V(e, θ) = eᵀ J̄(θ) e (eq. 23)."""

def lyapunov_rate(arm: TwoLinkArm, c: float, theta: _Pair, dtheta: _Pair, e: _Pair) -> float:
    """V̇ = −eᵀ M(θ, θ̇) e (eq. 24) for gain c and a constant disturbance."""

@final
class Square:
    """A square-wave reference: offset + amplitude for the first half of each
    period, offset − amplitude for the second."""

    def __new__(cls, amplitude: float, period: float, offset: float = 0.0) -> Self: ...

@final
class Sine:
    """A sine reference: offset + amplitude sin(2π t / period + phase)."""

    def __new__(
        cls, amplitude: float, period: float, offset: float = 0.0, phase: float = 0.0
    ) -> Self: ...

@final
class Fourier:
    """A finite Fourier series reference, one joint of an excitation
    (ndo.excitation.FourierTrajectory's convention): centre + Σ_l a[l−1]/(l ω)
    sin(l ω t) − b[l−1]/(l ω) cos(l ω t), ω = 2π / period; a and b (rad/s, 1 to
    8 harmonics each) are harmonic l's contributions to the velocity."""

    def __new__(
        cls, period: float, centre: float, a: Sequence[float], b: Sequence[float]
    ) -> Self: ...
    @property
    def period(self) -> float:
        """The period, s."""
    @property
    def centre(self) -> float:
        """The centre q0, rad."""
    @property
    def a(self) -> tuple[float, ...]:
        """a_1 … a_L, rad/s."""
    @property
    def b(self) -> tuple[float, ...]:
        """b_1 … b_L, rad/s."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class LoadStep:
    """An external load torque on [start, end), part of d (a contact, a payload)."""

    def __new__(cls, torque: _Joints, start: float = 0.0, end: float = ...) -> Self: ...
    @property
    def torque(self) -> tuple[float, ...]:
        """The torque per joint."""

@final
class SimResult:
    """A recorded closed loop; every array is time-first, one row per sample."""

    @property
    def t(self) -> _Vector:
        """Sample times, shape (T,)."""
    @property
    def theta(self) -> _Matrix:
        """True positions, (T, n)."""
    @property
    def dtheta(self) -> _Matrix:
        """True velocities, (T, n)."""
    @property
    def dtheta_measured(self) -> _Matrix:
        """Velocities as the controller and the NDO saw them (noisy, filtered)."""
    @property
    def theta_ref(self) -> _Matrix:
        """Reference positions, (T, n)."""
    @property
    def u(self) -> _Matrix:
        """The input applied from t_k on, (T, n)."""
    @property
    def d(self) -> _Matrix:
        """The true disturbance (friction plus load) just before t_k, (T, n)."""
    @property
    def d_hat(self) -> _Matrix:
        """The estimate d̂_k, (T, n)."""
    @property
    def c(self) -> float:
        """The observer's gain (NaN if it was given a whole matrix Y)."""
    @property
    def dt(self) -> float:
        """The sample time, s."""
    @property
    def method(self) -> _Method:
        """The observer's discretization."""
    @property
    def compensation(self) -> bool:
        """Whether the estimate was fed forward."""
    @property
    def velocity_noise(self) -> tuple[float, ...]:
        """The tachometer noise's standard deviation per joint, rad/s."""
    @property
    def velocity_filter(self) -> tuple[str, float] | None:
        """The velocity filter (kind, cutoff in Hz), or None."""

def simulate(
    arm: _Arm | None = None,
    *,
    friction: CoulombViscous | RevisedFriction | None = None,
    reference: Sequence[Square | Sine | Fourier | float] | None = None,
    kp: _Pair | None = None,
    kd: _Pair | None = None,
    observer: Observer | None = None,
    c: float | None = None,
    method: _Method | None = None,
    compensation: bool = False,
    dt: float | None = None,
    plant_dt: float = 1e-4,
    duration: float = 8.0,
    load: LoadStep | None = None,
    velocity_noise: _Pair | None = None,
    seed: int = 0,
    velocity_filter: tuple[Literal["lowpass", "first-order", "butterworth"], float] | None = None,
    theta0: _Pair | None = None,
    dtheta0: _Pair | None = None,
) -> SimResult:
    """Run the paper's closed loop (Section IV) in ndo-core.

    The plant is arm (default: TwoLinkArm.default()) with friction (default:
    RevisedFriction.paper(); CoulombViscous((0, 0), (0, 0)) for none) and an
    optional load, integrated by RK4 at plant_dt. Computed-torque control
    T = J(θ)(θ̈r + Kd ė + Kp e) + G − d̂ on the observer's arm model and the NDO
    run every dt with the input held; d̂ is fed forward only if compensation
    is True. reference is one waveform per joint (default: square waves ±0.5
    rad every 4 s and ±0.3 rad every 3 s); kp, kd default to 100 and 20
    (10 rad/s, critically damped). The observer is either given (then c,
    method and dt must be None) or built from c (50), method ("foh") and dt
    (1e-3). velocity_noise is the tachometer noise's standard deviation
    (rad/s, seeded by seed), velocity_filter a low-pass ("lowpass" or
    "butterworth", cutoff in Hz) in front of both controller and NDO. The
    GIL is released while it runs.
    """
