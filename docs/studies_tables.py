"""The tables of docs/studies.md, rendered from the study's data in docs/data/studies/ (a test
keeps the document equal to the rendering).

    docs/studies/run.sh                            # the study: tunes, then sweeps (resumable)
    .venv/bin/python docs/studies_tables.py --collect  # copy its tables into docs/data/studies/
    .venv/bin/python docs/studies_tables.py            # print the tables from the data

The data: each sweep's ``results.parquet`` (every row, with its provenance in the Parquet
metadata: spec, its SHA-256, vdcpin's version and commit) and ``tuning.json`` (each tuning's
``tune.json``: budget, scores, factors, tuned observer, convergence, provenance).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
from pathlib import Path

import pandas as pd

from vdcpin.studies.sweep import SweepSpec, summarise

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data" / "studies"
STUDY = ROOT / "out" / "study"
ROBOTS = ("paper_2dof", "ur5", "panda")
#: The sweeps, as run.sh names them, and their columns' headings.
SWEEPS = {
    "robustness": "tuned, EKF",
    "robustness_default": "default, EKF",
    "robustness_tuned_full_state": "tuned, full state",
    "robustness_full_state": "default, full state",
}
#: The controller every other is compared with, run by run.
REFERENCE = {"ekf": "vdc-ekf", "full": "vdc"}
#: The keys of a tune.json kept.
TUNING_KEYS = (
    "controller",
    "robot",
    "trials",
    "budget",
    "dimensions",
    "trials_per_dimension",
    "start",
    "best",
    "convergence",
    "provenance",
)


def collect() -> None:
    """Copy what run.sh left under out/study/ into docs/data/studies/."""
    DATA.mkdir(parents=True, exist_ok=True)
    for sweep in SWEEPS:
        shutil.copyfile(STUDY / sweep / "results.parquet", DATA / f"{sweep}.parquet")
    tuning = []
    for path in sorted((STUDY / "tune").glob("*/tune.json")):
        made = json.loads(path.read_text())
        tuning.append({key: made.get(key) for key in TUNING_KEYS})
    (DATA / "tuning.json").write_text(json.dumps(tuning, indent=1) + "\n")


def load() -> dict:
    """The study's data: a table per sweep, and the tunings."""
    return {
        "sweeps": {sweep: pd.read_parquet(DATA / f"{sweep}.parquet") for sweep in SWEEPS},
        "tuning": json.loads((DATA / "tuning.json").read_text()),
    }


def _number(x: float) -> str:
    """Three significant digits, thousands separated; infinity as ∞."""
    if math.isinf(x):
        return "∞"
    if x == 0.0:
        return "0"
    decimals = 2 - math.floor(math.log10(abs(x)))
    return f"{round(x, decimals):,.{max(decimals, 0)}f}"


def tuning_table(tuning: list[dict]) -> str:
    """Per controller and robot: the held-out score of the start and of the tuned gains (mean
    J over the held-out plants; failures of 4 in brackets), the budget, the convergence."""
    lines = [
        "| controller | " + " | ".join(ROBOTS) + " |",
        "|---" * (len(ROBOTS) + 1) + "|",
    ]
    by = {(t["robot"], t["controller"]): t for t in tuning}
    order = [*_controllers("robustness"), *_controllers("robustness_tuned_full_state")]
    for controller in (name for name in order if any(name == c for _, c in by)):
        cells = []
        for robot in ROBOTS:
            t = by.get((robot, controller))
            if t is None:
                cells.append("–")
                continue
            start, best = t["start"], t["best"]
            verdict = "levelled" if t["convergence"]["levelled_off"] else "improving"
            cells.append(
                f"{_number(start['held-out'])} ({start['held-out failures']}) → "
                f"{_number(best['held-out'])} ({best['held-out failures']}), "
                f"{t['trials']} trials, {verdict}"
            )
        lines.append(f"| {controller} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _cell(row: pd.Series) -> str:
    """failed / runs [interval] · median [interval] · p95, ×10⁻³ rad."""
    low, high = row["failure_low"], row["failure_high"]
    median = (
        f"{_number(row['median'] * 1e3)} [{_number(row['median_low'] * 1e3)}, "
        f"{_number(row['median_high'] * 1e3)}]"
    )
    return (
        f"{int(row['failed'])}/{int(row['runs'])} [{low:.0%}, {high:.0%}] · {median} · "
        f"{_number(row['p95'] * 1e3)}"
    )


def _paired(row: pd.Series) -> str:
    if pd.isna(row.get("wins")):
        return "reference"
    return f"{int(row['wins'])}–{int(row['losses'])} (p = {row['sign_p']:.2g})"


def _controllers(sweep: str) -> list[str]:
    """The controllers of a sweep, in its spec's order (the same laws in every sweep)."""
    spec = SweepSpec.load(ROOT / "docs" / "studies" / f"{sweep}.yaml")
    return [controller.name for controller in spec.controllers]


def sweep_tables(sweeps: dict[str, pd.DataFrame]) -> str:
    """Per robot, a row per controller and a column per sweep; then the paired comparisons
    against VDC (VDC+EKF on the EKF), per sweep."""
    summaries = {}
    for sweep, table in sweeps.items():
        side = "full" if "full_state" in sweep else "ekf"
        summary = summarise(table, REFERENCE[side])
        summaries[sweep] = summary.rename(index=lambda name: Path(name).stem, level=0)
    names = {sweep: _controllers(sweep) for sweep in SWEEPS}
    laws = [name.removesuffix("+ekf").removesuffix("-ekf") for name in names["robustness"]]
    header = ["| controller | " + " | ".join(SWEEPS.values()) + " |", "|---" * 5 + "|"]
    blocks = []
    for robot in ROBOTS:

        def row(k: int, cell, robot: str = robot) -> str:
            cells = [cell(summaries[sweep].loc[(robot, names[sweep][k])]) for sweep in SWEEPS]
            return f"| {laws[k]} | " + " | ".join(cells) + " |"

        blocks.append(
            "\n".join(
                [
                    f"{robot}: failed / runs [95 % interval] · median [95 % interval] · 95th "
                    "percentile of the after-transient RMS of |e|, ×10⁻³ rad (a failed run "
                    "counts as ∞)",
                    "",
                    *header,
                    *(row(k, _cell) for k in range(len(laws))),
                    "",
                    f"{robot}, run by run against VDC on the same plants: wins–losses (sign test)",
                    "",
                    *header,
                    *(row(k, _paired) for k in range(len(laws))),
                ]
            )
        )
    return "\n\n".join(blocks)


def render(data: dict) -> str:
    """Every table of docs/studies.md's study section."""
    return (
        "Tuning: the held-out score J (mean over 4 held-out plants, failures of 4 in brackets), "
        "start → tuned, the trials and whether the best had levelled off:\n\n"
        + tuning_table(data["tuning"])
        + "\n\n"
        + sweep_tables(data["sweeps"])
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--collect", action="store_true", help="copy out/study/'s tables into the data first"
    )
    if parser.parse_args().collect:
        collect()
    print(render(load()))


if __name__ == "__main__":
    main()
