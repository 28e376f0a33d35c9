"""Exceptions and warnings raised by vdcpin.

Every error a user can cause names what to fix: the file, the joint and the field.
"""

from __future__ import annotations


class VdcpinError(Exception):
    """Base class of every error raised by vdcpin."""


class ConfigError(VdcpinError, ValueError):
    """A robot description, a sidecar or a setting is wrong.

    Args:
        message: What is wrong and how to fix it.
        file: The file at fault, if any.
        joint: The joint at fault, if any.
        key: The field at fault, if any.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        joint: str | None = None,
        key: str | None = None,
    ) -> None:
        self.file = file
        self.joint = joint
        self.key = key
        self.message = message
        where = []
        if file is not None:
            where.append(str(file))
        if joint is not None:
            where.append(f"joint '{joint}'")
        if key is not None:
            where.append(f"key '{key}'")
        super().__init__(f"{': '.join(where)}: {message}" if where else message)

    def __reduce__(self):
        # pickled whole (a study's worker hands its errors back to the client)
        fields = {"file": self.file, "joint": self.joint, "key": self.key}
        return _rebuild, (type(self), (self.message,), fields)


class RobotModelError(ConfigError):
    """A URDF cannot be turned into a serial flexible-joint robot."""


class SimulationDiverged(VdcpinError, FloatingPointError):
    """A simulated state became non-finite or left its sane bounds.

    Args:
        time: Simulated time at which the divergence was detected, in s.
        joint: Name of the first offending joint.
        field: Name of the offending state component (``q``, ``v``, ``phi``, ...), or of the
            block's input that stopped it.
        value: The offending value; ``None`` when a block (an observer, a controller) stopped
            on what the run fed it, ``reason`` then says what.
        signals: Whatever the caller logged up to the divergence (may be empty).
    """

    def __init__(
        self,
        time: float,
        joint: str,
        field: str,
        value: float | None,
        *,
        signals: object | None = None,
        reason: str = "",
    ) -> None:
        self.time = time
        self.joint = joint
        self.field = field
        self.value = value
        self.signals = signals
        self.reason = reason
        where = f"simulation diverged at t = {time:.6g} s: joint '{joint}'"
        if value is None:
            super().__init__(f"{where}: {reason}")
        else:
            detail = f" ({reason})" if reason else ""
            super().__init__(f"{where}, {field} = {value:.6g}{detail}")

    def __reduce__(self):
        # pickled without its signals: a study's worker sends the error, not the run's log
        state = (self.time, self.joint, self.field, self.value)
        return _rebuild, (type(self), state, {"reason": self.reason})


class PlantStalled(SimulationDiverged):
    """The plant cannot make progress: its error-controlled steps had to shrink below their
    floor, or would take more than :data:`vdcpin.plant.MAX_STEPS` for one control period (a
    mode far faster than the period, e.g. from a sidecar value off by orders of magnitude).
    Its ``field`` is ``"step"``, its ``value`` the last step tried, s."""


class RunTimeLimitExceeded(VdcpinError, TimeoutError):
    """A run took more wall time than it was allowed (a study's per-run limit).

    Args:
        limit: The wall-time limit, s.
        time: Simulated time reached, s.
        duration: Simulated time asked for, s.
    """

    def __init__(self, limit: float, time: float, duration: float) -> None:
        self.limit, self.time, self.duration = limit, time, duration
        super().__init__(
            f"run stopped after its wall-time limit of {limit:.6g} s, at t = {time:.6g} s of "
            f"{duration:.6g} s simulated (key 'wall_time_limit')"
        )

    def __reduce__(self):
        return _rebuild, (type(self), (self.limit, self.time, self.duration), {})


class ViewerError(VdcpinError, RuntimeError):
    """The meshcat viewer's server could not be started."""


class DefaultElasticityWarning(UserWarning):
    """A robot was loaded without an elasticity sidecar: vdcpin's default springs, motors and
    friction stand in for the real ones (silence it with
    ``warnings.simplefilter("ignore", vdcpin.DefaultElasticityWarning)``)."""


def _rebuild(cls: type, args: tuple, keywords: dict) -> Exception:
    """An error of class ``cls`` made anew from its arguments (what unpickling calls)."""
    return cls(*args, **keywords)
