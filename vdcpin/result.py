"""The record of one closed-loop run: every logged signal as an array, saved as one ``.npz``."""

from __future__ import annotations

import json
import math
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .exceptions import ConfigError


def strict_json(value: object, **options) -> str:
    """``json.dumps`` of ``value`` as strict JSON: every non-finite float (``inf``, ``nan``,
    which Python would write as the invalid ``Infinity`` and ``NaN``) written as ``null``."""
    return json.dumps(_finite(value), allow_nan=False, **options)


def _finite(value: object) -> object:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(item) for item in value]
    return value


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
        """Write every signal and the info (as JSON) to one ``.npz`` file; returns its path.

        Not compressed: compressing a 50 s run at 1 kHz takes 0.6 s to save a third of its
        19 MB."""
        path = Path(path)
        arrays = {f"signal.{name}": value for name, value in self.signals.items()}
        np.savez(path, __info__=np.array(strict_json(self.info)), **arrays)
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
        memory-mapped ``<name>.npy``, read from disk as it is used.

        A run that did not end (interrupted, killed) has ``info["complete"]`` false and its
        ticks up to the last block written (``info["ticks"]``)."""
        directory = Path(directory)
        try:
            info = json.loads((directory / INFO).read_text())
            ticks = info.get("ticks")
            signals = {
                path.stem: np.load(path, mmap_mode="r")[:ticks]
                for path in sorted(directory.glob("*.npy"))
            }
        except (OSError, ValueError) as error:
            raise ConfigError(
                f"not a streamed vdcpin result: {error}", file=str(directory)
            ) from error
        return cls(signals, info)


#: A streamed run's info file (what marks a directory as a stream).
INFO = "info.json"


class ResultWriter:
    """Writes a run's signals to a directory as the run goes, a block of ticks at a time: one
    ``<name>.npy`` per signal and ``info.json`` (what :meth:`Result.load_stream` opens).

    The directory is readable at every moment, so that a run interrupted or killed keeps its
    ticks up to its last full block: ``info.json`` is written first, with ``"complete":
    false``; each block's rows go to the end of each ``.npy``, whose header (of a fixed
    size) is then rewritten with the new number of rows, and ``info.json`` last, with
    ``"ticks"``, the rows that every signal holds (rewritten whole, then renamed over the
    old one). :meth:`close` writes the final info, ``"complete": true``. Memory stays that of
    one block however long the run.

    A run starts its directory afresh: the files of an earlier stream there (its
    ``info.json`` and the ``.npy`` files beside it) are removed, so that a run never appends
    to another's rows; a directory that holds ``.npy`` or ``.raw`` files without a stream's
    ``info.json`` is refused.

    Args:
        directory: Where to write (made if needed).
        info: The run's settings, written at once.

    Raises:
        ConfigError: ``directory`` holds ``.npy`` or ``.raw`` files that are not a stream's.
    """

    def __init__(self, directory: str | Path, info: dict) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        _clear_stream(self.directory)
        self._written: set[str] = set()  # the signals whose .npy files exist
        self.ticks = 0  # rows of every signal, as info.json counts them
        self._write_info({**info, "complete": False})

    def append(self, signals: dict[str, np.ndarray], at: int | None = None) -> None:
        """Write the next rows of every signal (the same signals, float64, at every call).

        Args:
            signals: The rows, by signal.
            at: The row they start at: the end by default; at most the rows written. A call
                interrupted, then made again with the same rows ``at`` the same row, leaves
                them written once.
        """
        start = self.ticks if at is None else at
        for name, rows in signals.items():
            rows = np.ascontiguousarray(rows, dtype=np.float64)
            path = self.directory / f"{name}.npy"
            with open(path, "r+b" if name in self._written else "wb") as file:
                file.seek(_HEADER + start * rows.itemsize * math.prod(rows.shape[1:]))
                file.write(rows.tobytes())
                file.seek(0)
                file.write(_npy_header((start + rows.shape[0], *rows.shape[1:])))
            self._written.add(name)
        self.ticks = start + (len(next(iter(signals.values()))) if signals else 0)
        self._info["ticks"] = self.ticks
        self._write_info(self._info)

    def close(self, info: dict) -> Result:
        """Write the final ``info.json`` (``"complete": true``); returns the run,
        memory-mapped."""
        self._write_info({**info, "ticks": self.ticks, "complete": True})
        return Result.load_stream(self.directory)

    def _write_info(self, info: dict) -> None:
        self._info = info
        staged = self.directory / f"{INFO}.part"
        staged.write_text(strict_json(info))
        os.replace(staged, self.directory / INFO)  # never half an info file


def _json_object(path: Path) -> dict:
    """The JSON object in ``path``; empty if there is none (no file, or another content)."""
    try:
        value = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return value if isinstance(value, dict) else {}


#: Bytes of every ``.npy`` header a stream writes: fixed, so that it can be rewritten in
#: place as rows are added (room for shapes of up to 60 characters).
_HEADER = 128


def _npy_header(shape: tuple[int, ...]) -> bytes:
    """A ``.npy`` (format 1.0) header of float64 rows of ``shape``, :data:`_HEADER` bytes."""
    text = repr({"descr": "<f8", "fortran_order": False, "shape": shape})
    lead = np.lib.format.magic(1, 0)
    size = _HEADER - len(lead) - 2  # 2 bytes: the header's length
    return lead + struct.pack("<H", size) + (text.ljust(size - 1) + "\n").encode("latin1")


def _clear_stream(directory: Path) -> None:
    """Remove an earlier stream's files from ``directory``; refuse foreign ones."""
    if "controller" in _json_object(directory / INFO):  # what every stream's info holds
        for path in (*directory.glob("*.npy"), directory / INFO):
            path.unlink()
    foreign = sorted(directory.glob("*.npy")) + sorted(directory.glob("*.raw"))
    if foreign:
        raise ConfigError(
            f"holds {foreign[0].name}, which is no part of a vdcpin stream (no {INFO}): "
            "stream to an empty directory",
            file=str(directory),
        )
