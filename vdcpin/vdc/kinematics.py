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

The joint transform :math:`M_J` is computed by :func:`vdcpin.vdc.kernels.joint_transforms`
(the same code the link recursion runs per link), with Pinocchio's own formulas: a rotation
:math:`c\,1 + s [a]_\times + (1 - c)\, a a^T` with :math:`(c, s) = (\cos q, \sin q)`, or
``(q[0], q[1])`` unnormalised as Pinocchio does for continuous joints; a translation
:math:`q\, a` for prismatic joints. No Pinocchio call is made per tick: the fixed placements
``model.jointPlacements`` are copied once.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import RobotModelError
from . import kernels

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
        X: Motion transforms parent to link, ``liMi.toActionMatrixInverse()``, at the last
            :meth:`update`; shape ``(n, 6, 6)``. Formed on access from :attr:`rotation` and
            :attr:`translation` (the kernels apply it without forming it); a new array.
        table: Per link: parent row for the kernels (``n`` for the base), ``idx_q``, joint
            kind; shape ``(n, 3)`` (see :mod:`vdcpin.vdc.kernels`).
        buffer: Per link: ``S``, the fixed placement and the per-tick placement (of which the
            attributes above are views); shape ``(n, KIN_WIDTH)``.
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
        self._buffer = np.zeros((n, kernels.KIN_WIDTH))
        self._table = np.zeros((n, 3), dtype=np.int64)
        self.S = self.buffer[:, kernels.KIN_S : kernels.KIN_S + 6]
        self.placement_rotation = self._block(kernels.KIN_R0, (3, 3))
        self.placement_translation = self.buffer[:, kernels.KIN_P0 : kernels.KIN_P0 + 3]
        self.rotation = self._block(kernels.KIN_R, (3, 3))
        self.translation = self.buffer[:, kernels.KIN_P : kernels.KIN_P + 3]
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
            code = kernels.REVOLUTE
            if self.prismatic[k]:
                code = kernels.PRISMATIC
            elif self.continuous[k]:
                code = kernels.CONTINUOUS
            self.table[k] = (self.parents[k] if self.parents[k] >= 0 else n, self.idx_q[k], code)

    @property
    def buffer(self) -> np.ndarray:
        """Per-link data of the kernels, shape ``(n, KIN_WIDTH)`` (read-only attribute: the
        kernels may hold its address; write into it)."""
        return self._buffer

    @property
    def table(self) -> np.ndarray:
        """Parent row, first configuration index and kind of each joint, int64 ``(n, 3)``
        (read-only attribute, as :attr:`buffer`)."""
        return self._table

    def _block(self, column: int, shape: tuple[int, int]) -> np.ndarray:
        """View of ``buffer[:, column:]`` as one matrix per link (row-major)."""
        size = shape[0] * shape[1]
        return self.buffer[:, column : column + size].reshape((self.n, *shape))

    @property
    def X(self) -> np.ndarray:
        r""":math:`{}^kX_p = [[R^T, -R^T [p]_\times], [0, R^T]]` per link, shape ``(n, 6, 6)``."""
        Rt = self.rotation.transpose(0, 2, 1)
        p = self.translation
        skew = np.zeros((self.n, 3, 3))
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -p[:, 2], p[:, 1], -p[:, 0]
        skew -= skew.transpose(0, 2, 1)
        X = np.zeros((self.n, 6, 6))
        X[:, :3, :3] = Rt
        X[:, 3:, 3:] = Rt
        X[:, :3, 3:] = -Rt @ skew
        return X

    def update(self, q: np.ndarray) -> np.ndarray:
        """Compute the link-to-parent placements at ``q``.

        Args:
            q: Configuration, shape ``(nq,)``.

        Returns:
            :attr:`X` at ``q``.
        """
        kernels.joint_transforms(self.table, self.buffer, np.asarray(q, dtype=float))
        return self.X
