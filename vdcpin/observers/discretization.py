r"""The observer's discrete-time model: a two-stage Runge-Kutta-Nyström step and its Jacobians.

Both models are second-order systems: positions :math:`p` (state blocks 0, 2) with
:math:`\dot p = w` (blocks 1, 3) and :math:`\dot w = g(p, w, u)`. Over one control period
:math:`\Delta t`, split into ``substeps`` steps of length :math:`h` with :math:`u` held, each
step is Nyström's third-order method:

.. math::

    g_1 &= g(p, w), \quad p_2 = p + \tfrac23 h w + \tfrac29 h^2 g_1, \quad
        w_2 = w + \tfrac23 h g_1, \quad g_2 = g(p_2, w_2) \\
    p_+ &= p + h w + \tfrac{h^2}{4}(g_1 + g_2), \quad w_+ = w + \tfrac h4 (g_1 + 3 g_2)

Its Jacobians :math:`F = \partial\Phi/\partial x`, :math:`G = \partial\Phi/\partial u` follow
the two stages by the chain rule (:mod:`vdcpin.observers.kernels`), so they are those of the
discrete model itself, exactly.

Why this method: the exact Jacobian of a stage costs one ``computeABADerivatives`` (about 2x
``aba``), so a filter update affords two (RK4 needs four per step). The stage at the state is
also the estimate's acceleration and is computed once after each correction. Among two-stage
methods, Nyström's exploits :math:`\dot p = w`: it is third order for :math:`\ddot p = g(p)`
(second order with the velocity-dependent terms, friction, damping and Coriolis, which are slow)
where the explicit midpoint rule is second order. On the paper's closed loop the stiff spring
mode (:math:`\omega \Delta t \approx 0.2`) makes that the difference between an indirect
estimate within 3e-6 rad of the truth and one 1.5e-4 rad off (RK4: 3e-7 rad).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from . import kernels
from .models import FlexibleJointModel


class NystromModel:
    """The discrete model of an observer over its work arrays (allocated once).

    The state, the covariance and everything a step needs live in the kernels' work arrays
    (``vec``, ``mat``, ``qs``); Pinocchio's ABA derivatives at the state and at the stage point
    are computed into two ``Data`` whose arrays the kernels read in place.

    Args:
        model: Continuous-time model.
        dt: Control period, s.
        substeps: Nyström steps per period.
    """

    def __init__(self, model: FlexibleJointModel, dt: float, substeps: int = 1) -> None:
        self.model = model
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.h = self.dt / self.substeps
        nv, k = model.nv, kernels
        self.vec, self.mat, self.qs = model.work_arrays()
        self.x = self.vec[k.X : k.X + 4].reshape(-1)  # views of the work arrays
        self.P = self.mat[k.P_ * nv : (k.P_ + 4) * nv, : 4 * nv]
        self.link = self.vec[k.LINK : k.LINK + 4]  # theta, v, tau, dtau at the state
        # ABA's inputs (q, v, tau - D v) at the state and at the stage point
        self.inputs = [
            (self.qs[0], self.vec[k.LINK + 1], self.vec[k.TJ]),
            (self.qs[1], self.vec[k.LINK2 + 1], self.vec[k.TJ2]),
        ]
        self.data = [model.model.createData() for _ in range(2)]
        outputs = [self.aba(i) for i in range(2)]
        # Pinocchio returns views of its Data's arrays, which stay in place: later calls
        # update them, and the kernels read them there
        self.acceleration = self.data[0].ddq  # ABA at the state: the estimate's
        self._stage_acceleration = self.data[1].ddq
        self.outputs = (*outputs[0], self._stage_acceleration, *outputs[1])
        self.vec[k.STEP, 0] = self.h
        # everything by address for kernels.fast_stage and fast_update, if all arrays are
        # C-ordered (else None): self and self.data keep them alive and in place
        layout = model.layout
        arrays = (*outputs[0], self.acceleration, *outputs[1], self._stage_acceleration)
        usable = layout.dtype == np.int64 and layout.flags.c_contiguous
        for a in (self.vec, self.mat, self.qs, *arrays):
            usable = usable and a.dtype == np.float64 and a.flags.c_contiguous
        own = (self.vec, self.mat, self.qs, layout)
        self.refs = (
            np.array(
                [model.kind, 0, nv, model.model.nq, self.mat.shape[1]]
                + [a.ctypes.data for a in (*own, *arrays)],
                dtype=np.int64,
            )
            if usable
            else None
        )

    def aba(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``computeABADerivatives`` at the state (0) or at the stage point (1), from the inputs
        the kernels last wrote there."""
        return pin.computeABADerivatives(self.model.model, self.data[i], *self.inputs[i])

    def set_state(self, x: np.ndarray) -> None:
        """Set the state and linearise there."""
        self.x[:] = x
        self.linearize()

    def linearize(self) -> None:
        """ABA and its derivatives at the current state (after it changed)."""
        kernels.aba_inputs(
            self.model.kind, self.vec[kernels.X : kernels.X + 4], self.vec, self.model.layout,
            self.link, self.qs[0], self.vec[kernels.TJ],
        )  # fmt: skip
        self.aba(0)

    def stage(self, u: np.ndarray, substep: int) -> None:
        """The stage point of step ``substep`` and the ABA derivatives there."""
        if substep:
            self.aba(0)
        kernels.stage(
            self.model.kind, self.h, u, self.acceleration, self.vec, self.qs, self.model.layout
        )
        self.aba(1)

    def advance(self, u: np.ndarray, substep: int) -> None:
        """Step ``substep`` of state and covariance, :math:`P \\leftarrow F P F^T`, after
        :meth:`stage`."""
        kernels.advance(
            self.model.kind, self.h, substep == 0, u, self.vec, self.mat, self.qs,
            self.model.layout, *self.outputs,
        )  # fmt: skip

    def input_jacobian(self) -> np.ndarray:
        """:math:`G = \\partial\\Phi/\\partial u` of the period, after its last step."""
        nv = self.model.nv
        return self.mat[kernels.GA * nv : (kernels.GA + 4) * nv, :nv]

    def map(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One control period from ``x`` as dense arrays, for analysis and tests.

        Overwrites the state and covariance of the work arrays.

        Returns:
            ``(x_next, F, G)``: the state at the end of the period and the Jacobians of the
            map with respect to ``x`` and ``u`` (N·m).
        """
        u = np.asarray(u, dtype=float)
        self.set_state(np.asarray(x, dtype=float))
        n = self.model.size
        F, work = np.eye(n), np.empty((n, n))
        for substep in range(self.substeps):
            self.stage(u, substep)
            self.advance(u, substep)
            kernels.left_multiply(self.vec, self.mat, F, work)  # F <- F_step F
            F[:] = work
        return self.x.copy(), F, self.input_jacobian().copy()
