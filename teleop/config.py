"""Configuration tree of the teleoperation simulation: frozen dataclasses with defaults."""

from __future__ import annotations

from dataclasses import dataclass, field

from core.errors import ConfigError

ARM_DOF = 7
"""Arm joints of the Panda; the model has two more (the fingers)."""

HOME_Q: tuple[float, ...] = (0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785)
"""Home joint configuration, rad: tool about 0.45 m in front of the base, pointing down."""


def _check_len(name: str, values: tuple[float, ...], n: int) -> None:
    if len(values) != n:
        raise ConfigError(f"{name} needs {n} values, got {len(values)}")


@dataclass(frozen=True)
class ImpedanceConfig:
    """Follower joint impedance: tau = K (q_d - q) - D qdot + C qdot + g."""

    stiffness: tuple[float, ...] = (300.0, 300.0, 300.0, 200.0, 100.0, 60.0, 30.0)
    """K diagonal, Nm/rad (the paper's values)."""
    damping_ratio: float = 0.7
    """zeta in D_ii = 2 zeta sqrt(K_ii M_ii), M from the mass matrix at home."""
    torque_limit: tuple[float, ...] = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
    """|tau| bound per joint, Nm (Franka's datasheet)."""
    torque_rate_limit: float = 1000.0
    """|dtau/dt| bound, Nm/s (Franka's datasheet)."""

    def __post_init__(self) -> None:
        _check_len("stiffness", self.stiffness, ARM_DOF)
        _check_len("torque_limit", self.torque_limit, ARM_DOF)
        if not 0.0 < self.damping_ratio < 5.0:
            raise ConfigError(f"damping_ratio must be in (0, 5), got {self.damping_ratio}")


@dataclass(frozen=True)
class GripperConfig:
    """Finger PD towards the commanded opening (per finger, 0 = closed, 0.04 m = open)."""

    stiffness: float = 300.0
    """N/m per finger."""
    damping: float = 3.0
    """N s/m per finger."""
    force_limit: float = 35.0
    """N per finger (70 N grasp force in all, as a Franka Hand)."""


@dataclass(frozen=True)
class SensorNoiseConfig:
    """White noise on the follower's measured signals (standard deviations)."""

    position: float = 2e-5
    """rad."""
    velocity: float = 5e-4
    """rad/s."""
    torque: float = 0.02
    """Nm, on the measured joint torques that are recorded."""


@dataclass(frozen=True)
class ObserverConfig:
    """Generalised-momentum observer and wrench estimate."""

    gain: float = 50.0
    """K_o, 1/s: the estimate is a first-order low pass of the true external torque."""
    wrench_regularisation: float = 1e-6
    """lambda^2 of the damped least-squares wrench solve."""


@dataclass(frozen=True)
class SafetyConfig:
    """Reflex bounds on the estimated external wrench and torques; crossing one stops the arm."""

    max_force: float = 90.0
    """N, norm of the estimated force at the tool."""
    max_torque: float = 20.0
    """Nm, norm of the estimated torque at the tool."""
    max_joint_torque: tuple[float, ...] = (60.0, 60.0, 60.0, 60.0, 12.0, 12.0, 12.0)
    """Nm, per joint, on the estimated external joint torques."""

    def __post_init__(self) -> None:
        _check_len("max_joint_torque", self.max_joint_torque, ARM_DOF)


@dataclass(frozen=True)
class LeaderConfig:
    """Leader arm: gravity-compensated, damped, back-driven by the operator's hand."""

    feedback_gain: float = 1.0
    """k_fb: leader feedback torque = -k_fb * follower tau_ext_hat (Franka sign)."""
    joint_damping: tuple[float, ...] = (3.0, 3.0, 3.0, 3.0, 0.6, 0.6, 0.3)
    """Nm s/rad, the leader's viscous damping (the operator's arm is damped too)."""
    nullspace_stiffness: float = 4.0
    """Nm/rad towards the home posture, in the leader's null space."""

    def __post_init__(self) -> None:
        _check_len("joint_damping", self.joint_damping, ARM_DOF)


@dataclass(frozen=True)
class CameraConfig:
    """The two cameras, rendered offscreen at the sample rate."""

    width: int = 224
    height: int = 224
    enabled: bool = True

    def __post_init__(self) -> None:
        if not (16 <= self.width <= 4096 and 16 <= self.height <= 4096):
            raise ConfigError(f"camera size must be 16..4096 px, got {self.width}x{self.height}")


@dataclass(frozen=True)
class TeleopConfig:
    """Everything that fixes a teleoperation episode, together with task name and seed."""

    timestep: float = 0.001
    """s, the 1 kHz control and physics step."""
    sample_rate: float = 30.0
    """Hz, the rate of recorded samples and camera frames."""
    max_duration: float = 40.0
    """s, an episode stops here if the operator has not finished."""
    impedance: ImpedanceConfig = field(default_factory=ImpedanceConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    noise: SensorNoiseConfig = field(default_factory=SensorNoiseConfig)
    observer: ObserverConfig = field(default_factory=ObserverConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    leader: LeaderConfig = field(default_factory=LeaderConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)

    def __post_init__(self) -> None:
        if not 1e-4 <= self.timestep <= 5e-3:
            raise ConfigError(f"timestep must be in [1e-4, 5e-3] s, got {self.timestep}")
        if not 1.0 <= self.sample_rate <= 1.0 / self.timestep:
            raise ConfigError(f"sample_rate must be in [1, {1 / self.timestep:g}] Hz")
        if self.max_duration <= 0:
            raise ConfigError(f"max_duration must be positive, got {self.max_duration}")
