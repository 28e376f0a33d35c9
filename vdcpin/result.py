"""The record of one closed-loop run: every logged signal as an array, saved as one ``.npz``."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .exceptions import ConfigError


@dataclass
class Result:
    """Logged signals of a run, one row per control tick (units: s, rad, rad/s, N·m).

    Attributes:
        signals: Name to array, first axis the tick: ``t``, ``q`` (nq), ``q_d``, ``e``
            (:math:`q_d - q` in joint coordinates), ``v``, ``phi``, ``dphi``, ``tau``, ``u``;
            with an observer ``q_hat``, ``v_hat``, ``tau_hat``, ``dtau_hat``, ``e_hat`` (the
            link-position estimation error); with a VDC controller ``theta_hat`` (n, 10),
            ``p_link`` and ``p_joint`` (net virtual power flows of each link and joint
            subsystem, W).
        info: Settings and outcome: controller name, robot, rates, ``diverged`` and, if so,
            ``diverged_at`` (s) and ``divergence`` (the message).
    """

    signals: dict[str, np.ndarray]
    info: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        """The signal ``name``."""
        return self.signals[name]

    @property
    def diverged(self) -> bool:
        """Whether the run stopped on a :class:`vdcpin.SimulationDiverged`."""
        return bool(self.info.get("diverged", False))

    def save(self, path: str | Path) -> Path:
        """Write every signal and the info (as JSON) to one ``.npz`` file; returns its path."""
        path = Path(path)
        arrays = {f"signal.{name}": value for name, value in self.signals.items()}
        np.savez_compressed(path, __info__=np.array(json.dumps(self.info)), **arrays)
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """Read a file written by :meth:`save`."""
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                info = json.loads(str(data["__info__"]))
                signals = {
                    key.removeprefix("signal."): data[key]
                    for key in data.files
                    if key.startswith("signal.")
                }
        except (OSError, KeyError, ValueError) as error:
            raise ConfigError(f"not a vdcpin result file: {error}", file=str(path)) from error
        return cls(signals, info)
