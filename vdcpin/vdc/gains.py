r"""VDC gains: per link (eq. 9-10) and per joint (eq. 18-23), from YAML or from defaults.

A gains file (``robots/<robot>.gains.yaml``) names links by their URDF link name and joints by
their URDF joint name (and, optionally, its ``robot``: the robot's name or its URDF's, checked);
``defaults`` blocks fill what is not listed::

    links:
      defaults: {k_B: 20.0, rho: 50.0}
      link1: {k_B: 30.0}            # a scalar fills the six diagonal entries of K_B
    parameter_bounds: {lower_ratio: 0.6, upper_ratio: 1.8, zero_band: 0.1}
    joints:
      defaults: {t_s_lower: -500.0, t_s_upper: 500.0, k_tau: 0.5}
      joint1: {lambda: 20.0, k_p: 350.0, k_I: 2000.0, lambda_q: 0.8, lambda_phi: 20.0,
               lambda_tau: 0.005, k_phi: 200.0}

How to choose them on a new robot (:func:`default_gains` applies these rules, a starting point,
not a tuning). Every rate is proportional to the robot's bandwidth :math:`\omega_b`
(:func:`vdcpin.bandwidth.bandwidth`, the one every controller's defaults are matched to: 20.0
rad/s on the paper's arm, its Table 3's :math:`\lambda`); the table gives them at
:math:`\omega_b` = 20 rad/s. :math:`M_{ii}` is the effective inertia of joint :math:`i` at the
neutral posture, :math:`1 / (M^{-1})_{ii}` (the inertia the joint feels with the other joints
free, which the joint loops see), :math:`m_k` the link's mass, :math:`k` and :math:`I` the
joint's stiffness and motor inertia):

=============== ================================== =====================================
gain            rule                               reason
=============== ================================== =====================================
``lambda``      20 1/s (:math:`\omega_b`)          position error closes at
                                                   :math:`\omega_b` (paper: 20)
``k_p``         100 :math:`M_{ii}` N·m·s/rad       velocity loop at ~100 rad/s
``k_I``         2500 :math:`M_{ii}` N·m/rad        integral zero a quarter of that
``t_s_lower``,  ∓0.25 rad × ``k_I``                integral saturates after 0.25 rad of
``t_s_upper``                                      accumulated velocity error (paper:
                                                   2000 × 0.25 = 500)
``lambda_q``    0.5                                paper (0.8, 0.5)
``lambda_phi``  10 1/s                             paper (20, 10)
``lambda_tau``  50 / :math:`k` rad/(N·m·s)         torque error closes at 50 1/s through
                                                   the spring (paper: 50 / 10⁴ = 0.005)
``k_phi``       100 :math:`I` N·m·s/rad            motor velocity loop at 100 rad/s
                                                   (paper: 200 for I = 2)
``k_tau``       0.5                                paper
``k_B``         3 :math:`m_k` (linear entries),    twist errors decay at ~3 m/s per m/s
                20 :math:`\lambda_{max}(I_k)`      and ~20 rad/s per rad/s (paper: 30
                (angular entries, inertia about    for the 10 kg link of 1.6 kg·m²)
                the link frame's origin)
``rho``         5 × the parameter's scale          the estimate can move by its own size
                (its nominal value, or the band    in a fraction of a second (paper: 50
                around zero)                       for the 10 kg mass)
bounds          60 %-180 % of nominal              paper, widened around zero
=============== ================================== =====================================

Raise ``k_p`` and ``k_B`` for stiffer tracking, lower them if the motors saturate; keep
``lambda`` well below the spring's resonance :math:`\sqrt{k/M_{ii}}`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..bandwidth import bandwidth
from ..config_file import check_keys, check_names, check_robot, number, read_yaml, shown
from ..exceptions import ConfigError
from ..robot import Robot, effective_inertia
from .joints import JointGains
from .parameters import nominal_parameters, parameter_bands
from .spatial import NUM_PARAMETERS

#: YAML key of each :class:`JointGains` field (the paper's λ is ``lambda``).
JOINT_KEYS = {
    "lambda": "lam",
    "k_p": "k_p",
    "k_I": "k_I",
    "t_s_lower": "t_s_lower",
    "t_s_upper": "t_s_upper",
    "lambda_q": "lam_q",
    "lambda_phi": "lam_phi",
    "lambda_tau": "lam_tau",
    "k_phi": "k_phi",
    "k_tau": "k_tau",
}
LINK_KEYS = ("k_B", "rho")
BOUND_KEYS = ("lower_ratio", "upper_ratio", "zero_band")
TOP_KEYS = ("robot", "links", "joints", "parameter_bounds")


@dataclass(frozen=True)
class ParameterBounds:
    """Bounds of the adaptive estimates relative to the nominal parameters.

    Attributes:
        lower_ratio: Lower end, fraction of the nominal value (paper: 0.6).
        upper_ratio: Upper end (paper: 1.8).
        zero_band: Absolute band around parameters whose nominal value is (near) zero, as a
            fraction of the link's own scale (see :mod:`vdcpin.vdc.parameters`).
    """

    lower_ratio: float = 0.6
    upper_ratio: float = 1.8
    zero_band: float = 0.1


@dataclass(frozen=True)
class VDCGains:
    """All gains of a VDC controller.

    Attributes:
        k_B: Diagonal of :math:`K_B` per link (eq. 9), shape ``(n, 6)``: N·s/m (linear rows),
            N·m·s/rad (angular rows).
        rho: Adaptation rates :math:`\\rho` per parameter (eq. 10), shape ``(n, 10)``.
        bounds: Bounds of the estimates.
        joints: Gains of the flexible-joint law.
    """

    k_B: np.ndarray
    rho: np.ndarray
    bounds: ParameterBounds
    joints: JointGains


def link_names(model: pin.Model) -> list[str]:
    """URDF name of the link each joint moves (the first body frame on the joint)."""
    names = []
    for j in range(1, model.njoints):
        names.append(
            next(f.name for f in model.frames if f.type == pin.BODY and f.parentJoint == j)
        )
    return names


def default_gains(robot: Robot) -> VDCGains:
    """Gains for any robot from the rules of the module docstring, every rate scaled by
    :math:`\\omega_b / 20` rad/s (:func:`vdcpin.bandwidth.bandwidth`)."""
    model = robot.model
    inertia = effective_inertia(model)
    c = bandwidth(robot) / 20.0  # the table's rates are for 20 rad/s
    k_I = 2500.0 * c**2 * inertia
    ones = np.ones(robot.nv)
    joints = JointGains(
        lam=20.0 * c * ones,
        k_p=100.0 * c * inertia,
        k_I=k_I,
        t_s_lower=-0.25 * k_I,
        t_s_upper=0.25 * k_I,
        lam_q=0.5 * ones,
        lam_phi=10.0 * c * ones,
        lam_tau=50.0 * c / robot.stiffness,
        k_phi=100.0 * c * robot.motor_inertia,
        k_tau=0.5 * ones,
    )
    k_B = np.zeros((robot.nv, 6))
    for k, inertia in enumerate(model.inertias[1:]):
        about_origin = inertia.inertia + inertia.mass * (  # parallel axis: origin of the frame
            inertia.lever @ inertia.lever * np.eye(3) - np.outer(inertia.lever, inertia.lever)
        )
        k_B[k, :3] = 3.0 * c * inertia.mass
        k_B[k, 3:] = 20.0 * c * np.linalg.eigvalsh(about_origin)[-1]
    theta = nominal_parameters(model)
    rho = 5.0 * np.maximum(np.abs(theta), parameter_bands(theta))
    return VDCGains(k_B, rho, ParameterBounds(), joints)


def _per_item(value: object, width: int, file: str, name: str, key: str) -> np.ndarray:
    values = value if isinstance(value, list) else [value]
    if len(values) not in (1, width):
        raise ConfigError(
            f"must be a number or a list of {width}, got {shown(value)}", file=file, key=key
        )
    numbers_ = [number(x, file, name, key) for x in values]
    if min(numbers_) < 0.0:
        raise ConfigError("must not be negative", file=file, joint=name, key=key)
    return np.broadcast_to(np.array(numbers_), (width,)).copy()


def parse_gains(data: object, robot: Robot, file: str = "<gains>") -> VDCGains:
    """Validate a gains document; unspecified gains take :func:`default_gains`.

    Args:
        data: The YAML document (a mapping).
        robot: The robot the gains are for.
        file: Name reported in errors.
    """
    base = default_gains(robot)
    top = check_keys(data, file, None, TOP_KEYS)
    check_robot(top, file, robot.file_names)
    links = check_names(
        top.get("links"), file, link_names(robot.model), "link", "links", defaults=True
    )
    k_B, rho = base.k_B.copy(), base.rho.copy()
    link_defaults = check_keys(links.get("defaults"), file, "defaults", LINK_KEYS)
    for k, name in enumerate(link_names(robot.model)):
        entry = {**link_defaults, **check_keys(links.get(name), file, name, LINK_KEYS)}
        if "k_B" in entry:
            k_B[k] = _per_item(entry["k_B"], 6, file, name, "k_B")
        if "rho" in entry:
            rho[k] = _per_item(entry["rho"], NUM_PARAMETERS, file, name, "rho")
    raw_bounds = check_keys(top.get("parameter_bounds"), file, None, BOUND_KEYS)
    bounds = ParameterBounds(
        **{key: number(value, file, None, key) for key, value in raw_bounds.items()}
    )
    joints = check_names(
        top.get("joints"), file, robot.joint_names, "joint", "joints", defaults=True
    )
    joint_defaults = check_keys(joints.get("defaults"), file, "defaults", tuple(JOINT_KEYS))
    columns = {f.name: getattr(base.joints, f.name).copy() for f in fields(JointGains)}
    for i, name in enumerate(robot.joint_names):
        entry = {**joint_defaults, **check_keys(joints.get(name), file, name, tuple(JOINT_KEYS))}
        for key, value in entry.items():
            columns[JOINT_KEYS[key]][i] = number(value, file, name, key)
    joint_gains = JointGains(**columns)
    for key, attribute in JOINT_KEYS.items():  # the paper asks every gain > 0, t_s^- < 0
        values = getattr(joint_gains, attribute)
        bad = np.flatnonzero(values >= 0.0 if key == "t_s_lower" else values <= 0.0)
        if bad.size:
            raise ConfigError(
                f"must be {'negative' if key == 't_s_lower' else 'positive'}, "
                f"got {values[bad[0]]:g}",
                file=file,
                joint=robot.joint_names[bad[0]],
                key=key,
            )
    return VDCGains(k_B, rho, bounds, joint_gains)


def load_gains(path: str | Path, robot: Robot) -> VDCGains:
    """Read and validate a gains file; see :func:`parse_gains`."""
    return parse_gains(read_yaml(Path(path), "gains file"), robot, file=str(path))


def _flow(values: np.ndarray) -> str:
    """A YAML flow list of exact floats (``repr`` round-trips)."""
    return "[" + ", ".join(repr(float(x)) for x in values) + "]"


def gains_template(robot: Robot, gains: VDCGains) -> str:
    """A gains file holding ``gains`` for ``robot``, every value written out (exactly: reading
    it back gives ``gains``), with the units and the rules of the defaults as comments."""
    lines = [
        f"# VDC gains of {robot.name} for vdcpin; the rules behind the defaults and how to tune",
        "# them: vdcpin/vdc/gains.py. Units (revolute / prismatic joints):",
        "# k_B: N·s/m (3 linear entries), N·m·s/rad (3 angular) per link frame; rho per",
        "# parameter, in Pinocchio's order m, m c (3), I (6: xx xy yy xz yz zz) about the frame;",
        "# lambda, lambda_phi: 1/s; k_p, k_phi: N·m·s/rad; k_I: N·m/rad; t_s: N·m;",
        "# lambda_q: -; lambda_tau: rad/(N·m·s); k_tau: -.",
        f"robot: {robot.name}",
        "links:",
    ]
    for k, name in enumerate(link_names(robot.model)):
        lines += [
            f"  {name}:",
            f"    k_B: {_flow(gains.k_B[k])}",
            f"    rho: {_flow(gains.rho[k])}",
        ]
    b = gains.bounds
    lines.append(
        f"parameter_bounds: {{lower_ratio: {b.lower_ratio!r}, upper_ratio: {b.upper_ratio!r}, "
        f"zero_band: {b.zero_band!r}}}"
    )
    lines.append("joints:")
    for i, name in enumerate(robot.joint_names):
        lines.append(f"  {name}:")
        for key, attribute in JOINT_KEYS.items():
            lines.append(f"    {key}: {float(getattr(gains.joints, attribute)[i])!r}")
    return "\n".join(lines) + "\n"
