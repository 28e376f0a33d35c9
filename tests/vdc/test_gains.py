"""VDC gains: the paper's Table 3 file, defaults, and errors that name file, joint and key."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yaml

import vdcpin
from vdcpin.robot_sources import bundled_robots_dir
from vdcpin.vdc.controller import find_gains
from vdcpin.vdc.gains import default_gains, link_names, load_gains, parse_gains


def test_paper_gains_file_holds_table_3():
    robot = vdcpin.load_robot("paper_2dof")
    gains = load_gains(bundled_robots_dir() / "paper_2dof.gains.yaml", robot)
    j = gains.joints
    table = {  # Table 3 of the paper, joint 1 and joint 2
        "lam": [20, 20],
        "k_p": [350, 200],
        "k_I": [2000, 2000],
        "t_s_lower": [-500, -500],
        "t_s_upper": [500, 500],
        "lam_q": [0.8, 0.5],
        "lam_phi": [20, 10],
        "lam_tau": [0.005, 0.005],
        "k_phi": [200, 100],
        "k_tau": [0.5, 0.5],
    }
    for name, expected in table.items():
        np.testing.assert_array_equal(getattr(j, name), expected, err_msg=name)
    np.testing.assert_array_equal(gains.k_B, [[30] * 6, [20] * 6])
    np.testing.assert_array_equal(gains.rho, 50.0)
    assert (gains.bounds.lower_ratio, gains.bounds.upper_ratio) == (0.6, 1.8)


def test_defaults_follow_the_documented_rules():
    robot = vdcpin.load_robot("ur5")
    gains = default_gains(robot)
    model = robot.model
    mass = pin.crba(model, model.createData(), pin.neutral(model))
    effective = 1.0 / np.linalg.inv(np.triu(mass) + np.triu(mass, 1).T).diagonal()
    c = 0.3 * np.sqrt(robot.stiffness / effective).min() / 20.0  # the table's rates: 20 rad/s
    np.testing.assert_allclose(gains.joints.k_p, 100 * c * effective)
    np.testing.assert_allclose(gains.joints.k_I, 2500 * c**2 * effective)
    np.testing.assert_allclose(gains.joints.t_s_upper, 0.25 * gains.joints.k_I)
    np.testing.assert_allclose(gains.joints.lam_tau, 50 * c / robot.stiffness)
    masses = [model.inertias[j].mass for j in range(1, model.njoints)]
    np.testing.assert_allclose(gains.k_B[:, 0], 3 * c * np.array(masses))


def test_link_names_are_the_urdf_links():
    assert link_names(vdcpin.load_robot("paper_2dof").model) == ["link1", "link2"]


@pytest.mark.parametrize(
    ("document", "message"),
    [
        ({"joints": {"joint9": {"k_p": 1.0}}}, "joint 'joint9'.*no such joint"),
        ({"joints": {"joint1": {"k_q": 1.0}}}, "joint 'joint1'.*key 'k_q'"),
        ({"joints": {"joint2": {"k_p": -1.0}}}, "joint 'joint2'.*key 'k_p'.*positive"),
        ({"joints": {"joint1": {"t_s_lower": 5.0}}}, "joint 'joint1'.*key 't_s_lower'.*negative"),
        ({"joints": {"joint1": {"k_p": "high"}}}, "joint 'joint1'.*key 'k_p'.*number"),
        ({"links": {"link1": {"k_B": [1.0, 2.0]}}}, "key 'k_B'.*list of 6"),
        ({"links": {"link3": {"k_B": 1.0}}}, "link 'link3': no such link"),
        ({"colour": "red"}, "key 'colour'.*unknown key"),
    ],
)
def test_bad_gains_name_the_file_joint_and_key(tmp_path, document, message):
    path = tmp_path / "bad.gains.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(vdcpin.ConfigError, match=message) as info:
        load_gains(path, vdcpin.load_robot("paper_2dof"))
    assert str(path) in str(info.value)


def test_a_gains_file_for_another_robot_is_refused(tmp_path):
    """paper_2dof's gains on another two-joint arm of the same joint names: refused by the
    file's ``robot``; a copy of paper_2dof's URDF (its ``<robot name>``) still reads them."""
    robots = bundled_robots_dir()
    text = (robots / "paper_2dof.urdf").read_text()
    (tmp_path / "copy.urdf").write_text(text)
    (tmp_path / "other.urdf").write_text(text.replace('name="paper_2dof"', 'name="other"', 1))
    elastic = yaml.safe_load((robots / "paper_2dof.elastic.yaml").read_text())
    del elastic["robot"]
    gains = robots / "paper_2dof.gains.yaml"
    copy = vdcpin.load_robot(tmp_path / "copy.urdf", elastic=elastic)
    np.testing.assert_array_equal(load_gains(gains, copy).joints.k_p, [350.0, 200.0])
    with pytest.raises(vdcpin.ConfigError) as info:
        load_gains(gains, vdcpin.load_robot(tmp_path / "other.urdf", elastic=elastic))
    assert str(info.value) == (
        f"{gains}: key 'robot': written for robot 'paper_2dof', not for this one "
        "(other): give this robot's file, or correct the key"
    )


def test_listed_gains_override_defaults_and_the_rest_stay():
    robot = vdcpin.load_robot("paper_2dof")
    gains = parse_gains({"joints": {"joint2": {"k_p": 123.0}}}, robot)
    base = default_gains(robot)
    assert gains.joints.k_p[1] == 123.0
    assert gains.joints.k_p[0] == base.joints.k_p[0]
    np.testing.assert_array_equal(gains.k_B, base.k_B)


def test_a_gains_file_beside_the_urdf_is_found_before_the_defaults(tmp_path):
    robots = bundled_robots_dir()
    for suffix in (".urdf", ".elastic.yaml"):
        (tmp_path / f"my_arm{suffix}").write_text((robots / f"paper_2dof{suffix}").read_text())
    robot = vdcpin.load_robot(tmp_path / "my_arm.urdf")
    np.testing.assert_array_equal(find_gains(robot).joints.k_p, default_gains(robot).joints.k_p)
    assert not np.array_equal(default_gains(robot).joints.k_p, [350.0, 200.0])
    (tmp_path / "my_arm.gains.yaml").write_text((robots / "paper_2dof.gains.yaml").read_text())
    np.testing.assert_array_equal(find_gains(robot).joints.k_p, [350.0, 200.0])  # Table 3


def test_compare_runs_vdc_with_the_gains_file_given(tmp_path, capsys):
    from vdcpin.apps.cli import main

    document = yaml.safe_load((bundled_robots_dir() / "paper_2dof.gains.yaml").read_text())
    document["joints"]["joint1"]["k_pee"] = 1.0
    bad = tmp_path / "typo.gains.yaml"
    bad.write_text(yaml.safe_dump(document))
    arguments = ["compare", "--robot", "paper_2dof", "--controllers", "vdc", "--duration", "0.6"]
    assert main([*arguments, "--gains", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "joint1" in err and "k_pee" in err
    del document["joints"]["joint1"]["k_pee"]
    for joint in ("joint1", "joint2"):  # position errors to decay 20 times slower (eq. 19)
        document["joints"][joint]["lambda"] = 1.0
    soft = tmp_path / "soft.gains.yaml"
    soft.write_text(yaml.safe_dump(document))
    rms = []
    for extra in ([], ["--gains", str(soft)]):
        out = tmp_path / f"out{len(extra)}"
        assert main([*arguments, *extra, "--out", str(out)]) == 0
        report = yaml.safe_load((out / "metrics.json").read_text())
        rms.append(report["controllers"]["vdc"]["rms_after"][0])  # from 0.3 s on
    assert rms[1] > 3.0 * rms[0], rms
