r"""Joint kinematics of a chain of one-degree-of-freedom joints, from a Pinocchio model.

Link ``k`` (``k = 0 .. n-1``) is the body of Pinocchio joint ``k + 1``; its frame is the joint
frame. Per link, vdcpin stores the joint's motion subspace :math:`S_k` (6, constant in the joint
frame for the joints accepted here; it replaces the paper's :math:`Z = [0\,0\,0\,0\,0\,1]^T` of
eq. (11), so any axis and prismatic joints work) and, per tick, the motion transform from the
parent link frame to the link frame

.. math::

    {}^{k}X_{p} = \begin{bmatrix} R^T & -R^T [p]_\times \\ 0 & R^T \end{bmatrix},
    \qquad (R, p) = {}^{p}M_{k} = \text{jointPlacement}_k \cdot M_J(q_k),

i.e. ``data.liMi[k + 1].toActionMatrixInverse()``. Twists map as :math:`V_k = {}^kX_p V_p`
(the paper's :math:`{}^{T}U_{B}^T`, eq. 2) and wrenches back as :math:`F_p = {}^kX_p^T F_k`
(its :math:`U`, eq. 3), i.e. ``data.liMi[k + 1].act(force)``.

The joint transform :math:`M_J` is computed here for all links at once, with Pinocchio's own
formulas: a rotation :math:`c\,1 + s [a]_\times + (1 - c)\, a a^T` with
:math:`(c, s) = (\cos q, \sin q)`, or ``(q[0], q[1])`` unnormalised as Pinocchio does for
continuous joints; a translation :math:`q\, a` for prismatic joints.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import RobotModelError
from .spatial import skew

#: Pinocchio joint types accepted, by ``JointModel.shortname()``.
REVOLUTE_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
CONTINUOUS_JOINTS = (
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
)
PRISMATIC_JOINTS = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


class ChainKinematics:
    r"""Per-link joint data of a Pinocchio model and the transforms between link frames.

    Args:
        model: Pinocchio model whose joints are all revolute, continuous or prismatic (one
            degree of freedom each). Serial chains and trees both work: each link has one
            parent (``-1`` for the fixed base).

    Attributes:
        n: Number of links (joints).
        nq: Size of the configuration.
        nv: Size of the velocity.
        names: Joint names, base first.
        parents: Index of each link's parent link, ``-1`` for the base; shape ``(n,)``.
        idx_q: Index of each joint's first configuration entry; shape ``(n,)``.
        idx_v: Index of each joint's velocity entry; shape ``(n,)``.
        continuous: Whether the joint is continuous (``q`` holds ``cos, sin``); shape ``(n,)``.
        prismatic: Whether the joint is prismatic; shape ``(n,)``.
        axis: Unit joint axis in the link frame; shape ``(n, 3)``.
        S: Motion subspace ``[lin; ang]``; shape ``(n, 6)``.
        placement_rotation: Rotation of ``model.jointPlacements``; shape ``(n, 3, 3)``.
        placement_translation: Translation of ``model.jointPlacements``, m; shape ``(n, 3)``.
        rotation: Rotation of ``liMi`` (link frame in parent frame) at the last
            :meth:`update`; shape ``(n, 3, 3)``.
        translation: Translation of ``liMi``, m; shape ``(n, 3)``.
        X: Motion transforms parent to link, ``liMi.toActionMatrixInverse()``;
            shape ``(n, 6, 6)``.
    """

    def __init__(self, model: pin.Model) -> None:
        n = model.njoints - 1
        if n < 1:
            raise RobotModelError("the model has no joint")
        if model.nv != n:
            raise RobotModelError(
                f"every joint must have one degree of freedom; the model has {n} joints and "
                f"nv = {model.nv}"
            )
        self.n = n
        self.nq = model.nq
        self.nv = model.nv
        self.names = list(model.names)[1:]
        self.parents = np.array([model.parents[j] - 1 for j in range(1, n + 1)], dtype=int)
        self.idx_q = np.array([model.joints[j].idx_q for j in range(1, n + 1)], dtype=int)
        self.idx_v = np.array([model.joints[j].idx_v for j in range(1, n + 1)], dtype=int)
        self.continuous = np.zeros(n, dtype=bool)
        self.prismatic = np.zeros(n, dtype=bool)
        self.axis = np.zeros((n, 3))
        self.S = np.zeros((n, 6))
        self.placement_rotation = np.zeros((n, 3, 3))
        self.placement_translation = np.zeros((n, 3))
        q0 = pin.neutral(model)
        for k in range(n):
            joint = model.joints[k + 1]
            kind = joint.shortname()
            if kind not in REVOLUTE_JOINTS + CONTINUOUS_JOINTS + PRISMATIC_JOINTS:
                raise RobotModelError(
                    f"joint type {kind} is not supported (revolute, continuous or prismatic "
                    "joints only)",
                    joint=self.names[k],
                )
            data = joint.createData()
            joint.calc(data, q0)
            S = np.asarray(data.S, dtype=float).reshape(6)
            self.S[k] = S
            self.prismatic[k] = kind in PRISMATIC_JOINTS
            self.continuous[k] = kind in CONTINUOUS_JOINTS
            axis = S[:3] if self.prismatic[k] else S[3:]
            norm = np.linalg.norm(axis)
            if not np.isclose(norm, 1.0) or (
                np.linalg.norm(S[3:] if self.prismatic[k] else S[:3]) > 1e-12
            ):
                raise RobotModelError(f"unexpected motion subspace {S}", joint=self.names[k])
            self.axis[k] = axis
            if self.parents[k] >= k:
                raise RobotModelError("parents must come before children", joint=self.names[k])
            placement = model.jointPlacements[k + 1]
            self.placement_rotation[k] = placement.rotation
            self.placement_translation[k] = placement.translation
        self._axis_skew = skew(self.axis)
        self._axis_outer = np.einsum("ki,kj->kij", self.axis, self.axis)
        self._revolute = ~self.prismatic & ~self.continuous
        self._eye = np.eye(3)
        self.rotation = np.zeros((n, 3, 3))
        self.translation = np.zeros((n, 3))
        self.X = np.zeros((n, 6, 6))

    def update(self, q: np.ndarray) -> np.ndarray:
        """Compute the link-to-parent placements and the motion transforms at ``q``.

        Args:
            q: Configuration, shape ``(nq,)``.

        Returns:
            :attr:`X`, filled in place.
        """
        c = np.ones(self.n)
        s = np.zeros(self.n)
        x = np.zeros(self.n)
        qa = q[self.idx_q]
        c[self._revolute] = np.cos(qa[self._revolute])
        s[self._revolute] = np.sin(qa[self._revolute])
        c[self.continuous] = qa[self.continuous]
        s[self.continuous] = q[self.idx_q[self.continuous] + 1]
        x[self.prismatic] = qa[self.prismatic]
        joint_rotation = (
            c[:, None, None] * self._eye
            + s[:, None, None] * self._axis_skew
            + (1.0 - c)[:, None, None] * self._axis_outer
        )
        np.matmul(self.placement_rotation, joint_rotation, out=self.rotation)
        self.translation[...] = self.placement_translation + np.einsum(
            "kij,kj->ki", self.placement_rotation, x[:, None] * self.axis
        )
        Rt = np.swapaxes(self.rotation, 1, 2)
        self.X[:, :3, :3] = Rt
        self.X[:, 3:, 3:] = Rt
        self.X[:, :3, 3:] = -Rt @ skew(self.translation)
        self.X[:, 3:, :3] = 0.0
        return self.X
