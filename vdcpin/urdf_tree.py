"""Inspection of a URDF's kinematic tree with yourdfpy, before Pinocchio builds it.

Pinocchio accepts trees, floating and planar joints and mimic joints silently; vdcpin needs a
serial chain of one-degree-of-freedom joints, so the tree is checked here first and every
problem is reported with the file and the joint it concerns.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import yourdfpy

from .exceptions import RobotModelError
from .inertia import inertia_problem

#: URDF joint types that vdcpin turns into elastic joints.
SUPPORTED_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint as written in the file."""

    name: str
    type: str
    parent: str
    child: str
    mimic: str | None

    @property
    def moving(self) -> bool:
        """Whether the joint has a degree of freedom (anything but ``fixed``)."""
        return self.type != "fixed"


@dataclass(frozen=True)
class UrdfTree:
    """The kinematic tree of a URDF: links, joints and who is attached to whom.

    Attributes:
        path: The URDF file.
        base_link: The root link.
        joints: Every joint by name.
        child_joints: For each link, the joints that hang from it.
        parent_joint: For each link but the root, the joint above it.
        massless_links: The links without an ``<inertial>`` element or with zero mass.
        name: The URDF's ``<robot name>``.
    """

    path: Path
    base_link: str
    joints: dict[str, UrdfJoint]
    child_joints: dict[str, list[str]]
    parent_joint: dict[str, str]
    massless_links: frozenset[str] = frozenset()
    name: str = ""

    @property
    def links(self) -> list[str]:
        """Every link name, the root first."""
        return [self.base_link, *self.parent_joint]

    def _next_moving(self, link: str) -> list[str]:
        """Moving joints reached first from ``link`` through fixed joints only."""
        found: list[str] = []
        stack = list(self.child_joints.get(link, []))
        while stack:
            joint = self.joints[stack.pop()]
            if joint.moving:
                found.append(joint.name)
            else:
                stack.extend(self.child_joints.get(joint.child, []))
        return found

    def is_serial(self) -> bool:
        """Whether the moving joints form a single chain (fixed side branches allowed)."""
        starts = [self.base_link] + [j.child for j in self.joints.values() if j.moving]
        return all(len(self._next_moving(link)) <= 1 for link in starts)

    def chain_to(self, tip: str) -> list[str]:
        """Names of the moving joints from the root to ``tip``, root first."""
        if tip not in self.parent_joint and tip != self.base_link:
            raise RobotModelError(
                f"tip link '{tip}' is not in the URDF; candidate tips: "
                + ", ".join(self.candidate_tips()),
                file=str(self.path),
            )
        chain = []
        link = tip
        while link in self.parent_joint:
            joint = self.joints[self.parent_joint[link]]
            if joint.moving:
                chain.append(joint.name)
            link = joint.parent
        return chain[::-1]

    def candidate_tips(self) -> list[str]:
        """Leaf links that end a chain with at least one moving joint."""
        leaves = [link for link in self.parent_joint if not self.child_joints.get(link)]
        return sorted(link for link in leaves if self.chain_to(link))

    def serial_chain(self) -> list[str]:
        """Moving joints of a serial tree, root first; an error listing the tips if it branches."""
        if not self.is_serial():
            raise RobotModelError(
                "the kinematic tree branches, so vdcpin needs the end link of the chain to "
                "control: pass tip=LINK (--tip LINK); candidate tips: "
                + ", ".join(self.candidate_tips()),
                file=str(self.path),
            )
        moving = [name for name, joint in self.joints.items() if joint.moving]
        if not moving:
            return []
        deepest = max(self.candidate_tips(), key=lambda link: len(self.chain_to(link)))
        return self.chain_to(deepest)

    def check_chain(self, chain: list[str]) -> None:
        """Raise if a joint of ``chain`` cannot be an elastic joint."""
        if not chain:
            raise RobotModelError("the chain to control has no moving joint", file=str(self.path))
        for name in chain:
            joint = self.joints[name]
            if joint.type not in SUPPORTED_TYPES:
                raise RobotModelError(
                    f"joint type '{joint.type}' is not supported on the controlled chain "
                    f"(supported: {', '.join(SUPPORTED_TYPES)})",
                    file=str(self.path),
                    joint=name,
                )
            if joint.mimic is not None:
                raise RobotModelError(
                    f"mimic joint (follows '{joint.mimic}') on the controlled chain: a mimic "
                    "joint has no motor of its own; choose a tip before it",
                    file=str(self.path),
                    joint=name,
                )


def inspect_urdf(path: Path) -> UrdfTree:
    """Read a URDF's tree with yourdfpy.

    Args:
        path: The URDF file.

    Returns:
        The tree; a :class:`RobotModelError` naming the file if it does not parse, is not a
        tree, or has a joint without an axis or a link whose inertia no body has (naming the
        joint and the link).
    """
    try:  # yourdfpy would silently "recover" a malformed file, dropping what it cannot read
        root_element = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as error:
        raise RobotModelError(f"not well-formed XML: {error}", file=str(path)) from error
    except OSError as error:
        raise RobotModelError(f"cannot read URDF: {error.strerror}", file=str(path)) from error
    if root_element.tag != "robot":
        raise RobotModelError(
            f"the root element is <{root_element.tag}>, a URDF's is <robot>", file=str(path)
        )
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as error:  # yourdfpy raises lxml, ValueError, KeyError, ...
        raise RobotModelError(f"cannot parse URDF: {error}", file=str(path)) from error
    robot = urdf.robot
    for kind, names in (
        ("link", [x.name for x in robot.links]),
        ("joint", [x.name for x in robot.joints]),
    ):
        repeated = sorted(name for name, count in Counter(names).items() if count > 1)
        if repeated:
            raise RobotModelError(
                f"{kind} names must be unique; repeated: {', '.join(repeated)}", file=str(path)
            )
    for j in robot.joints:
        if j.type in ("revolute", "prismatic") and j.limit is None:
            raise RobotModelError(
                f"a {j.type} joint needs a <limit> element (effort, velocity, lower, upper)",
                file=str(path),
                joint=j.name,
            )
    joints = {
        j.name: UrdfJoint(j.name, j.type, j.parent, j.child, j.mimic.joint if j.mimic else None)
        for j in robot.joints
    }
    link_names = {link.name for link in robot.links}
    child_joints: dict[str, list[str]] = {}
    parent_joint: dict[str, str] = {}
    for joint in joints.values():
        for link in (joint.parent, joint.child):
            if link not in link_names:
                raise RobotModelError(
                    f"refers to link '{link}', which is not defined",
                    file=str(path),
                    joint=joint.name,
                )
        if joint.child in parent_joint:
            raise RobotModelError(
                f"link '{joint.child}' has two parent joints: the URDF is not a tree",
                file=str(path),
                joint=joint.name,
            )
        parent_joint[joint.child] = joint.name
        child_joints.setdefault(joint.parent, []).append(joint.name)
    roots = sorted(link_names - set(parent_joint))
    if len(roots) != 1:
        raise RobotModelError(
            f"a URDF needs exactly one root link, found {len(roots)}"
            + (f": {', '.join(roots)}" if roots else ""),
            file=str(path),
        )
    ordered = {}
    stack = [roots[0]]
    while stack:  # depth-first order from the root, so that `links` lists parents first
        link = stack.pop()
        for name in reversed(child_joints.get(link, [])):
            ordered[joints[name].child] = name
            stack.append(joints[name].child)
    detached = sorted(set(parent_joint) - set(ordered))
    if detached:
        raise RobotModelError(
            f"links {', '.join(detached)} are not attached to the root link '{roots[0]}': "
            "their joints form a loop",
            file=str(path),
        )
    _check_bodies(robot, ordered, path)
    massless = frozenset(
        link.name for link in robot.links if link.inertial is None or not link.inertial.mass
    )
    return UrdfTree(Path(path), roots[0], joints, child_joints, ordered, massless, robot.name)


def _check_bodies(robot: yourdfpy.Robot, parent_joint: dict[str, str], path: Path) -> None:
    """Raise, naming the joint and the link, at a moving joint whose axis has no direction or
    a link whose ``<inertial>`` is no body's (:func:`vdcpin.inertia.inertia_problem`), before
    Pinocchio would take them in silently or blame the joints they reach."""
    for j in robot.joints:
        axis = np.asarray(j.axis, dtype=float)
        if j.type != "fixed" and not (np.all(np.isfinite(axis)) and np.any(axis != 0.0)):
            raise RobotModelError(
                f"its <axis> has no direction ({' '.join(f'{x:g}' for x in axis)}): give the "
                "direction it turns or slides along",
                file=str(path),
                joint=j.name,
            )
    for link in robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        mass = float(inertial.mass) if inertial.mass is not None else 0.0
        matrix = np.zeros((3, 3)) if inertial.inertia is None else inertial.inertia
        problem = inertia_problem(mass, np.asarray(matrix, dtype=float))
        if problem is not None:
            joint = parent_joint.get(link.name)
            raise RobotModelError(
                f"{'its child ' if joint else ''}link '{link.name}': <inertial> {problem}",
                file=str(path),
                joint=joint,
            )
