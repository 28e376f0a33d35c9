"""``vdcpin sweep SPEC.yaml``: Monte-Carlo robustness of every controller over model error.

A spec (YAML, validated like the sidecars: a typo is a ``ConfigError`` naming the file and
key)::

    robots: [paper_2dof, {source: my_arm.urdf, elastic: my_arm.elastic.yaml, tip: tool0}]
    controllers: [vdc-ekf, ct-pd-stable+ekf, {name: fl, gains: "tuned/{robot}-fl.yaml"},
                  {name: sp+ekf, gains: "t/{robot}.baselines.yaml",
                   observer: "t/{robot}.observer.yaml"}]
    cases: 100          # per robot; every controller runs the same cases
    seed: 0
    duration: 3.0       # s per run
    wall_time_limit: 90 # s of wall time per run (default: 60 s + 10 s per simulated second)
    motion: held-out    # or training: the motion tuning scores on (vdcpin.studies.objective)
    perturbation:       # vdcpin.studies.perturbation
      mass: 0.3
      inertia: 0.3
      payload: [0.0, 2.0]
      stiffness: 0.3
      motor_inertia: 0.2
      motor_friction: [0.5, 2.0]
      phi_noise: 1.0e-4

A controller's ``gains`` file, and the ``observer`` file of one on the EKF (the EKF's Q and R
``vdcpin tune`` wrote beside its gains), may name its robot as ``{robot}`` (one file per robot);
every robot and every such file is loaded before the first run, so a missing or wrong one is
refused naming the spec and its key. A sweep holds at most :data:`MAX_RUNS` runs. Case
``c`` of robot ``r`` is drawn from the seed sequence ``(seed, r, c)``: the same case for
every controller, reproducible alone. Each run is a Dask task; its row (the case, the metrics
of ``vdcpin compare``, diverged, failed (and why) or not, the error of a run that raised (its
first line; a run past its wall-time limit raises too), wall time, the spec's SHA-256, every
file it read with its SHA-256, vdcpin's version) is written to ``OUT/rows/`` as a Parquet file
the moment it comes back. An output directory holds one spec (``OUT/spec.json``: another is
refused); a row's key covers the robot's place in the spec and the contents of the files its
run reads, so a sweep started again runs only the rows that are missing (and, with
``retry_failed``, those that raised), a gains file re-tuned since gets new rows, and the table
(``results.parquet``, at the end or when interrupted) holds only the rows of the spec and
files as they are now. Every file is written whole, through a temporary file of its writer's
own: two sweeps of one spec may run into one directory at once, and one killed leaves no half
row.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
import uuid
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from scipy import stats
from tqdm.auto import tqdm

from ..baselines import BASELINE_CLASSES, read_baseline_gains
from ..baselines.gains import find_baselines_file
from ..config_file import check_keys, number, positive_time, read_yaml
from ..controllers import require_known, uses_observer
from ..exceptions import ConfigError, VdcpinError
from ..failures import error_text, first_line
from ..metrics import transient_end
from ..observers.noise_file import read_observer
from ..vdc.controller import find_gains_file
from ..vdc.gains import load_gains
from .objective import Objective, score_run
from .perturbation import Perturbation, draw_case, perturbed_robot
from .provenance import provenance
from .tasks import MOTIONS, RobotSpec

TOP_KEYS = (
    "robots",
    "controllers",
    "cases",
    "seed",
    "duration",
    "wall_time_limit",
    "perturbation",
    "motion",
)
#: The most runs (robots x controllers x cases) a sweep may hold: its table and its tasks are
#: held in memory (the study of docs/studies.md has 2,100).
MAX_RUNS = 100_000


@dataclass(frozen=True)
class ControllerSpec:
    """A controller of a sweep: its name and, optionally, a gains file (VDC's, or a baselines
    file) and an observer file (:func:`~vdcpin.observers.noise_file.read_observer`)."""

    name: str
    gains: str | None = None
    observer: str | None = None


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep runs (see the module docstring)."""

    robots: tuple[RobotSpec, ...]
    controllers: tuple[ControllerSpec, ...]
    cases: int
    seed: int = 0
    duration: float = 3.0
    perturbation: Perturbation = Perturbation()
    wall_time_limit: float | None = None
    motion: str = "held-out"
    file: str = field(default="<sweep>", compare=False)

    @classmethod
    def load(cls, path: str | Path) -> SweepSpec:
        """Read and check a spec file."""
        return cls.parse(read_yaml(Path(path), "sweep spec"), str(path))

    @classmethod
    def parse(cls, data: object, file: str = "<sweep>") -> SweepSpec:
        """Check a spec document (see the module docstring for its keys)."""
        top = check_keys(data, file, None, TOP_KEYS)
        for key in ("robots", "controllers", "cases"):
            if key not in top:
                raise ConfigError("is missing", file=file, key=key)
        robots = tuple(_robot(entry, file) for entry in _items(top["robots"], file, "robots"))
        controllers = tuple(
            _controller(entry, file) for entry in _items(top["controllers"], file, "controllers")
        )
        names = [c.name for c in controllers]
        if len(set(names)) != len(names):
            raise ConfigError("a controller is listed twice", file=file, key="controllers")
        cases = top["cases"]
        if isinstance(cases, bool) or not isinstance(cases, int) or cases < 1:
            raise ConfigError(
                f"must be a whole number >= 1, got {cases!r}", file=file, key="cases"
            )
        if len(robots) * len(controllers) * cases > MAX_RUNS:
            raise ConfigError(
                f"{len(robots)} robots x {len(controllers)} controllers x {cases} cases is more "
                f"than the {MAX_RUNS:,} runs a sweep may hold",
                file=file,
                key="cases",
            )
        seed = top.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"must be a whole number >= 0, got {seed!r}", file=file, key="seed")
        duration = number(top.get("duration", 3.0), file, None, "duration")
        if not duration > 0.0:
            raise ConfigError(f"must be positive, got {duration}", file=file, key="duration")
        perturbation = Perturbation.parse(top.get("perturbation"), file)
        limit = top.get("wall_time_limit")
        if limit is not None:
            limit = positive_time(
                number(limit, file, None, "wall_time_limit"), "wall_time_limit", file
            )
        motion = top.get("motion", "held-out")
        if motion not in MOTIONS:
            raise ConfigError(
                f"must be one of {', '.join(MOTIONS)}, got {motion!r}", file=file, key="motion"
            )
        return cls(robots, controllers, cases, seed, duration, perturbation, limit, motion, file)

    def check_inputs(self) -> None:
        """Load every robot and every gains file of the spec, as the runs will.

        Raises:
            ConfigError: A robot or a gains file that cannot be loaded, naming the spec file
                and its key (``robots[i]``, ``controllers[i].gains``).
        """
        for r, robot_spec in enumerate(self.robots):
            try:
                robot = robot_spec.load()
            except VdcpinError as error:
                reason = first_line(str(error))
                raise ConfigError(reason, file=self.file, key=f"robots[{r}]") from error
            for c, controller_spec in enumerate(self.controllers):
                for key, read in (("gains", _gains), ("observer", _observer)):
                    try:
                        read(controller_spec, robot)
                    except VdcpinError as error:
                        where = f"controllers[{c}].{key}"
                        reason = first_line(str(error))
                        raise ConfigError(reason, file=self.file, key=where) from error

    def runs(self) -> list[tuple[int, int, int]]:
        """Every run: (robot, controller, case) indices."""
        return [
            (r, c, k)
            for r in range(len(self.robots))
            for c in range(len(self.controllers))
            for k in range(self.cases)
        ]

    def key(self, robot: int, controller: int, case: int) -> str:
        """A run's identity: robot (and its place in the spec), controller and case, and what
        decides its figures: the seed, the duration, the perturbation and the contents of every
        file the run reads (:meth:`inputs`)."""
        what = json.dumps(
            [
                robot,
                asdict(self.robots[robot]),
                asdict(self.controllers[controller]),
                case,
                self.seed,
                self.duration,
                self.motion,
                asdict(self.perturbation),
                {role: f["sha256"] for role, f in self.inputs(robot, controller).items()},
            ],
            sort_keys=True,
        )
        digest = hashlib.sha256(what.encode()).hexdigest()[:12]
        name = self.controllers[controller].name.replace("+", "_")
        return f"{Path(self.robots[robot].source).stem}-{name}-{case:05d}-{digest}"

    def inputs(self, robot: int, controller: int) -> dict[str, dict[str, str]]:
        """The files the runs of ``robot`` and ``controller`` read, by role (``urdf``,
        ``sidecar``, ``gains``: the spec's gains file, else the one found beside the URDF or
        shipped), each with its path and the SHA-256 of its contents; a role that reads no
        file (default elasticity or gains) is left out."""
        return _inputs(self.robots[robot], self.controllers[controller])

    def runs_spec(self) -> dict:
        """What decides the runs: the spec without its file's path and the wall-time limit."""
        return {k: v for k, v in asdict(self).items() if k not in ("file", "wall_time_limit")}

    def sha256(self) -> str:
        """The SHA-256 of :meth:`runs_spec` (as sorted JSON)."""
        return hashlib.sha256(json.dumps(self.runs_spec(), sort_keys=True).encode()).hexdigest()


def _inputs(robot_spec: RobotSpec, controller_spec: ControllerSpec) -> dict[str, dict[str, str]]:
    robot = robot_spec.load()
    gains = _gains_path(controller_spec, robot)
    if gains is None:
        found = find_baselines_file if _baseline(controller_spec) else find_gains_file
        gains = found(robot)
    files = {
        "urdf": robot.urdf_path,
        "gains": gains,
        "observer": _observer_path(controller_spec, robot),
    }
    if robot.elasticity.source != "defaults":
        files["sidecar"] = robot.elasticity.source
    return {
        role: {"path": str(path), "sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest()}
        for role, path in files.items()
        if path is not None
    }


def _items(value: object, file: str, key: str) -> list:
    if not isinstance(value, list) or not value:
        raise ConfigError(f"must be a non-empty list, got {value!r}", file=file, key=key)
    return value


def _robot(entry: object, file: str) -> RobotSpec:
    if isinstance(entry, str):
        return RobotSpec(entry)
    fields_ = check_keys(entry, file, None, ("source", "elastic", "tip"))
    if "source" not in fields_:
        raise ConfigError("a robot needs its source", file=file, key="robots")
    return RobotSpec(**{k: str(v) for k, v in fields_.items()})


def _controller(entry: object, file: str) -> ControllerSpec:
    spec = ControllerSpec(entry) if isinstance(entry, str) else None
    if spec is None:
        fields_ = check_keys(entry, file, None, ("name", "gains", "observer"))
        if "name" not in fields_:
            raise ConfigError("a controller needs its name", file=file, key="controllers")
        spec = ControllerSpec(**{k: str(v) for k, v in fields_.items()})
    require_known(spec.name, file=file, key="controllers")
    if spec.observer is not None and not uses_observer(spec.name):
        raise ConfigError(
            f"{spec.name} reads the full state: it has no observer to set",
            file=file,
            key="controllers.observer",
        )
    return spec


def run_case(spec: SweepSpec, robot: int, controller: int, case: int) -> dict:
    """One run of the sweep, on whichever process runs it: its row of the table."""
    robot_spec, controller_spec = spec.robots[robot], spec.controllers[controller]
    inputs, code = spec.inputs(robot, controller), provenance(libraries=())
    row = {
        "key": spec.key(robot, controller, case),
        "robot": robot_spec.source,
        "controller": controller_spec.name,
        "robot_index": robot,
        "case": case,
        "seed": spec.seed,
        "motion": spec.motion,
        "duration": spec.duration,
        "spec_sha256": spec.sha256(),
        "inputs": json.dumps(inputs, sort_keys=True),
        "vdcpin_version": code["vdcpin"],
        "commit": code["commit"],
    }
    began = time.perf_counter()
    try:
        nominal = robot_spec.load()
        rng = np.random.default_rng([spec.seed, robot, case])
        drawn = draw_case(spec.perturbation, nominal.nv, rng)
        row.update(
            {
                "mass": drawn.mass.tolist(),
                "inertia": drawn.inertia.tolist(),
                "payload": drawn.payload,
                "stiffness": drawn.stiffness.tolist(),
                "motor_inertia": drawn.motor_inertia.tolist(),
                "motor_friction": drawn.motor_friction.tolist(),
                "phi_noise": drawn.phi_noise,
                "dphi_noise": drawn.dphi_noise,
                "phi_resolution": drawn.phi_resolution,
                "error_size": drawn.error_size(nominal),
            }
        )
        objective = Objective(
            duration=spec.duration,
            phi_noise=drawn.phi_noise,
            dphi_noise=drawn.dphi_noise,
            phi_resolution=drawn.phi_resolution,
            wall_time_limit=spec.wall_time_limit,
        )
        noise_seed = int(rng.integers(2**31))
        row.update(
            {
                "control_dt": objective.control_dt,
                "after": transient_end(spec.duration, objective.after),
                "noise_seed": noise_seed,
            }
        )
        score = score_run(
            nominal,
            controller_spec.name,
            _gains(controller_spec, nominal),
            MOTIONS[spec.motion](nominal, spec.duration),
            objective,
            plant=perturbed_robot(nominal, drawn),
            seed=noise_seed,
            observer_options=_observer(controller_spec, nominal),
        )
        row.update(
            {
                "score": score.value,
                "rms_after": score.rms_after,
                "rms_joints": None if score.rms_joints is None else list(score.rms_joints),
                "energy": score.energy,
                "saturated": score.saturated,
                "diverged": score.diverged_at is not None,
                "diverged_at": score.diverged_at,
                "failed": score.failed_at is not None,
                "failed_at": score.failed_at,
                "failure": score.failure,
                "error": None,
            }
        )
    except Exception as error:  # noqa: BLE001 - a run that raises is a row with its error
        row.update({"diverged": None, "error": error_text(error)})
    row["wall_time"] = time.perf_counter() - began
    return row


def _gains(spec: ControllerSpec, robot) -> object | None:
    """The gains of ``spec``'s file for ``robot`` (``{robot}`` in the path: the robot's name)."""
    path = _gains_path(spec, robot)
    if path is None:
        return None
    base = _baseline(spec)
    if base is not None:
        return read_baseline_gains(robot, BASELINE_CLASSES[base], path)
    return load_gains(path, robot)


def _gains_path(spec: ControllerSpec, robot) -> str | None:
    """``spec``'s gains file for ``robot`` (``{robot}`` replaced), ``None`` if it names none."""
    return None if spec.gains is None else spec.gains.replace("{robot}", robot.name)


def _observer_path(spec: ControllerSpec, robot) -> str | None:
    """``spec``'s observer file for ``robot`` (``{robot}`` replaced), ``None`` if none."""
    return None if spec.observer is None else spec.observer.replace("{robot}", robot.name)


def _observer(spec: ControllerSpec, robot) -> dict | None:
    """The observer's options of ``spec``'s observer file; ``None``: the EKF's defaults."""
    path = _observer_path(spec, robot)
    return None if path is None else read_observer(path)


def _baseline(spec: ControllerSpec) -> str | None:
    """The baseline ``spec`` runs (its name without ``+ekf``), ``None`` for VDC."""
    base = spec.name.partition("+")[0]
    return base if base in BASELINE_CLASSES else None


_FACTORS = pa.list_(pa.float64())
#: The table's columns and their types (a run that raised leaves its metrics null).
SCHEMA = pa.schema(
    [
        ("key", pa.string()),
        ("robot", pa.string()),
        ("controller", pa.string()),
        ("robot_index", pa.int64()),  # the robot's place in the spec
        ("case", pa.int64()),
        ("seed", pa.int64()),
        ("motion", pa.string()),
        ("duration", pa.float64()),
        ("spec_sha256", pa.string()),
        ("inputs", pa.string()),  # JSON: each file read, its path and SHA-256
        ("vdcpin_version", pa.string()),
        ("commit", pa.string()),
        ("mass", _FACTORS),
        ("inertia", _FACTORS),
        ("payload", pa.float64()),
        ("stiffness", _FACTORS),
        ("motor_inertia", _FACTORS),
        ("motor_friction", _FACTORS),
        ("phi_noise", pa.float64()),
        ("dphi_noise", pa.float64()),
        ("phi_resolution", pa.float64()),
        ("error_size", pa.float64()),
        ("control_dt", pa.float64()),
        ("after", pa.float64()),  # the start of the after-transient window, s
        ("noise_seed", pa.int64()),
        ("score", pa.float64()),
        ("rms_after", pa.float64()),
        ("rms_joints", _FACTORS),  # per joint, rad
        ("energy", pa.float64()),
        ("saturated", pa.float64()),
        ("diverged", pa.bool_()),
        ("diverged_at", pa.float64()),
        ("failed", pa.bool_()),
        ("failed_at", pa.float64()),
        ("failure", pa.string()),
        ("error", pa.string()),
        ("wall_time", pa.float64()),
    ]
)


def _write_row(row: dict, rows: Path) -> None:
    table = pa.Table.from_pylist([{name: row.get(name) for name in SCHEMA.names}], schema=SCHEMA)
    _write_whole(rows / f"{row['key']}.parquet", lambda staged: pq.write_table(table, staged))


def _write_whole(path: Path, write, *, exclusive: bool = False) -> None:
    """``write(staged)`` into a temporary file of this writer's own beside ``path``, then rename
    it ``path``: the file is whole or absent, even if killed while writing or if another
    process writes the same file at the same time (one temporary file shared by two writers
    lost one's rows, or mixed them).

    Raises:
        FileExistsError: ``exclusive`` and ``path`` is there (another writer's, left as it is).
    """
    staged = path.with_name(f"{path.name}.{uuid.uuid4().hex}.tmp")  # (mkstemp's mode is 0600)
    try:
        write(staged)
        (os.link if exclusive else os.replace)(staged, path)
    finally:
        staged.unlink(missing_ok=True)


def read_table(out: Path, keys: set[str] | None = None) -> pd.DataFrame:
    """The rows written so far (only those of ``keys``, if given), sorted by robot,
    controller and case."""
    parts = sorted((Path(out) / "rows").glob("*.parquet"))
    if keys is not None:
        parts = [part for part in parts if part.stem in keys]
    if not parts:
        return SCHEMA.empty_table().to_pandas()
    table = pa.concat_tables([pq.read_table(part, schema=SCHEMA) for part in parts]).to_pandas()
    return table.sort_values(["robot", "controller", "case"], ignore_index=True)


def sweep(
    spec: SweepSpec,
    out: Path,
    *,
    client=None,
    progress: bool | None = None,
    retry_failed: bool = False,
) -> pd.DataFrame:
    """Run every missing row of ``spec`` into ``out`` and return the whole table.

    Args:
        spec: The sweep.
        out: Output directory (``rows/``, ``results.parquet``, figures).
        client: A ``distributed.Client``; ``None``: in this process.
        progress: Show a progress bar (runs done, diverged and raised so far, time left); by
            default when stderr is a terminal.
        retry_failed: Run again the rows that raised.

    Raises:
        ConfigError: A robot or gains file of the spec cannot be loaded (before any run).
        KeyboardInterrupt: Interrupted; ``results.parquet`` then holds the rows done.
    """
    spec.check_inputs()
    _claim(Path(out), spec)
    rows = Path(out) / "rows"
    rows.mkdir(parents=True, exist_ok=True)
    keys = {run: spec.key(*run) for run in spec.runs()}
    wanted = set(keys.values())
    done = {part.stem for part in rows.glob("*.parquet")} & wanted
    if retry_failed:
        table = read_table(out, wanted)
        done -= set(table.loc[table["error"].notna(), "key"])
    missing = [run for run, key in keys.items() if key not in done]
    total = len(spec.runs())
    show = progress if progress is not None else sys.stderr.isatty()
    bar = tqdm(total=total, initial=total - len(missing), unit="run", disable=not show)
    diverged = raised = 0
    try:
        for row in _results(spec, missing, client):
            _write_row(row, rows)
            diverged += bool(row.get("diverged"))
            raised += row.get("error") is not None
            bar.set_postfix(diverged=diverged, raised=raised, refresh=False)
            bar.update(1)
    finally:  # interrupted too: the table of the rows done
        bar.close()
        table = read_table(out, wanted)
        _write_results(table, Path(out) / "results.parquet", spec)
    return table


#: Confidence of every interval of :func:`summarise`.
CONFIDENCE = 0.95
#: Bootstrap resamples of the intervals of the median and the 95th percentile.
RESAMPLES = 2000


def _write_results(table: pd.DataFrame, path: Path, spec: SweepSpec) -> None:
    """``results.parquet``: the table, with what made it in the file's metadata
    (``vdcpin.provenance``: :func:`~vdcpin.studies.provenance.provenance` of this process;
    ``vdcpin.spec``: :meth:`SweepSpec.runs_spec`; ``vdcpin.spec_sha256``), as JSON."""
    arrow = pa.Table.from_pandas(table, preserve_index=False)
    made = {
        "vdcpin.provenance": json.dumps(provenance()),
        "vdcpin.spec": json.dumps(spec.runs_spec(), sort_keys=True),
        "vdcpin.spec_sha256": spec.sha256(),
    }
    arrow = arrow.replace_schema_metadata({**(arrow.schema.metadata or {}), **made})
    _write_whole(path, lambda staged: pq.write_table(arrow, staged))


#: The spec a sweep's output directory holds (:func:`sweep`).
SPEC_FILE = "spec.json"


def _claim(out: Path, spec: SweepSpec) -> None:
    """Write ``spec`` into ``out`` (:data:`SPEC_FILE`), or check that the one there is the
    same (:meth:`SweepSpec.runs_spec`): a directory holds the rows of one spec."""
    path = out / SPEC_FILE
    mine = json.loads(json.dumps(spec.runs_spec()))
    out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(mine, indent=2, sort_keys=True)
    try:  # of two sweeps started at once, one claims the directory, the other checks it
        _write_whole(path, lambda staged: staged.write_text(text), exclusive=True)
        return
    except FileExistsError:
        theirs = json.loads(path.read_text())
    if theirs != mine:
        differ = sorted(k for k in {*theirs, *mine} if theirs.get(k) != mine.get(k))
        raise ConfigError(
            f"{out} holds the rows of another spec (it differs in {', '.join(differ)}): "
            "give another --out, or remove that directory",
            file=spec.file,
            key="out",
        )


def summarise(table: pd.DataFrame, reference: str | None = None) -> pd.DataFrame:
    """Per robot and controller, over every run, failures counted as the worst:

    - ``runs``; ``failed``: the runs that diverged, lost the reference
      (:func:`~vdcpin.studies.objective.lost_reference`) or raised (no metrics), with
      ``diverged``, ``lost`` and ``raised`` apart; ``failure_rate`` and its Clopper-Pearson
      interval (``failure_low``, ``failure_high``; ``scipy.stats.binomtest``);
    - ``median`` and ``p95`` of the after-transient RMS of :math:`\\|e\\|` (rad), a failed run
      counted as :math:`+\\infty` (so either is infinite when more than half, or 5 %, of the
      runs failed), with percentile-bootstrap intervals (``scipy.stats.bootstrap``, a fixed
      seed: ``median_low`` ...);
    - against ``reference`` (a controller of the table), run by run on the same plants (the
      same robot and case): ``wins`` and ``losses`` (a lower or a higher RMS, failures the
      worst; ties left out), ``win_rate`` and the two-sided sign test's ``sign_p``. Nothing
      against itself, or without a reference.

    Intervals at :data:`CONFIDENCE`.
    """
    worst = table["rms_after"].where(table["failed"].eq(False), np.inf).astype(float)
    frame = table.assign(worst=worst)
    rows = {}
    for (robot, controller), group in frame.groupby(["robot", "controller"], sort=False):
        rows[(robot, controller)] = {
            **_failures(group),
            **_spread(group["worst"].to_numpy()),
            **_paired(frame, robot, controller, reference),
        }
    summary = pd.DataFrame.from_dict(rows, orient="index")
    summary.index = pd.MultiIndex.from_tuples(summary.index, names=["robot", "controller"])
    return summary


def _failures(group: pd.DataFrame) -> dict:
    raised = int(group["error"].notna().sum())
    diverged = int(group["diverged"].eq(True).sum())
    failed = int(group["failed"].eq(True).sum()) + raised
    runs = len(group)
    interval = stats.binomtest(failed, runs).proportion_ci(CONFIDENCE, method="exact")
    return {
        "runs": runs,
        "failed": failed,
        "diverged": diverged,
        "lost": failed - raised - diverged,
        "raised": raised,
        "failure_rate": failed / runs,
        "failure_low": interval.low,
        "failure_high": interval.high,
    }


def _spread(worst: np.ndarray) -> dict:
    out = {}
    for name, q in (("median", 0.5), ("p95", 0.95)):

        def statistic(x, axis=-1, q=q):  # no interpolation: an infinite value stays one
            return np.quantile(x, q, axis=axis, method="inverted_cdf")

        out[name] = float(statistic(worst))
        if worst.size > 1:
            with np.errstate(invalid="ignore"):  # the standard error of infinite values
                ci = stats.bootstrap(
                    (worst,),
                    statistic,
                    confidence_level=CONFIDENCE,
                    n_resamples=RESAMPLES,
                    method="percentile",
                    random_state=np.random.default_rng(0),
                ).confidence_interval
            out[f"{name}_low"], out[f"{name}_high"] = float(ci.low), float(ci.high)
        else:
            out[f"{name}_low"] = out[f"{name}_high"] = np.nan
    return out


def _paired(frame: pd.DataFrame, robot: str, controller: str, reference: str | None) -> dict:
    none = {"wins": np.nan, "losses": np.nan, "win_rate": np.nan, "sign_p": np.nan}
    if reference is None or controller == reference:
        return none
    runs = frame[frame["robot"] == robot]
    ours = runs[runs["controller"] == controller].set_index("case")["worst"]
    theirs = runs[runs["controller"] == reference].set_index("case")["worst"]
    ours, theirs = ours.align(theirs, join="inner")
    wins, losses = int((ours < theirs).sum()), int((ours > theirs).sum())
    if wins + losses == 0:
        return {**none, "wins": wins, "losses": losses}
    return {
        "wins": wins,
        "losses": losses,
        "win_rate": wins / (wins + losses),
        "sign_p": stats.binomtest(wins, wins + losses, 0.5).pvalue,
    }


def _results(spec: SweepSpec, runs: list, client):
    """Each run's row, as the runs end (in order without a client)."""
    if client is None:
        for run in runs:
            yield run_case(spec, *run)
        return
    from distributed import as_completed

    futures = [client.submit(run_case, spec, *run, pure=False) for run in runs]
    for future in as_completed(futures):
        yield future.result()
