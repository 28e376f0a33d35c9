"""The record of one closed-loop run: every logged signal as an array, saved as one ``.npz``."""

from __future__ import annotations

import json
import shutil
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

    @classmethod
    def load_stream(cls, directory: str | Path) -> Result:
        """Open a run streamed to ``directory`` (:class:`ResultWriter`): each signal a
        memory-mapped ``<name>.npy``, read from disk as it is used."""
        directory = Path(directory)
        try:
            info = json.loads((directory / "info.json").read_text())
            signals = {
                path.stem: np.load(path, mmap_mode="r") for path in sorted(directory.glob("*.npy"))
            }
        except (OSError, ValueError) as error:
            raise ConfigError(
                f"not a streamed vdcpin result: {error}", file=str(directory)
            ) from error
        return cls(signals, info)


class ResultWriter:
    """Writes a run's signals to a directory as the run goes, a block of ticks at a time: one
    ``<name>.npy`` per signal and ``info.json`` (what :meth:`Result.load_stream` opens).

    The blocks go to raw files first; :meth:`close` writes each ``.npy`` header, now that the
    number of ticks is known, and copies the rows behind it piece by piece, so that memory
    stays that of one block however long the run.

    Args:
        directory: Where to write (made if needed; files of the same names are replaced).
    """

    _PIECE = 1 << 16  # bytes copied at a time by close()

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self._rows: dict[str, tuple[int, tuple[int, ...]]] = {}

    def append(self, signals: dict[str, np.ndarray]) -> None:
        """Add the next rows of every signal (the same signals, float64, at every call)."""
        for name, rows in signals.items():
            rows = np.ascontiguousarray(rows, dtype=np.float64)
            count, shape = self._rows.get(name, (0, rows.shape[1:]))
            with open(self.directory / f"{name}.raw", "ab") as file:
                file.write(rows.tobytes())
            self._rows[name] = (count + rows.shape[0], shape)

    def close(self, info: dict) -> Result:
        """Write the ``.npy`` files and ``info.json``; returns the run, memory-mapped."""
        for name, (count, shape) in self._rows.items():
            raw = self.directory / f"{name}.raw"
            header = {"descr": "<f8", "fortran_order": False, "shape": (count, *shape)}
            with open(self.directory / f"{name}.npy", "wb") as target, open(raw, "rb") as source:
                np.lib.format.write_array_header_1_0(target, header)
                shutil.copyfileobj(source, target, self._PIECE)
            raw.unlink()
        (self.directory / "info.json").write_text(json.dumps(info))
        return Result.load_stream(self.directory)
