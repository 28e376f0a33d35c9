"""Joint elasticity: the YAML sidecar that turns a rigid URDF into a flexible-joint robot.

A sidecar ``<robot>.elastic.yaml`` gives, per URDF joint name, the parameters of Spong's model

.. math::

    J \\ddot\\phi + f \\dot\\phi + K (\\phi - q) = u + u_d, \\qquad \\tau = K (\\phi - q)

(paper eq. 16-17). Units for a revolute joint (prismatic in brackets):

=================  ==================================  =================================
key                meaning                             unit
=================  ==================================  =================================
``stiffness``      spring stiffness :math:`K`          N·m/rad  [N/m]
``motor_inertia``  rotor inertia reflected through     kg·m²    [kg]
                   the gear, :math:`J`
``rotor_inertia``  rotor inertia before the gear       kg·m²    [kg]
``gear_ratio``     :math:`N`, with ``J = rotor·N²``    1
``motor_friction`` viscous motor friction :math:`f`    N·m·s/rad [N·s/m]
``link_damping``   viscous friction on the link side   N·m·s/rad [N·s/m]   (optional, 0)
``torque_limit``   largest motor torque :math:`|u|`    N·m      [N]     (optional, none)
=================  ==================================  =================================

Give either ``motor_inertia`` or both ``rotor_inertia`` and ``gear_ratio``. Stiffness, inertias,
gear ratio and torque limit must be positive, frictions not negative. A ``defaults`` block gives
every key that a joint's entry leaves out (all of them for a joint that ``joints`` does not
list); a joint's own ``motor_inertia`` replaces the defaults' ``rotor_inertia`` and
``gear_ratio``, and the other way round. Numbers may be written ``3e4`` or ``7.0e-5`` (YAML 1.2
style). The optional top-level ``gravity`` is the gravity vector of the robot in the world frame
(m/s²); the optional ``robot`` names the robot the file is for (its name or its URDF's).

Without a sidecar, :func:`default_elasticity` gives documented defaults scaled to the robot.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from .config_file import check_keys, check_names, check_robot, number, shown
from .exceptions import ConfigError
from .inertia import inertia_problem

#: Keys a joint entry (or ``defaults``) may hold.
JOINT_KEYS = (
    "stiffness",
    "motor_inertia",
    "rotor_inertia",
    "gear_ratio",
    "motor_friction",
    "link_damping",
    "torque_limit",
)
TOP_KEYS = ("robot", "gravity", "defaults", "joints", "links")
#: Keys of a link entry of a sidecar: what a URDF without ``<inertial>`` elements lacks.
LINK_KEYS = ("mass", "com", "inertia")

#: Natural frequency of the default spring against the link's own inertia, in Hz.
DEFAULT_FREQUENCY_HZ = 15.0
#: Largest static deflection of a default spring under gravity, rad (m).
DEFAULT_MAX_DEFLECTION = 0.05
#: Default motor friction as a fraction of the critical damping of the motor on its spring.
DEFAULT_FRICTION_RATIO = 0.1
#: Floor of the default reflected motor inertia (kg·m² or kg), for very light distal links.
DEFAULT_MIN_INERTIA = 1e-3


@dataclass(frozen=True)
class JointElasticity:
    """Per-joint elastic parameters, arrays of length ``nv`` in chain order.

    Attributes:
        stiffness: Spring stiffness K, N·m/rad (N/m for prismatic joints).
        motor_inertia: Reflected motor inertia J, kg·m² (kg).
        motor_friction: Viscous motor friction f, N·m·s/rad (N·s/m).
        link_damping: Viscous link-side friction, N·m·s/rad (N·s/m).
        torque_limit: Largest motor torque, N·m (N); ``inf`` where unlimited.
        source: The sidecar file, or ``"defaults"``.
    """

    stiffness: np.ndarray
    motor_inertia: np.ndarray
    motor_friction: np.ndarray
    link_damping: np.ndarray
    torque_limit: np.ndarray
    source: str


def _joint_parameters(entry: dict, file: str, joint: str) -> tuple[float, ...]:
    """(K, J, f, link damping, torque limit) of one joint, validated."""
    values = {key: number(v, file, joint, key) for key, v in entry.items() if v is not None}

    def need(key: str) -> float:
        if key not in values:
            raise ConfigError(
                "missing value (and no default for it)", file=file, joint=joint, key=key
            )
        return values[key]

    stiffness = need("stiffness")
    if "motor_inertia" in values and ("rotor_inertia" in values or "gear_ratio" in values):
        key = "rotor_inertia" if "rotor_inertia" in values else "gear_ratio"
        raise ConfigError(
            "give either motor_inertia or rotor_inertia with gear_ratio, not both",
            file=file,
            joint=joint,
            key=key,
        )
    if "motor_inertia" in values or "rotor_inertia" not in values and "gear_ratio" not in values:
        given = {"motor_inertia": need("motor_inertia")}
    else:
        given = {"rotor_inertia": need("rotor_inertia"), "gear_ratio": need("gear_ratio")}
    friction = need("motor_friction")
    damping = values.get("link_damping", 0.0)
    limit = values.get("torque_limit", math.inf)
    for key, value in {"stiffness": stiffness, **given, "torque_limit": limit}.items():
        if value <= 0.0:
            raise ConfigError(f"must be positive, got {value:g}", file=file, joint=joint, key=key)
    for key, value in (("motor_friction", friction), ("link_damping", damping)):
        if value < 0.0:
            raise ConfigError(
                f"must not be negative, got {value:g}", file=file, joint=joint, key=key
            )
    if "motor_inertia" in given:
        inertia = given["motor_inertia"]
    else:
        inertia = given["rotor_inertia"] * given["gear_ratio"] ** 2
    return stiffness, inertia, friction, damping, limit


def parse_elasticity(
    data: object,
    chain: list[str],
    known_joints: set[str],
    file: str = "<elastic>",
    robot_names: Collection[str] | None = None,
) -> tuple[JointElasticity, np.ndarray | None]:
    """Validate a sidecar's content and return its arrays in chain order.

    Args:
        data: The YAML document as loaded by ``yaml.safe_load`` (or an equivalent mapping).
        chain: Names of the controlled joints, root first.
        known_joints: Every joint name of the URDF; entries for joints of the URDF that are
            locked (off the chain) are accepted and ignored.
        file: Name reported in errors.
        robot_names: The names the sidecar's ``robot`` key may give (the robot's name and its
            URDF's); ``None`` accepts any.

    Returns:
        The elastic parameters and the gravity vector (m/s², ``None`` if not given).
    """
    top = check_keys(data, file, None, TOP_KEYS)
    if robot_names is not None:
        check_robot(top, file, robot_names)
    defaults = check_keys(top.get("defaults"), file, "defaults", JOINT_KEYS)
    known = list(chain) + sorted(set(known_joints) - set(chain))
    joints = check_names(top.get("joints"), file, known, "joint", "joints")
    entries = {name: check_keys(entry, file, name, JOINT_KEYS) for name, entry in joints.items()}
    rows = []
    for name in chain:
        own = entries.get(name, {})
        entry = dict(defaults)
        if "motor_inertia" in own:  # a joint's own way of giving J replaces the defaults'
            entry.pop("rotor_inertia", None)
            entry.pop("gear_ratio", None)
        if "rotor_inertia" in own or "gear_ratio" in own:
            entry.pop("motor_inertia", None)
        entry.update(own)
        rows.append(_joint_parameters(entry, file, name))
    columns = np.array(rows, dtype=float).reshape(len(chain), 5).T
    gravity = None
    if top.get("gravity") is not None:
        raw = top["gravity"]
        if not isinstance(raw, list) or len(raw) != 3:
            raise ConfigError(
                f"must be a list of three numbers (m/s²), got {shown(raw)}",
                file=file,
                key="gravity",
            )
        gravity = np.array([number(x, file, None, "gravity") for x in raw])
    return JointElasticity(*(c.copy() for c in columns), source=file), gravity


@dataclass(frozen=True)
class LinkInertia:
    """A link's mass properties, given by a sidecar where the URDF has none.

    Attributes:
        mass: kg.
        com: Centre of mass in the link frame, m, size 3.
        inertia: Rotational inertia about the centre of mass, link frame axes, kg·m²:
            ``ixx, iyy, izz, ixy, ixz, iyz``.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    @property
    def matrix(self) -> np.ndarray:
        """The 3×3 rotational inertia about the centre of mass, kg·m²."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def parse_link_inertias(data: object, links: list[str], file: str) -> dict[str, LinkInertia]:
    """The ``links`` section of a sidecar: per link ``mass`` (kg, > 0), ``com`` (3 numbers,
    m) and ``inertia`` (6 numbers, kg·m²), each checked: the inertia must be that of a body
    (:func:`vdcpin.inertia.inertia_problem`: its principal moments not negative and each at
    most the sum of the other two).

    Args:
        data: The sidecar document.
        links: The URDF's link names.
        file: Name reported in errors.
    """
    top = check_keys(data, file, None, TOP_KEYS)
    entries = check_names(top.get("links"), file, links, "link", "links")
    inertias = {}
    for name, entry in entries.items():
        entry = check_keys(entry, file, name, LINK_KEYS)
        for key in LINK_KEYS:
            if key not in entry:
                raise ConfigError(f"missing value of link '{name}'", file=file, key=key)
        mass = number(entry["mass"], file, None, "mass")
        com, inertia = (
            _numbers(entry[key], size, file, name, key)
            for key, size in (("com", 3), ("inertia", 6))
        )
        link = LinkInertia(mass, com, inertia)
        if not mass > 0.0:
            raise ConfigError(
                f"link '{name}': must be positive, got {mass:g}", file=file, key="mass"
            )
        problem = inertia_problem(mass, link.matrix)
        if problem is not None:
            raise ConfigError(
                f"link '{name}': not the inertia of a body: {problem}", file=file, key="inertia"
            )
        inertias[name] = link
    return inertias


def _numbers(value: object, size: int, file: str, link: str, key: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != size:
        raise ConfigError(
            f"link '{link}': must be a list of {size} numbers, got {shown(value)}",
            file=file,
            key=key,
        )
    return np.array([number(x, file, None, key) for x in value])


def default_elasticity(
    joint_inertia: np.ndarray, gravity_torque: np.ndarray | None = None
) -> JointElasticity:
    r"""Defaults for a robot without a sidecar, scaled to its own inertia and weight.

    With :math:`J_i` the design inertia of joint :math:`i` (the geometric mean of its inertia
    with the other joints free and locked, :func:`vdcpin.robot.design_inertia`) and
    :math:`\bar g_i` a bound of its gravity torque over every posture
    (:func:`vdcpin.robot.gravity_torque_bound`):

    .. math::

        I_i = \max(J_i, J_{min}), \quad
        K_i = \max\left(I_i (2\pi f_n)^2,\ \bar g_i / \delta_{max}\right), \quad
        f_i = 2\zeta \sqrt{K_i I_i}

    with :math:`f_n` = ``DEFAULT_FREQUENCY_HZ`` (15 Hz), :math:`\delta_{max}` =
    ``DEFAULT_MAX_DEFLECTION`` (0.05 rad), :math:`\zeta` = ``DEFAULT_FRICTION_RATIO`` (0.1)
    and :math:`J_{min}` = ``DEFAULT_MIN_INERTIA`` (10⁻³ kg·m²): a geared motor whose
    reflected inertia is that of its link, a spring that resonates near 15 Hz against the
    link and that sags by at most 0.05 rad under gravity in any posture (the static
    deflection :math:`g_i(q) / K_i`), no link damping, no torque limit.

    Args:
        joint_inertia: Design inertia of each joint, kg·m² (kg).
        gravity_torque: Bound of each joint's gravity torque, N·m (N); none by default.
    """
    inertia = np.maximum(np.asarray(joint_inertia, dtype=float), DEFAULT_MIN_INERTIA)
    stiffness = inertia * (2.0 * math.pi * DEFAULT_FREQUENCY_HZ) ** 2
    if gravity_torque is not None:
        stiffness = np.maximum(stiffness, np.asarray(gravity_torque) / DEFAULT_MAX_DEFLECTION)
    friction = 2.0 * DEFAULT_FRICTION_RATIO * np.sqrt(stiffness * inertia)
    n = inertia.size
    return JointElasticity(
        stiffness, inertia, friction, np.zeros(n), np.full(n, math.inf), source="defaults"
    )


def sidecar_template(robot_name: str, chain: list[str], defaults: JointElasticity) -> str:
    """A commented sidecar for ``chain``, filled with :func:`default_elasticity` values."""
    lines = [
        f"# Joint elasticity of {robot_name} for vdcpin (see vdcpin/elastic.py for the model).",
        "# Units (revolute / prismatic): stiffness N·m/rad / N/m; motor_inertia kg·m² / kg,",
        "# reflected through the gear (or give rotor_inertia and gear_ratio instead);",
        "# motor_friction and link_damping N·m·s/rad / N·s/m; torque_limit N·m / N.",
        "# The values below are vdcpin's defaults scaled to this robot: replace them with",
        "# your drives' data sheet figures.",
        f"robot: {robot_name}",
        "# gravity: [0.0, 0.0, -9.81]  # m/s², world frame",
        "defaults:",
        "  link_damping: 0.0",
        "joints:",
    ]
    for i, name in enumerate(chain):
        lines += [
            f"  {name}:",
            f"    stiffness: {defaults.stiffness[i]:.6g}",
            f"    motor_inertia: {defaults.motor_inertia[i]:.6g}",
            f"    motor_friction: {defaults.motor_friction[i]:.6g}",
            "    # torque_limit: 100.0",
        ]
    return "\n".join(lines) + "\n"
