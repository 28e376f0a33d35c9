"""Sensors in the plant's measurement path: motor encoders and, for comparison, link sensors.

The paper's point is that the motor side alone (:math:`\\phi`, :math:`\\dot\\phi`) suffices; the
link-side channels exist so that a full-state baseline can be run, and so that a test can fill
them with NaN and show that the observer-based loop never reads them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .exceptions import ConfigError
from .plant import FlexibleJointPlant


@dataclass(frozen=True)
class Measurement:
    """What the sensors report at one instant.

    Attributes:
        phi: Motor position after the gear, rad (m).
        dphi: Motor velocity after the gear, rad/s (m/s).
        q: Link configuration (link encoders), size ``nq``; NaN where there are none.
        v: Link velocity, rad/s; NaN where not measured.
        tau: Spring torque (joint torque sensors), N·m; NaN where not measured.
        dtau: Its rate, N·m/s; NaN where not measured.
    """

    phi: np.ndarray
    dphi: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    dtau: np.ndarray

    @property
    def y(self) -> np.ndarray:
        """The motor-side measurement vector :math:`y = [\\phi; \\dot\\phi]` (paper eq. 29)."""
        return np.concatenate([self.phi, self.dphi])


#: The motor encoders ``vdcpin compare`` and the studies read by default (:class:`Sensors` alone
#: is ideal): 18 bits per turn after the gear, a quantisation step of 2π / 2¹⁸ = 2.4×10⁻⁵ rad,
#: as the absolute joint encoders of industrial and collaborative arms give, rad.
ENCODER_RESOLUTION = 2.0 * math.pi / 2**18
#: The noise of the motor velocity they give, rad/s: a 1 kHz difference of two positions
#: quantised independently, σ = Δ / (√6 · 1 ms) = 9.8×10⁻³ rad/s, rounded.
VELOCITY_NOISE = 1e-2


class Sensors:
    """Motor encoders with optional Gaussian noise and quantisation; optional link sensors.

    Noise and quantisation are off by default (ideal sensors).

    Args:
        phi_noise: Standard deviation of the noise on :math:`\\phi`, rad (scalar or per joint).
        dphi_noise: Standard deviation of the noise on :math:`\\dot\\phi`, rad/s.
        phi_resolution: Encoder quantisation step of :math:`\\phi`, rad; 0 for none.
        link_sensors: Whether the link-side channels report the true state (otherwise NaN,
            read-only arrays shared by every measurement).
        seed: Seed of the noise generator.
        faults: Faults of the motor encoders (:mod:`vdcpin.faults`: dropout, delay, a stuck
            encoder), applied in order after noise and quantisation.

    The settings are read at construction: build new sensors to change them.
    """

    def __init__(
        self,
        *,
        phi_noise: float | np.ndarray = 0.0,
        dphi_noise: float | np.ndarray = 0.0,
        phi_resolution: float = 0.0,
        link_sensors: bool = False,
        seed: int | None = 0,
        faults: tuple = (),
    ) -> None:
        for name, value in (("phi_noise", phi_noise), ("dphi_noise", dphi_noise)):
            if np.any(np.asarray(value) < 0.0) or not np.all(np.isfinite(value)):
                raise ConfigError(f"must be finite and >= 0, got {value}", key=name)
        if not phi_resolution >= 0.0:
            raise ConfigError(f"must be >= 0, got {phi_resolution}", key="phi_resolution")
        self.phi_noise = np.asarray(phi_noise, dtype=float)
        self.dphi_noise = np.asarray(dphi_noise, dtype=float)
        self.phi_resolution = float(phi_resolution)
        self.link_sensors = bool(link_sensors)
        self.seed = seed
        self.faults = tuple(faults)
        self.rng = np.random.default_rng(seed)
        # decided once: measure() runs every control tick
        self._noisy_phi = bool(self.phi_noise.any())
        self._noisy_dphi = bool(self.dphi_noise.any())
        self._blank: tuple[np.ndarray, np.ndarray] | None = None  # NaN channels (nq,), (nv,)

    def reset(self) -> None:
        """Restart the noise sequence from the seed, and every fault."""
        self.rng = np.random.default_rng(self.seed)
        for fault in self.faults:
            fault.reset()

    def with_link_sensors(self) -> Sensors:
        """The same motor encoders (noise, quantisation, faults) with true link channels."""
        return Sensors(
            phi_noise=self.phi_noise,
            dphi_noise=self.dphi_noise,
            phi_resolution=self.phi_resolution,
            link_sensors=True,
            seed=self.seed,
            faults=self.faults,
        )

    def measure(self, plant: FlexibleJointPlant) -> Measurement:
        """Read the plant's sensors."""
        phi, dphi = plant.phi, plant.dphi
        phi, dphi = self._spoil(phi, dphi)
        if self.faults:
            motors = np.array([phi, dphi])
            for fault in self.faults:
                fault.spoil(plant.t, motors)
            phi, dphi = motors
        if self.link_sensors:
            K = plant.robot.stiffness
            q, v, tau = plant.q, plant.v, plant.tau
            dtau = K * (plant.dphi - v)
            return Measurement(phi, dphi, q, v, tau, dtau)
        q, nan = self._nan_channels(plant.model.nq, plant.model.nv)
        return Measurement(phi, dphi, q, nan, nan, nan)

    def read_motors(self, plant: FlexibleJointPlant, y: np.ndarray) -> np.ndarray:
        """The motor encoders only, :math:`y = [\\phi; \\dot\\phi]` (eq. 29), written into ``y``
        (size ``2 nv``, returned): what an observer takes, the same readings as
        :meth:`measure` gives, without building a :class:`Measurement`."""
        motors = y.reshape(2, -1)
        plant.copy_motors(motors)
        if self._noisy_phi or self._noisy_dphi or self.phi_resolution > 0.0:
            motors[0], motors[1] = self._spoil(motors[0], motors[1])
        for fault in self.faults:
            fault.spoil(plant.t, motors)
        return y

    def _spoil(self, phi: np.ndarray, dphi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Noise, then quantisation, on true motor readings."""
        if self._noisy_phi:
            phi = phi + self.phi_noise * self.rng.standard_normal(phi.size)
        if self._noisy_dphi:
            dphi = dphi + self.dphi_noise * self.rng.standard_normal(dphi.size)
        if self.phi_resolution > 0.0:
            phi = np.round(phi / self.phi_resolution) * self.phi_resolution
        return phi, dphi

    def _nan_channels(self, nq: int, nv: int) -> tuple[np.ndarray, np.ndarray]:
        """Read-only NaN arrays of sizes ``nq`` and ``nv``, made once: the absent channels."""
        if self._blank is None or (self._blank[0].size, self._blank[1].size) != (nq, nv):
            self._blank = (np.full(nq, np.nan), np.full(nv, np.nan))
            for channel in self._blank:
                channel.flags.writeable = False  # shared by every measurement
        return self._blank
