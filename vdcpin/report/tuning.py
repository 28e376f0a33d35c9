"""``report.html`` of ``vdcpin tune``: the start and the tuned gains on the training and the
held-out motions, the factors found, Optuna's history and every trial."""

from __future__ import annotations

import html
from pathlib import Path

import pandas as pd

from .page import figures, number, settings, table, write_page


def scores(tune: dict) -> str:
    """J of the start and of the best, on both motions, the better of each column marked."""
    rows = [("start", tune["start"]), ("tuned", tune["best"])]
    columns = ("training", "held-out")
    best = {c: min(entry[c] for _, entry in rows) for c in columns}
    return (
        table(
            ["gains", "training J", "held-out J"],
            [[label, *(number(entry[c]) for c in columns)] for label, entry in rows],
            [["", *("best" if entry[c] == best[c] else "" for c in columns)] for _, entry in rows],
        )
        + "<p>J: j / (1 + j) for a run that stays, j the after-transient RMS |e| (rad) plus "
        "the energy and saturation terms; 1 to 2 for a run that failed, the earlier the higher "
        "(lower is better; vdcpin/studies/objective.py).</p>"
    )


def factors(tune: dict) -> str:
    """Each gain's factor on the start, in its searched range."""
    found = tune["best"]["factors"]
    rows = [
        [
            html.escape(entry["gain"]),
            number(float(found[entry["gain"]])),
            f"{entry['low']:g} – {entry['high']:g}",
        ]
        for entry in tune["space"]
    ]
    return table(["gain", "tuned factor", "searched range (log-uniform)"], rows)


def trials_table(trials: pd.DataFrame) -> str:
    """Every trial: its number, state, J, factors (Optuna's ``trials_dataframe``) and, for a
    trial that failed, why."""
    columns = ["number", "state", "value"] + [c for c in trials if c.startswith("params_")]
    headers = ["trial", "state", "J"] + [c.removeprefix("params_") for c in columns[3:]]
    rows = [
        [number(row[c].item() if hasattr(row[c], "item") else row[c]) for c in columns]
        for _, row in trials.iterrows()
    ]
    if "user_attrs_error" in trials:  # a study with a failed trial
        headers.append("error")
        for cells, error in zip(rows, trials["user_attrs_error"], strict=True):
            cells.append(number(error if isinstance(error, str) else None))
    return table(headers, rows)


def write_tuning_report(tune: dict, trials: pd.DataFrame, pngs: list[Path], path: Path) -> Path:
    """Write the page.

    Args:
        tune: ``tune.json``'s document.
        trials: ``trials.csv``, as a table.
        pngs: Figures to embed (Optuna's history).
        path: The HTML file to write.
    """
    study = {
        "robot": tune["robot"],
        "controller": tune["controller"],
        "trials": tune["trials"],
        "gains file": tune["gains_file"],
    }
    sections = [
        ("Study", settings(study)),
        ("Scores", scores(tune)),
        ("Gains", factors(tune)),
        ("History", figures(pngs)),
        ("Trials", trials_table(trials)),
    ]
    title = f"vdcpin tune: {tune['controller']} on {tune['robot']}"
    return write_page(path, title, sections, tune)
