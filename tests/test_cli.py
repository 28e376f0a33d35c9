"""The command line explains itself: a version, and help on every option."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from vdcpin.apps.cli import build_parser, main
from vdcpin.result import Result


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_option_of_every_command_has_help(name):
    parser = _commands()[name]
    missing = [
        action.option_strings or action.dest
        for action in parser._actions
        if not isinstance(action, argparse._HelpAction) and not (action.help or "").strip()
    ]
    assert not missing, f"vdcpin {name}: no help for {missing}"


def test_the_version_is_printed(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith("vdcpin 0.")


def test_a_choice_that_does_not_exist_is_one_line_naming_the_choices(capsys):
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "--plane", "diagonal"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "invalid choice: 'diagonal' (choose from 'horizontal', 'vertical')" in err


def test_the_command_reference_is_current():
    """docs/commands.md is what the parsers print (python -m vdcpin.apps.reference)."""
    from vdcpin.apps.reference import reference

    written = Path(__file__).parents[1] / "docs" / "commands.md"
    assert written.read_text(encoding="utf-8") == reference()


def _last_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err  # one line, no usage block, no traceback
    return err[0]


@pytest.mark.parametrize("name", sorted(_commands()))
def test_no_command_reads_an_option_from_a_prefix_of_its_name(name):
    assert _commands()[name].allow_abbrev is False


def test_an_option_that_does_not_exist_is_not_taken_for_one_it_begins(capsys):
    with pytest.raises(SystemExit) as info:  # not --plant-dt's "invalid float value: 'mujoco'"
        main(["compare", "--robot", "ur5", "--plant", "mujoco"])
    assert info.value.code == 2
    assert "unrecognized arguments: --plant mujoco" in _last_error_line(capsys)


NONSENSE = [
    *(
        (["compare", "--robot", "ur5", option, value], option)
        for option in ("--duration", "--control-dt", "--plant-dt")
        for value in ("0", "-1", "nan", "inf")
    ),
    *(
        (["compare", "--robot", "ur5", option, value], option)
        for option in ("--after", "--phi-noise", "--dphi-noise")
        for value in ("-1", "nan", "inf")
    ),
    *(
        (["compare", "--robot", "ur5", option, value], option)
        for option in ("--log-every", "--delay")
        for value in ("0", "-3", "1.5")
    ),
    *(
        (["reproduce", option, value], option)
        for option in ("--duration", "--control-dt", "--plant-dt", "--band", "--cutoff-hz")
        for value in ("0", "-1", "nan", "inf")
    ),
    *(
        (["reproduce", option, value], option)
        for option in ("--after", "--initial-estimates", "--adaptation-rate")
        for value in ("-1", "nan", "inf")
    ),
    *((["demo", "--torque", value], "--torque") for value in ("nan", "inf", "-inf")),
    *((["demo", option, "-1"], option) for option in ("--duration", "--dt")),
    *(
        (["bench", option, value], option)
        for option in ("--loop-duration", "--budget", "--rtf-duration")
        for value in ("0", "nan", "inf")
    ),
    (["bench", "--sweep-runs", "0"], "--sweep-runs"),
    *((["bench", "--chains", value], "--chains") for value in ("x", "0", "2,-3")),
    *((["bench", "--loop", value], "--loop") for value in ("ur5", "chainx:vdc", "chain0:vdc")),
    *(
        (["view", "ur5", "--html", "v.html", "--fps", v], "--fps")
        for v in ("1e9", "0", "nan", "inf")
    ),
    *(
        (["view", "ur5", "--html", "v.html", "--duration", v], "--duration")
        for v in ("1e9", "0", "-1", "nan", "inf")
    ),
]


@pytest.mark.parametrize(("arguments", "option"), NONSENSE, ids=[" ".join(a) for a, _ in NONSENSE])
def test_a_nonsense_number_is_one_line_naming_its_option(capsys, arguments, option):
    with pytest.raises(SystemExit) as info:
        main(arguments)
    assert info.value.code == 2
    line = _last_error_line(capsys)
    assert line.startswith(f"vdcpin {arguments[0]}: error: argument {option}: "), line


@pytest.mark.parametrize(
    "arguments",
    [
        ["compare", "--robot", "ur5", "--duration", "1e9"],
        ["compare", "--robot", "ur5", "--duration", "1e9", "--stream"],
        ["reproduce", "--duration", "1e9"],
    ],
    ids=" ".join,
)
def test_a_run_too_long_to_log_is_refused_in_one_line_before_it_starts(
    tmp_path, capsys, arguments
):
    """Today a numpy MemoryError's traceback, the log allocated for 10^12 ticks."""
    assert main([*arguments, "--out", str(tmp_path / "out")]) == 2
    line = _last_error_line(capsys)
    assert "key 'duration': 1e+09 s of" in line and " GB" in line
    assert ("--stream" in line) == (arguments[0] == "compare" and "--stream" not in arguments)
    assert not (tmp_path / "out").exists()  # refused before anything was written


def test_the_html_page_may_go_in_the_out_directory_the_command_makes(tmp_path, capsys):
    out = tmp_path / "new"  # not yet made: compare makes it
    arguments = ["compare", "--robot", "ur5", "--controllers", "pd-gravity", "--duration", "0.1"]
    html = out / "view.html"
    assert main([*arguments, "--out", str(out), "--html", str(html), "--no-interactive"]) == 0
    assert f"wrote {html}" in capsys.readouterr().out
    assert "<!DOCTYPE html>" in html.read_text(encoding="utf-8")


def test_one_controller_is_one_controller(tmp_path, capsys):
    arguments = ["compare", "--robot", "ur5", "--controllers", "pd-gravity", "--duration", "0.1"]
    assert main([*arguments, "--out", str(tmp_path), "--no-replay", "--no-interactive"]) == 0
    assert "ur5: 1 controller, 0.1 s" in capsys.readouterr().out.splitlines()


def _vdcpin(cwd: Path, *arguments: str) -> subprocess.Popen:
    """``vdcpin ARGUMENTS`` in a process of its own, its output unbuffered, as text."""
    return subprocess.Popen(
        [sys.executable, "-m", "vdcpin.apps.cli", *arguments],
        cwd=cwd,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_a_warning_is_one_line_without_its_source(tmp_path):
    """Not ``.../robot.py:430: DefaultElasticityWarning: ...`` and the line of code under it."""
    done = subprocess.run(
        [sys.executable, "-m", "vdcpin.apps.cli", "init-gains", "kinova", "-o", "-"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("vdcpin init-gains: warning: kinova: no elasticity sidecar found")


def test_ctrl_c_ends_a_command_in_one_line_with_status_130(tmp_path):
    process = _vdcpin(tmp_path, "demo", "--duration", "1000")
    for line in process.stdout:  # the step response has begun once the robot is printed
        if "elasticity from" in line:
            break
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    assert err.strip().splitlines() == ["vdcpin demo: interrupted"]


def test_ctrl_c_in_compare_keeps_the_runs_that_finished_readable(tmp_path):
    out = tmp_path / "out"
    process = _vdcpin(
        tmp_path,
        *("compare", "--robot", "ur5", "--controllers", "pd-gravity,vdc-ekf", "--duration", "3"),
        *("--out", str(out), "--no-replay", "--no-interactive"),
    )
    first = out / "run_pd-gravity.npz"
    deadline = time.monotonic() + 600
    while not first.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.2)  # its file written whole
    process.send_signal(signal.SIGINT)
    output, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert err.strip().splitlines()[-1] == "vdcpin compare: interrupted"
    assert "Traceback" not in err
    assert f"kept 1 finished run in {out}" in output
    metrics = json.loads((out / "metrics.json").read_text())
    assert list(metrics["controllers"]) == ["pd-gravity"]
    assert not metrics["controllers"]["pd-gravity"]["diverged"]
    assert Result.load(first)["t"][-1] == pytest.approx(3.0, abs=2e-3)
    assert "pd-gravity" in (out / "table.txt").read_text()
    assert not (out / "run_vdc-ekf.npz").exists()


def test_compare_view_serves_the_replay_until_ctrl_c(tmp_path):
    process = _vdcpin(
        tmp_path,
        *("compare", "--robot", "paper_2dof", "--controllers", "ct", "--duration", "0.1"),
        *("--out", str(tmp_path / "out"), "--no-interactive", "--view"),
    )
    url = None
    for line in process.stdout:
        if "viewer at " in line:
            url = line.split("viewer at ")[1].split()[0]
            break
    assert url is not None and url.startswith("http://127.0.0.1:"), process.communicate()
    time.sleep(1.0)  # the command has had time to end, had it not kept serving
    with urllib.request.urlopen(url, timeout=30) as page:
        assert page.status == 200 and b"<html" in page.read(2000).lower()
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=60)
    assert process.returncode == 0


def test_ctrl_c_while_the_commands_load_is_one_line_with_status_130(tmp_path):
    """The installed command, interrupted while Pinocchio and numba load (seconds)."""
    command = Path(sys.executable).with_name("vdcpin")
    process = subprocess.Popen(
        [str(command), "--version"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert err.decode().strip().splitlines() == ["vdcpin: interrupted"]
