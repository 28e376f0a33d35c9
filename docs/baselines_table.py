"""The comparison table of docs/baselines.md: ``vdcpin compare`` with every default, on each
robot under both holds, kept in docs/data/baselines.json; the table is rendered from it (a test
keeps docs/baselines.md equal to the rendering, and the data's settings equal to compare's
defaults).

    .venv/bin/python docs/baselines_table.py          # run the comparisons, write the data
    .venv/bin/python docs/baselines_table.py --render # print the table from the data
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import asdict, replace
from pathlib import Path

from vdcpin.bandwidth import bandwidth
from vdcpin.comparison import ComparisonSettings, compare
from vdcpin.result import strict_json
from vdcpin.robot import load_robot
from vdcpin.studies.provenance import provenance

DATA = Path(__file__).with_name("data") / "baselines.json"
ROBOTS = ("paper_2dof", "ur5", "panda")
HOLDS = ("zoh", "extrapolated")
CONTROLLERS = (
    "vdc",
    "vdc-ekf",
    "fl",
    "fl+ekf",
    "sp",
    "sp+ekf",
    "torque-pd",
    "torque-pd+ekf",
    "ct-pd-stable",
    "ct-pd-stable+ekf",
    "ct",
    "pd-gravity",
)
DURATION = 5.0


def settings(hold: str) -> ComparisonSettings:
    """The comparison of one column: compare's defaults but the controllers, run length and
    hold."""
    return replace(ComparisonSettings(), controllers=CONTROLLERS, duration=DURATION, hold=hold)


def measure() -> dict:
    """Every run of the table: the RMS after the transient per controller, rad."""
    columns = {}
    for name in ROBOTS:
        robot = load_robot(name)
        for hold in HOLDS:
            report = compare(robot, settings(hold)).report
            columns[f"{name} {hold}"] = {
                controller: None
                if entry["diverged"]
                else math.sqrt(sum(x * x for x in entry["rms_after"]))
                for controller, entry in report["controllers"].items()
            }
        columns[f"{name} bandwidth"] = bandwidth(robot)
    return {
        "settings": {hold: asdict(settings(hold)) for hold in HOLDS},
        "columns": columns,
        "provenance": provenance(),
    }


def _cell(value: float | None) -> str:
    """10⁻⁶ rad to three significant digits, thousands separated; a diverged run says so."""
    if value is None:
        return "diverged"
    x = value * 1e6
    decimals = 2 - math.floor(math.log10(x))
    return f"{round(x, decimals):,.{max(decimals, 0)}f}"


def render(data: dict) -> str:
    """The table of docs/baselines.md: RMS |e| after 1 s, 10⁻⁶ rad."""
    columns = [f"{name} {hold}" for name in ROBOTS for hold in HOLDS]
    lines = [
        "| controller | " + " | ".join(columns) + " |",
        "|---" * (len(columns) + 1) + "|",
    ]
    for controller in CONTROLLERS:
        cells = [_cell(data["columns"][column][controller]) for column in columns]
        lines.append(f"| {controller} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--render", action="store_true", help="print the table from the data")
    if not parser.parse_args().render:
        DATA.write_text(strict_json(measure(), indent=1) + "\n")
    print(render(json.loads(DATA.read_text())))


if __name__ == "__main__":
    main()
