"""Tests of ``vdcpin view``: the sweep written as HTML, and its errors."""

from __future__ import annotations

from replay_reading import ROBOTS, animation_clips, tracks

from vdcpin.apps.cli import main


def test_view_writes_the_sweep_as_html(tmp_path, capsys):
    path = tmp_path / "paper_2dof.html"
    assert main(["view", "paper_2dof", "--html", str(path), "--duration", "1"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "paper_2dof: joints joint1, joint2; end effector 'tip'",
        f"wrote {path}",
    ]
    html = path.read_text(encoding="utf-8")
    names = {track.split(".")[0] for track in tracks(animation_clips(html)[ROBOTS])}
    assert names == {"run0_actual_0", "run0_actual_1"}  # a sweep has no desired motion
    legend = html[html.index("<div id='vdcpin-hud'>") :]
    assert "the tip now" in legend and "ghost" not in legend and "desired tip" not in legend


def test_view_takes_a_tip_and_a_sidecar(tmp_path, capsys):
    sidecar = tmp_path / "arm.elastic.yaml"
    sidecar.write_text(
        "defaults: {motor_friction: 0.1}\njoints:\n"
        + "".join(
            f"  panda_joint{i}: {{stiffness: 1.0e4, motor_inertia: 0.5}}\n" for i in range(1, 5)
        )
    )
    path = tmp_path / "panda.html"
    args = [
        "view",
        "panda",
        "--tip",
        "panda_link4",
        "--elastic",
        str(sidecar),
        "--html",
        str(path),
    ]
    assert main(args) == 0
    assert "end effector 'panda_link4'" in capsys.readouterr().out
    assert path.is_file()


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


def test_unknown_robot_exits_with_status_2(capsys):
    assert main(["view", "no_such_robot"]) == 2
    assert "unknown robot 'no_such_robot'" in one_line_error(capsys)


def test_missing_urdf_exits_with_status_2(tmp_path, capsys):
    assert main(["view", str(tmp_path / "missing.urdf")]) == 2
    assert "missing.urdf" in one_line_error(capsys)


def test_bad_sidecar_exits_with_status_2(tmp_path, capsys):
    sidecar = tmp_path / "bad.elastic.yaml"
    sidecar.write_text("joints:\n  no_such_joint: {stiffness: 1.0}\n")
    assert main(["view", "paper_2dof", "--elastic", str(sidecar), "--html", "x.html"]) == 2
    assert "no_such_joint" in one_line_error(capsys)


def test_unwritable_html_exits_with_status_2(tmp_path, capsys):
    assert main(["view", "paper_2dof", "--html", str(tmp_path / "no" / "dir.html")]) == 2
    assert "cannot write the HTML file" in one_line_error(capsys)
