"""The flexible-joint robot: a Pinocchio model of a serial chain plus its joint elasticity."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from .config_file import read_yaml, shown
from .elastic import (
    JointElasticity,
    LinkInertia,
    default_elasticity,
    parse_elasticity,
    parse_link_inertias,
)
from .exceptions import ConfigError, DefaultElasticityWarning, RobotModelError
from .robot_sources import RobotSource, bundled_robots_dir, resolve_source
from .urdf_tree import inspect_urdf


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial robot arm with elastic joints.

    Attributes:
        name: Short name (bundled or example-robot-data name, or the URDF's file stem).
        model: Pinocchio model of the controlled chain (joints off the chain locked). Its
            ``gravity`` is the robot's gravity vector.
        elasticity: Per-joint elastic parameters, arrays of length ``nv``.
        urdf_path: The URDF the model was built from.
        tip: The end link of the chain, or ``None`` if the URDF is serial and none was given.
        locked_joints: URDF joints held at their neutral value (off the base-to-tip chain).
        urdf_name: The URDF's ``<robot name>``.
    """

    name: str
    model: pin.Model
    elasticity: JointElasticity
    urdf_path: Path
    tip: str | None = None
    locked_joints: tuple[str, ...] = ()
    urdf_name: str = ""
    package_dirs: tuple[Path, ...] = field(default=(), repr=False)
    _full_model: pin.Model | None = field(default=None, repr=False)

    @property
    def nq(self) -> int:
        """Size of the link configuration ``q``."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of joints, size of ``v``, ``phi`` and every elastic array."""
        return self.model.nv

    @property
    def joint_names(self) -> list[str]:
        """Controlled joints, base first."""
        return list(self.model.names)[1:]

    @property
    def file_names(self) -> set[str]:
        """The names a file of the robot (a sidecar, a gains file) may give as its ``robot``:
        the robot's name and its URDF's."""
        return {self.name, self.urdf_name} - {""}

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector in the world frame, m/s²."""
        return self.model.gravity.linear.copy()

    @property
    def stiffness(self) -> np.ndarray:
        """Spring stiffness K, N·m/rad (N/m for prismatic joints)."""
        return self.elasticity.stiffness

    @property
    def motor_inertia(self) -> np.ndarray:
        """Motor inertia reflected through the gear J, kg·m² (kg)."""
        return self.elasticity.motor_inertia

    @property
    def motor_friction(self) -> np.ndarray:
        """Viscous motor friction f, N·m·s/rad (N·s/m)."""
        return self.elasticity.motor_friction

    @property
    def link_damping(self) -> np.ndarray:
        """Viscous link-side friction, N·m·s/rad (N·s/m)."""
        return self.elasticity.link_damping

    @property
    def torque_limit(self) -> np.ndarray:
        """Largest motor torque, N·m (N); ``inf`` where unlimited."""
        return self.elasticity.torque_limit

    @cached_property
    def visual_model(self) -> pin.GeometryModel:
        """Visual geometry of the chain (empty where the URDF has no meshes), loaded on demand."""
        full = self._full_model if self._full_model is not None else self.model
        try:
            geometry = pin.buildGeomFromUrdf(
                full,
                str(self.urdf_path),
                pin.GeometryType.VISUAL,
                package_dirs=[str(p) for p in self.package_dirs],
            )
        except (RuntimeError, ValueError) as error:
            raise ConfigError(
                f"cannot load visual meshes: {error}", file=str(self.urdf_path)
            ) from error
        if self._full_model is None:
            return geometry
        locked = [self._full_model.getJointId(name) for name in self.locked_joints]
        _, reduced = pin.buildReducedModel(
            self._full_model, geometry, locked, pin.neutral(self._full_model)
        )
        return reduced


def model_default_elasticity(model: pin.Model) -> JointElasticity:
    r""":func:`vdcpin.elastic.default_elasticity` for ``model``: each joint's design inertia
    :math:`\sqrt{M^{free}_i M^{locked}_i}` (:func:`design_inertia`) and its gravity torque
    bound (:func:`gravity_torque_bound`, with the model's gravity)."""
    return default_elasticity(design_inertia(model), gravity_torque_bound(model))


def neutral_mass_matrix(model: pin.Model) -> np.ndarray:
    """The joint-space mass matrix :math:`M(q_0)` at the neutral posture, symmetric (CRBA fills
    its upper triangle), kg·m² (kg)."""
    mass = pin.crba(model, model.createData(), pin.neutral(model))
    return np.triu(mass) + np.triu(mass, 1).T


def effective_inertia(model: pin.Model) -> np.ndarray:
    """Each joint's effective inertia :math:`1 / (M^{-1})_{ii}` at the neutral posture: what
    the joint moves when the others are free, kg·m² (kg)."""
    return 1.0 / np.linalg.inv(neutral_mass_matrix(model)).diagonal()


def design_inertia(model: pin.Model) -> np.ndarray:
    r"""The inertia a default spring is sized against, kg·m² (kg):

    .. math::

        J_i = \sqrt{M^{free}_i \, M^{locked}_i}, \qquad
        M^{free}_i = 1 / (M^{-1})_{ii}, \quad M^{locked}_i = M_{ii}

    at the neutral posture. A spring :math:`K_i = J_i \omega_n^2` then resonates at
    :math:`\omega_n (M^{free}_i / M^{locked}_i)^{\mp 1/4}` against the joint's inertia with
    the other joints free or locked, the two frequencies every mode of the chain lies near,
    geometrically centred on :math:`\omega_n`. Either inertia alone fails long chains: sized
    to the free inertia, a base spring carrying a 32-link chain is so soft that any motion
    stretches it beyond a radian; sized to the locked one, a 64-link chain's fastest mode runs
    at 8 kHz, far past what a 1 kHz controller can see, and VDC loses it even at rest.
    """
    return np.sqrt(effective_inertia(model) * np.diag(neutral_mass_matrix(model)))


def gravity_torque_bound(model: pin.Model) -> np.ndarray:
    r"""An upper bound of each joint's gravity torque over every posture, N·m (N):

    .. math::

        \bar g_i = \|g\| \, s_i \sum_{k \succeq i} m_k \, \bar r_{ik}
        \;\ge\; \max_q |g_i(q)|

    over the bodies :math:`k` that joint :math:`i` carries, with :math:`\bar r_{ik}` a
    bound of the distance from body :math:`k`'s centre of mass to joint :math:`i`'s axis (the
    distance from the axis of the first point beyond it, then, by the triangle inequality,
    every further joint offset, prismatic travel (its largest finite limit) and the centre of
    mass offset; :math:`\bar r_{ik} = 1` for a prismatic joint :math:`i`, whose torque is a
    force), and :math:`s_i = \sin\angle(a_i, g)` where the axis :math:`a_i` keeps its
    angle to gravity in every posture (every revolute joint before it turns about the
    vertical), else 1. A joint turning about the vertical gets 0. Bounds over every posture,
    not just the joint range: conservative, 1.0-2.5 times the worst sampled torque on the
    bundled robots and the benchmark chains.
    """
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    gravity = np.asarray(model.gravity.linear, dtype=float)
    weight = float(np.linalg.norm(gravity))
    if weight == 0.0:
        return np.zeros(model.nv)
    down = gravity / weight
    prismatic, axis, travel = {}, {}, {}
    for j in range(1, model.njoints):
        v = model.joints[j].idx_v
        jacobian = np.reshape(pin.getJointJacobian(model, data, j, pin.LOCAL), (6, model.nv))
        motion = jacobian[:, v]  # [linear; angular]
        prismatic[j] = bool(np.linalg.norm(motion[3:]) < 1e-12)
        local = motion[:3] if prismatic[j] else motion[3:]
        axis[j] = local / np.linalg.norm(local)  # in the joint's frame
        q = model.joints[j].idx_q
        limits = np.abs([model.lowerPositionLimit[q], model.upperPositionLimit[q]])
        travel[j] = float(limits.max()) if prismatic[j] and np.all(limits < 1e10) else 0.0
    bound = np.zeros(model.nv)
    for i in range(1, model.njoints):
        world_axis = data.oMi[i].rotation @ axis[i]
        vertical = all(  # so that the axis keeps its angle to gravity
            prismatic[a] or np.linalg.norm(np.cross(data.oMi[a].rotation @ axis[a], down)) < 1e-9
            for a in _path(model, 0, i)[:-1]
        )
        factor = float(np.linalg.norm(np.cross(world_axis, down))) if vertical else 1.0
        moment = 0.0
        for k in range(i, model.njoints):
            path = _path(model, i, k)
            if path is None:
                continue
            mass = model.inertias[k].mass
            if prismatic[i]:
                moment += mass
                continue
            points = [model.jointPlacements[j].translation for j in path]
            points.append(model.inertias[k].lever)
            first = points[0]
            distance = np.linalg.norm(first - (first @ axis[i]) * axis[i])
            distance += sum(np.linalg.norm(p) for p in points[1:]) + sum(travel[j] for j in path)
            moment += mass * distance
        bound[model.joints[i].idx_v] = weight * factor * moment
    return bound


def fastest_spring_mode(robot: Robot) -> float:
    """The highest natural frequency of the flexible robot linearised at its neutral posture
    without friction, rad/s: the largest :math:`\\omega` with

    .. math::

        \\det\\left(\\begin{bmatrix} K & -K \\\\ -K & K \\end{bmatrix}
        - \\omega^2 \\begin{bmatrix} M(q_0) & 0 \\\\ 0 & J \\end{bmatrix}\\right) = 0.

    What sets the step a discretisation of the robot needs (:class:`vdcpin.observers.EKF`
    chooses its substeps from it)."""
    n = robot.model.nv
    zero = np.zeros((n, n))
    mass = neutral_mass_matrix(robot.model)
    inertia = np.block([[mass, zero], [zero, np.diag(robot.motor_inertia)]])
    K = np.diag(robot.stiffness)
    squared = np.linalg.eigvals(np.linalg.solve(inertia, np.block([[K, -K], [-K, K]])))
    return float(np.sqrt(max(squared.real.max(), 0.0)))


def check_mass(model: pin.Model, file: str) -> None:
    """Every joint must move some mass or inertia: the joint-space mass matrix
    :math:`M(q_0)` at the neutral posture positive definite.

    Raises:
        RobotModelError: Naming the first joint whose :math:`M_{ii} = 0` and the links it
            carries that have no mass (no ``<inertial>``), or saying that :math:`M` is
            singular.
    """
    mass = neutral_mass_matrix(model)
    scale = max(float(np.abs(mass).max()), 1e-300)
    names = list(model.names)
    bodies = {frame.parentJoint: frame.name for frame in model.frames if frame.type == pin.BODY}
    for i in range(1, model.njoints):
        if mass[model.joints[i].idx_v, model.joints[i].idx_v] > 1e-12 * scale:
            continue
        carried = [j for j in range(i, model.njoints) if _path(model, i, j) is not None]
        empty = [bodies.get(j, names[j]) for j in carried if model.inertias[j].mass <= 0.0]
        what = (
            f"the links it carries have no mass: {', '.join(empty)}"
            if empty
            else "the links it carries hold their mass on its axis, with no inertia about it"
        )
        raise RobotModelError(
            f"moves no mass or inertia ({what}); add <inertial> elements with a mass and an "
            "inertia to the URDF, or give them in the sidecar's links section",
            file=file,
            joint=names[i],
        )
    try:
        np.linalg.cholesky(mass)
    except np.linalg.LinAlgError:
        raise RobotModelError(
            "its joint-space mass matrix is singular at the neutral posture: some links "
            "carry no inertia about the joints that move them; add <inertial> elements",
            file=file,
        ) from None


def _path(model: pin.Model, joint: int, other: int) -> list[int] | None:
    """The joints after ``joint`` up to ``other``, outwards, or ``None`` if ``joint`` does
    not move ``other`` (``0``, the universe, moves every joint)."""
    path = []
    while other > joint:
        path.append(other)
        other = model.parents[other]
    return path[::-1] if other == joint else None


def _find_sidecar(source: RobotSource) -> Path | None:
    """``<stem>.elastic.yaml`` beside the URDF, else ``robots/<name>.elastic.yaml`` if named."""
    candidates = [source.urdf_path.with_name(f"{source.urdf_path.stem}.elastic.yaml")]
    if source.named:
        candidates.append(bundled_robots_dir() / f"{source.name}.elastic.yaml")
    return next((path for path in candidates if path.is_file()), None)


def _build_model(
    source: RobotSource, chain: list[str], links: Mapping[str, LinkInertia]
) -> tuple[pin.Model, pin.Model | None, tuple[str, ...]]:
    """Pinocchio model of ``chain`` with the mass properties ``links`` adds (to links the URDF
    gives none), other joints locked at neutral.

    Returns:
        The model, the full model (``None`` if no joint was locked) and the locked joints.
    """
    try:
        full = pin.buildModelFromUrdf(str(source.urdf_path))
    except (RuntimeError, ValueError) as error:
        raise RobotModelError(
            f"Pinocchio cannot build it: {error}", file=str(source.urdf_path)
        ) from error
    for name, link in links.items():  # onto the joint that moves the link, where it sits
        frame = full.frames[full.getFrameId(name, pin.BODY)]
        body = pin.Inertia(link.mass, link.com, link.matrix)
        full.inertias[frame.parentJoint] = full.inertias[frame.parentJoint] + frame.placement.act(
            body
        )
    locked = [name for name in list(full.names)[1:] if name not in chain]
    model = full
    if locked:
        ids = [full.getJointId(name) for name in locked]
        model = pin.buildReducedModel(full, ids, pin.neutral(full))
    if list(model.names)[1:] != chain:
        raise RobotModelError(
            f"Pinocchio's joints {list(model.names)[1:]} differ from the URDF chain {chain}",
            file=str(source.urdf_path),
        )
    for i, name in enumerate(chain, start=1):
        if model.joints[i].nv != 1:
            raise RobotModelError(
                f"joint has {model.joints[i].nv} degrees of freedom; elastic joints need one",
                file=str(source.urdf_path),
                joint=name,
            )
    return model, (full if locked else None), tuple(locked)


def _default_robot(
    source: RobotSource, tip: str | None, sidecar: object = None, file: str = "<elastic>"
) -> tuple[Robot, set[str]]:
    """The robot of ``source`` up to ``tip``, with the default elasticity and the mass
    properties of the ``links`` section of the ``sidecar`` document, if any.

    Returns:
        The robot and the names of every moving joint of its URDF (locked ones included).
    """
    tree = inspect_urdf(source.urdf_path)
    tip = tip if tip is not None else source.default_tip
    chain = tree.chain_to(tip) if tip is not None else tree.serial_chain()
    tree.check_chain(chain)
    links = {} if sidecar is None else parse_link_inertias(sidecar, tree.links, file)
    for name in links:
        if name not in tree.massless_links:
            raise ConfigError(
                f"link '{name}' has an <inertial> in the URDF; the sidecar gives only what the "
                "URDF lacks",
                file=file,
                key="links",
            )
    model, full, locked = _build_model(source, chain, links)
    check_mass(model, str(source.urdf_path))
    robot = Robot(
        name=source.name,
        model=model,
        elasticity=model_default_elasticity(model),
        urdf_path=source.urdf_path,
        tip=tip,
        locked_joints=locked,
        urdf_name=tree.name,
        package_dirs=source.package_dirs,
        _full_model=full,
    )
    return robot, {name for name, joint in tree.joints.items() if joint.moving}


def load_robot_with_defaults(source: str | Path, *, tip: str | None = None) -> Robot:
    """Load a robot with :func:`model_default_elasticity`, ignoring any sidecar, without warning.

    This is what ``vdcpin init-elastic`` writes out, so it works even where a sidecar exists and
    is broken.

    Args:
        source: A robot name or a path to a ``.urdf`` file, as for :func:`load_robot`.
        tip: End link of the chain, as for :func:`load_robot`.

    Returns:
        The robot, with Pinocchio's default gravity.
    """
    robot, _ = _default_robot(resolve_source(source), tip)
    return robot


def load_robot(
    source: str | Path,
    *,
    elastic: str | Path | Mapping | None = None,
    tip: str | None = None,
    gravity: np.ndarray | list[float] | None = None,
) -> Robot:
    """Load a serial robot and its joint elasticity.

    Args:
        source: A bundled robot name (``"paper_2dof"``), an example-robot-data name (``"ur5"``,
            ``"panda"``, ...), or a path to a ``.urdf`` file.
        elastic: The sidecar: a path, or its content as a mapping. By default
            ``<urdf stem>.elastic.yaml`` beside the URDF, then, for a robot given by name,
            ``robots/<name>.elastic.yaml``; without one, :func:`model_default_elasticity` with a
            warning.
        tip: End link of the chain to control. Needed when the tree branches; joints off the
            base-to-tip chain are locked at their neutral value.
        gravity: Gravity vector in the world frame, m/s². Overrides the sidecar's ``gravity``;
            Pinocchio's default ``[0, 0, -9.81]`` otherwise.

    Returns:
        The robot.
    """
    robot_source = resolve_source(source)
    sidecar, file, found = elastic, "<elastic>", isinstance(elastic, Mapping)
    if not found:
        path = Path(elastic) if elastic is not None else _find_sidecar(robot_source)
        found = path is not None
        sidecar = read_yaml(path, "sidecar") if found else None  # an empty file reads as None
        file = str(path)
    robot, known = _default_robot(robot_source, tip, sidecar, file)
    sidecar_gravity = None
    if not found:
        elasticity = robot.elasticity
        tip_option = f" --tip {robot.tip}" if robot.tip != robot_source.default_tip else ""
        warnings.warn(
            f"{robot_source.name}: no elasticity sidecar found; using vdcpin's defaults "
            f"(write one with `vdcpin init-elastic {source}{tip_option}`)",
            DefaultElasticityWarning,
            stacklevel=2,
        )
    else:
        elasticity, sidecar_gravity = parse_elasticity(
            sidecar, robot.joint_names, known, file, robot.file_names
        )
    chosen = gravity if gravity is not None else sidecar_gravity
    if chosen is not None:
        robot.model.gravity = pin.Motion(_gravity_vector(chosen), np.zeros(3))
        if not found:  # the default springs hold the robot up under this gravity
            elasticity = model_default_elasticity(robot.model)
    return replace(robot, elasticity=elasticity)


def _gravity_vector(value: object) -> np.ndarray:
    """``value`` as a gravity vector in m/s², or a :class:`ConfigError` on the key ``gravity``."""
    error = ConfigError(f"must be three finite numbers (m/s²), got {shown(value)}", key="gravity")
    try:
        vector = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error from None
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise error
    return vector
