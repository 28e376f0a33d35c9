r"""What a study may tune: each controller's gains, as factors on its starting gains.

A point of the space is one factor per tunable gain, applied to every joint (or link) of that
gain: :math:`g = c\, g_0`, with :math:`g_0` the starting gains (the files found for the robot,
else the defaults) and :math:`c` drawn log-uniformly from ``[low, high]``, by default
``[0.1, 10]``: a tenth to ten times the start, the same relative range for every controller.
VDC's tunable gains are the paper's design knobs (:math:`\lambda`, :math:`k_p`, :math:`k_I`
with the integral's bounds :math:`t_s^\pm` scaled alike, :math:`\lambda_\phi`,
:math:`\lambda_\tau`, :math:`k_\phi`, :math:`K_B`, :math:`\rho`); a baseline's are the fields
of its gains (:mod:`vdcpin.baselines`).

A controller on an observer (``vdc-ekf``, ``vdc-direct-ekf`` and every ``+ekf``) tunes the
observer with it: two more factors, ``ekf_Q`` and ``ekf_R``, on the EKF's default process and
measurement noise (:class:`~vdcpin.observers.ekf.FlexibleJointEKF`: the paper's
:math:`Q = 4 I`, :math:`R = 0.1 I`), log-uniform in ``[EKF_LOW, EKF_HIGH]``: two decades
either side of the paper's (wider than the gains' range: fl+ekf tuned on perturbed paper_2dof
plants took R at 0.028 times the paper's), the same for every controller. The tuned Q and R
are scalars times the identity, as the paper's. A full-state controller has no observer
factors.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path

from ..baselines import BASELINE_CLASSES, baselines_template, read_baseline_gains
from ..controllers import require_known, uses_observer
from ..exceptions import ConfigError
from ..observers.noise_file import EKF_DEFAULTS
from ..robot import Robot
from ..vdc.controller import find_gains
from ..vdc.gains import VDCGains, gains_template, load_gains

#: VDC's tunable gains: the name a study shows, and the joint gains (or ``k_B``, ``rho``) it
#: scales.
VDC_GAINS = {
    "lambda": ("lam",),
    "k_p": ("k_p",),
    "k_I": ("k_I", "t_s_lower", "t_s_upper"),
    "lambda_phi": ("lam_phi",),
    "lambda_tau": ("lam_tau",),
    "k_phi": ("k_phi",),
    "k_B": ("k_B",),
    "rho": ("rho",),
}

#: The observer's factors: the name a study shows, and the EKF's option it scales.
EKF_FACTORS = {"ekf_Q": "Q", "ekf_R": "R"}
#: The range of the observer's factors, the same for every controller.
EKF_LOW, EKF_HIGH = 1e-2, 1e2


@dataclass(frozen=True)
class Factor:
    """One tunable gain: its factor's range, log-uniform.

    Attributes:
        name: The gain, as its file names it.
        low: Smallest factor on the starting gain.
        high: Largest factor.
    """

    name: str
    low: float = 0.1
    high: float = 10.0


@dataclass(frozen=True)
class SearchSpace:
    """The tunable gains of one controller and where the search starts.

    Attributes:
        controller: The controller's name (:data:`vdcpin.controllers.CONTROLLER_NAMES`).
        factors: One per tunable gain.
        start: The starting gains (:class:`~vdcpin.vdc.gains.VDCGains` or a baseline's).
    """

    controller: str
    factors: tuple[Factor, ...]
    start: object

    @property
    def is_vdc(self) -> bool:
        """Whether the controller is VDC (on an observer or not)."""
        return self.controller.partition("+")[0] not in BASELINE_CLASSES

    def gains(self, point: dict[str, float]) -> object:
        """The gains at ``point`` (a factor per gain name; a missing name: factor 1; the
        observer's factors are :meth:`observer`'s)."""
        unknown = set(point) - {factor.name for factor in self.factors}
        if unknown:
            raise ConfigError(f"unknown gains {sorted(unknown)} for {self.controller}")
        point = {name: c for name, c in point.items() if name not in EKF_FACTORS}
        if not self.is_vdc:
            return replace(
                self.start,
                **{name: c * getattr(self.start, name) for name, c in point.items()},
            )
        gains, joints = self.start, {}
        for name, c in point.items():
            for key in VDC_GAINS[name]:
                if key in ("k_B", "rho"):
                    gains = replace(gains, **{key: c * getattr(gains, key)})
                else:
                    joints[key] = c * getattr(gains.joints, key)
        return replace(gains, joints=replace(gains.joints, **joints))

    def observer(self, point: dict[str, float]) -> dict | None:
        """The observer's options at ``point`` (``Q`` and ``R``, what
        :func:`~vdcpin.controllers.make_controller` takes as ``observer_options``); ``None``
        for a full-state controller."""
        if not uses_observer(self.controller):
            return None
        return {
            option: point.get(name, 1.0) * EKF_DEFAULTS[option]
            for name, option in EKF_FACTORS.items()
        }

    def describe(self) -> list[dict]:
        """The space as plain data (printed, and stored with a study)."""
        return [
            {"gain": f.name, "low": f.low, "high": f.high, "scale": "log"} for f in self.factors
        ]

    def gains_file(self, robot: Robot, gains: object) -> str:
        """``gains`` as a file: a VDC gains file, or a baselines file with this one's block."""
        if isinstance(gains, VDCGains):
            return gains_template(robot, gains)
        return baselines_template(robot, {self.controller.partition("+")[0]: gains})


def search_space(
    robot: Robot,
    controller: str,
    *,
    start: str | Path | None = None,
    low: float = 0.1,
    high: float = 10.0,
) -> SearchSpace:
    """The search space of ``controller`` on ``robot``.

    Args:
        robot: The robot the controller knows.
        controller: A controller name (``+ekf`` allowed).
        start: A gains file to start from (a VDC gains file, or a baselines file); by default
            the files found for the robot, else the defaults.
        low: Smallest factor on each starting gain (positive).
        high: Largest factor (above ``low``).

    Raises:
        ConfigError: An unknown controller, or bounds that are not ``0 < low < high``.
    """
    if not 0.0 < low < high < float("inf"):
        raise ConfigError(f"need 0 < low < high, got low={low}, high={high}", key="bounds")
    require_known(controller, key="controller")
    base = controller.partition("+")[0]
    if base in BASELINE_CLASSES:
        baseline = BASELINE_CLASSES[base]
        gains = read_baseline_gains(robot, baseline, start)
        names = [item.name for item in fields(baseline.Gains)]
        if base in ("ct", "pd-gravity"):  # K_d: unused by their laws
            names.remove("K_d")
    else:
        gains = load_gains(start, robot) if start is not None else find_gains(robot)
        names = list(VDC_GAINS)
    factors = [Factor(name, low, high) for name in names]
    if uses_observer(controller):
        factors += [Factor(name, EKF_LOW, EKF_HIGH) for name in EKF_FACTORS]
    return SearchSpace(controller, tuple(factors), gains)
