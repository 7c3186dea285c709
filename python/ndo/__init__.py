"""ndo: the nonlinear disturbance observer of Chen, Ballance, Gawthrop and
O'Reilly (IEEE Trans. Industrial Electronics 47(4), 2000) for robot arms.

It estimates the lumped disturbance d in J(θ) θ̈ + G(θ, θ̇) = T + d from joint
angles, velocities and inputs alone. d is what acts on the arm: friction
opposes motion, so it enters as a negative d when θ̇ > 0.

The numerics run in the Rust crate ndo-core; this package adds the command
line, plotting and data I/O.
"""

from ndo._ndo import (
    DEFAULT_C,
    DEFAULT_DT,
    FAULT_POLICIES,
    FILTER_KINDS,
    MAX_JOINTS,
    METHODS,
    Arm,
    Certificate,
    ConcurrentUseError,
    CoulombViscous,
    Health,
    InputError,
    LoadStep,
    NdoError,
    Observer,
    ParameterError,
    RegionCertificate,
    RevisedFriction,
    SerialArm,
    SimResult,
    SimulationError,
    Sine,
    Square,
    TwoLinkArm,
    UnstableMethodError,
    UrdfError,
    VelocityFilter,
    __version__,
    certificate,
    design_gain,
    estimate_error,
    gain_for_rate,
    lyapunov,
    lyapunov_rate,
    region_certificate,
    simulate,
    stability_limit,
    steady_state_error,
)
from ndo.auto import Choice as ObserverChoice
from ndo.auto import choose as choose_observer
from ndo.identification import Identification, IdentificationError, identify
from ndo.noise import NoiseLevel, noise_level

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
    "CoulombViscous",
    "Health",
    "Identification",
    "IdentificationError",
    "InputError",
    "LoadStep",
    "NdoError",
    "NoiseLevel",
    "Observer",
    "ObserverChoice",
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
    "certificate",
    "choose_observer",
    "design_gain",
    "estimate_error",
    "gain_for_rate",
    "identify",
    "lyapunov",
    "lyapunov_rate",
    "noise_level",
    "region_certificate",
    "simulate",
    "stability_limit",
    "steady_state_error",
]
