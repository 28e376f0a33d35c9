"""A real browser (headless Chromium) opens the exported HTML and shows the robot.

Skipped, saying so, where Chromium is not installed (``apt-get install chromium``; ``.ci/run``
installs it).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from vdcpin.apps.cli import main
from vdcpin.result import Result
from vdcpin.visualization import joint_sweep, serve, write_html

WINDOW = (1024, 768)
"""Browser window, px."""

CONTROLS_BAR_ROWS = 30
"""Rows at the top of the page that meshcat's "Open Controls" bar may cover, px."""


@pytest.fixture
def chromium() -> str:
    """Path of the chromium executable; the test is skipped without it."""
    path = shutil.which("chromium")
    if path is None:
        pytest.skip("chromium is not installed (apt-get install chromium): no browser test")
    return path


def _chromium(chromium: str, html: Path | str, tmp_path: Path, *output: str) -> str:
    """Run headless Chromium on ``html`` (a file, or a URL) for 15 s of virtual time; its
    standard output."""
    profile = tmp_path / "profile"
    profile.mkdir(exist_ok=True)
    command = [
        chromium,
        "--headless",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        f"--user-data-dir={profile}",
        "--virtual-time-budget=15000",
        f"--window-size={WINDOW[0]},{WINDOW[1]}",
        *output,
        html if isinstance(html, str) else html.resolve().as_uri(),
    ]
    return subprocess.run(command, check=True, capture_output=True, timeout=180, text=True).stdout


def screenshot(chromium: str, html: Path | str, tmp_path: Path) -> np.ndarray:
    """What headless Chromium shows of ``html`` (a file, or a URL) after 15 s of virtual time,
    RGB (rows, cols, 3)."""
    png = tmp_path / f"{html.stem if isinstance(html, Path) else 'served'}.png"
    _chromium(chromium, html, tmp_path, f"--screenshot={png}")
    return np.asarray(Image.open(png).convert("RGB")).astype(int)


def shown_time(chromium: str, html: Path | str, tmp_path: Path) -> float:
    """The time the replay's page (a file, or a URL) shows after 15 s of virtual time, s."""
    dom = _chromium(chromium, html, tmp_path, "--dump-dom")
    return float(re.search(r'<div id="vdcpin-time">t = ([-0-9.]+) s</div>', dom).group(1))


def solid(mask: np.ndarray, depth: int = 2) -> np.ndarray:
    """``mask`` eroded ``depth`` times (4-neighbourhood): lines and thin text vanish."""
    for _ in range(depth):
        inner = mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1]
        inner &= mask[1:-1, :-2] & mask[1:-1, 2:]
        mask = np.zeros_like(mask)
        mask[1:-1, 1:-1] = inner
    return mask


def background_fraction(image: np.ndarray) -> float:
    """Share of pixels within 30 (summed over RGB) of their row's median.

    meshcat's background is a vertical gradient, so the row median is the background colour;
    a canvas that did not draw (blank page) has no such gradient to tell apart from.
    """
    median = np.median(image, axis=1, keepdims=True)
    return float((np.abs(image - median).sum(axis=2) < 30).mean())


def assert_meshcat_drew_its_scene(image: np.ndarray) -> None:
    """The page shows meshcat's sky-blue to navy background, not a blank canvas."""
    assert image.shape == (WINDOW[1], WINDOW[0], 3)
    top, bottom = image[CONTROLS_BAR_ROWS:60].mean(axis=(0, 1)), image[-30:].mean(axis=(0, 1))
    assert top[2] > 200 and bottom[2] < 150 and np.all(top > bottom)  # the gradient
    assert 0.5 < background_fraction(image) < 0.99  # background, and something on it


def test_browser_shows_the_capsule_robots(chromium, paper_html, tmp_path):
    image = screenshot(chromium, paper_html, tmp_path)
    assert_meshcat_drew_its_scene(image)
    hsv = np.asarray(Image.fromarray(image.astype(np.uint8)).convert("HSV")).astype(int)
    hue, saturation, value = 360.0 * hsv[..., 0] / 256.0, hsv[..., 1], hsv[..., 2]
    orange = (10.0 < hue) & (hue < 45.0) & (saturation > 90) & (value > 80)  # shaded or lit
    # The capsules' (0.95, 0.5, 0.1) in every pose of the loop: about 2000 px; the orange
    # traces alone, one pixel wide, do not survive the erosion (under 100 px).
    body = solid(orange)
    assert body.sum() > 1000
    columns = np.nonzero(body.any(axis=0))[0]
    span = (columns.max() - columns.min()) / WINDOW[0]
    assert span > 0.5  # the camera frames the runs: measured 0.65; the old distance gave 0.33


HUD = (slice(0, 170), slice(0, 380))
"""Rows and columns of the legend and time, top left, px."""


def test_browser_frames_the_three_kinova_arms_and_plays_them(chromium, kinova_html, tmp_path):
    image = screenshot(chromium, kinova_html, tmp_path)
    assert_meshcat_drew_its_scene(image)
    median = np.median(image, axis=1, keepdims=True)
    drawn = solid(np.abs(image - median).sum(axis=2) > 60)  # the arms and their labels
    drawn[HUD] = False
    drawn[:CONTROLS_BAR_ROWS] = False
    rows, columns = np.nonzero(drawn.any(axis=1))[0], np.nonzero(drawn.any(axis=0))[0]
    # Measured 0.96 of the width (the three arms side by side, seen square to their row) and
    # 0.385-0.47 of the height, with the pose of the frame captured (0.70 and 0.55 from the
    # diagonal).
    assert (columns.max() - columns.min()) / WINDOW[0] > 0.6
    assert (rows.max() - rows.min()) / WINDOW[1] > 0.3
    assert drawn.sum() > 5000  # dark grey links, not only thin lines: measured 96 700 px
    assert 0.0 < shown_time(chromium, kinova_html, tmp_path) < 2.0  # it plays, in run time


def test_browser_shows_the_ur5_meshes_of_vdcpin_view(chromium, tmp_path, capsys):
    html = tmp_path / "ur5.html"
    assert main(["view", "ur5", "--duration", "3", "--html", str(html)]) == 0
    image = screenshot(chromium, html, tmp_path)
    assert_meshcat_drew_its_scene(image)
    below_controls = image[CONTROLS_BAR_ROWS:]
    neutral = below_controls.max(axis=2) - below_controls.min(axis=2) < 40  # grey or black
    # UR5's grey and black links: about 2000 px; the blue background, the green marker and the
    # orange traces are not neutral, and its label adds under 300 px.
    assert solid(neutral).sum() > 1000


def test_browser_shows_the_ur5_meshes_of_the_served_view_framed(chromium, ur5, tmp_path):
    url = serve(ur5, {"ur5": joint_sweep(ur5, 3.0)})
    image = screenshot(chromium, url, tmp_path)
    assert_meshcat_drew_its_scene(image)
    neutral = image.max(axis=2) - image.min(axis=2) < 40  # UR5's grey and black links
    neutral[HUD] = False
    neutral[:CONTROLS_BAR_ROWS] = False
    links = solid(neutral)
    assert links.sum() > 1000  # measured 3800 px (the old served view: none, or 3000)
    rows = np.nonzero(links.any(axis=1))[0]
    # Framed as the --html page: the arm spans 326 rows; meshcat's default camera gave 148.
    assert rows.max() - rows.min() > 0.3 * WINDOW[1]
    assert 0.0 <= shown_time(chromium, url, tmp_path) <= 3.0  # the time and legend shown too


def test_the_checks_reject_a_blank_canvas_and_a_bare_background():
    blank = np.full((WINDOW[1], WINDOW[0], 3), 255)
    with pytest.raises(AssertionError):
        assert_meshcat_drew_its_scene(blank)
    rows = np.linspace(0.0, 1.0, WINDOW[1])[:, None, None]
    sky = (1.0 - rows) * np.array([135, 206, 250]) + rows * np.array([25, 25, 112])
    empty = np.broadcast_to(sky, blank.shape).round().astype(int)  # meshcat's background only
    with pytest.raises(AssertionError):
        assert_meshcat_drew_its_scene(empty)


@pytest.mark.parametrize("robot", ["paper_2dof", "ur5"])
def test_browser_renders_the_comparison_report(chromium, tmp_path, robot):
    """The page opens from the file alone: its tables are drawn (the green-highlighted best
    cells on screen) and so is the framed replay (meshcat's sky-blue background)."""
    from vdcpin.apps.cli import main

    argv = ["compare", "--robot", robot, "--controllers", "vdc-ekf,ct"]
    assert main([*argv, "--duration", "0.3", "--out", str(tmp_path / "out")]) == 0
    image = screenshot(chromium, tmp_path / "out" / "report.html", tmp_path)
    white = (image > 245).all(axis=2)
    assert 0.02 < 1.0 - white.mean() < 0.7  # text, tables and the replay: measured 0.56
    best = (np.abs(image - [0xE6, 0xF4, 0xE6]).sum(axis=2) < 6).sum()
    assert best > 500  # the best cells' background
    sky = (image[..., 2] > 200) & (image[..., 0] < 160) & (image[..., 0] > 100)
    assert sky.sum() > 50_000  # the replay's frame below the metrics: measured 99 000 (ur5)


def test_browser_gives_each_of_six_paper_arms_its_share(chromium, paper_2dof, tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    q_d = np.outer(0.6 * np.sin(np.pi * t), [1.0, -1.0])
    runs = {f"run{k}": Result({"t": t, "q": q_d}) for k in range(6)}  # six of the same
    image = screenshot(chromium, write_html(paper_2dof, runs, tmp_path / "six.html"), tmp_path)
    hsv = np.asarray(Image.fromarray(image.astype(np.uint8)).convert("HSV")).astype(int)
    hue, saturation, value = 360.0 * hsv[..., 0] / 256.0, hsv[..., 1], hsv[..., 2]
    orange = solid((10.0 < hue) & (hue < 45.0) & (saturation > 90) & (value > 80))
    shares = [part.sum() for part in np.array_split(orange, 6, axis=1)]
    # One arm in each sixth of the window, of a size: measured 1740 to 3030 px each (the
    # pose and the perspective vary), the smallest at least 0.57 of the largest. The diagonal
    # row drew them in 150 to 520 px, two sixths empty (the nearest cut off).
    assert min(shares) > 1200 and min(shares) > 0.4 * max(shares)
