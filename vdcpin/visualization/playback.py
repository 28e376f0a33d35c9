"""Play runs back in meshcat: the actual robot, the desired motion as a ghost, their tip traces.

Each run (controller name -> :class:`vdcpin.result.Result`) gets the nodes, under meshcat's root
``/meshcat``:

- ``runs/<name>``: the run's base, offset along y so that the runs stand side by side;
- ``robots``: every run's robot at the logged ``q`` and its translucent ghost at ``q_d`` (if
  logged), as one object that carries each mesh once (:mod:`.meshes`); in it the run at
  position ``i`` is the copy ``run<i>_actual`` (``run<i>_desired``), over the run's base;
- ``runs/<name>/traces/actual`` and ``traces/desired``: end-effector paths, lines;
- ``runs/<name>/tip``: a marker on the actual end effector;
- ``runs/<name>/label``: the name (and when the run diverged), over the far side of its motion,
  square to the camera.

One meshcat animation covers every run, so meshcat's controls (Open Controls, Animations) play,
pause and scrub them together. It plays in a loop from the moment the page receives it: meshcat
replays its scene to a browser (or writes it to HTML) animation first, so a single playback
could be over before a large mesh has even loaded.
"""

from __future__ import annotations

import html
import math
from pathlib import Path

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.commands import SetAnimation
from meshcat.transformations import translation_matrix

from ..exceptions import ConfigError
from ..result import Result
from ..robot import Robot
from .geometry import CAPSULE_COLOR, chain_length, end_effector_frame, robot_geometry
from .labels import text_label
from .local_server import ServerLaunch, local_visualizer
from .meshes import Copy, Keyframes, RobotCopies, rgb_int
from .page import legend, replay_page
from .page_server import serve_page

GHOST_COLOR = (0.2, 0.45, 0.95, 0.3)
"""RGBA of the desired-motion ghost (translucent blue)."""

TIP_COLOR = (0.1, 0.75, 0.2, 1.0)
"""RGBA of the end-effector marker (green)."""

TIP_RADIUS = 0.05
"""Radius of the end-effector marker, in widths of the motion (:func:`motion_box`)."""

TRACE_POINTS = 1000
"""Largest number of points of an end-effector trace."""

LABEL_HEIGHT = 0.12
"""Height of a run's name, in widths of the motion (:func:`motion_box`)."""

GAP = 0.3
"""Free space between the boxes of neighbouring runs, in widths of the motion
(:func:`motion_box`)."""

BOX_SAMPLES = 200
"""Largest number of configurations of a run that :func:`motion_box` poses."""

CAMERA_ELEVATION = np.radians(40.0)
"""Angle of the camera above the horizon, rad."""

CAMERA_AZIMUTH = 0.0
"""Angle of the camera about z from the +x axis, rad: square to the row of runs (along y),
which a diagonal view made recede, the nearest cut off."""

CAMERA_FOV = 75.0
"""meshcat's default camera: its vertical field of view, degrees."""

FRAME_FILL = 0.8
"""Share of the window's width (or height) the robots span at the start."""

ROBOTS_NODE = "robots"
"""meshcat node of every run's robot and ghost (one :class:`~.meshes.RobotCopies`)."""


def _node_name(name: str) -> str:
    """``name`` usable as one meshcat path element (no ``/``)."""
    return name.replace("/", "_")


def _checked_motion(robot: Robot, name: str, result: Result) -> dict[str, np.ndarray]:
    """A run's ``t``, ``q`` and, if logged, ``q_d`` as a configuration (N, nq).

    Rows from the first one holding a non-finite value on are left out.

    Raises:
        ConfigError: A signal is missing, has the wrong shape, or ``t`` does not increase.
    """
    model = robot.model
    widths = {"t": None, "q": model.nq, "q_d": model.nv}
    motion = {}
    for key, width in widths.items():
        if key not in result.signals:
            if key == "q_d":
                continue
            raise ConfigError(f"run '{name}' has no signal '{key}'")
        value = np.asarray(result[key], dtype=float)
        shape = (len(value),) if width is None else (len(value), width)
        if value.shape != shape or len(value) == 0:
            wanted = "(N,)" if width is None else f"(N, {width})"
            raise ConfigError(
                f"run '{name}': signal '{key}' has shape {value.shape}, expected {wanted} "
                f"with N >= 1 for robot '{robot.name}'"
            )
        motion[key] = value
    if len({len(value) for value in motion.values()}) != 1:
        raise ConfigError(f"run '{name}': signals {list(motion)} differ in length")
    rows = np.column_stack([value.reshape(len(value), -1) for value in motion.values()])
    finite = np.all(np.isfinite(rows), axis=1)
    end = len(finite) if finite.all() else int(np.argmin(finite))
    if end == 0:
        raise ConfigError(f"run '{name}': its first sample is not finite")
    motion = {key: value[:end] for key, value in motion.items()}
    if np.any(np.diff(motion["t"]) <= 0.0):
        raise ConfigError(f"run '{name}': signal 't' must increase")
    if "q_d" in motion:
        neutral = pin.neutral(model)
        motion["q_d"] = np.array([pin.integrate(model, neutral, q) for q in motion["q_d"]])
    return motion


def _frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Index of the last sample at or before each animation frame, frames ``1/fps`` s apart."""
    frames = np.arange(0.0, t[-1] - t[0] + 0.5 / fps, 1.0 / fps)
    return np.clip(np.searchsorted(t, t[0] + frames, side="right") - 1, 0, len(t) - 1)


def _trace(model: pin.Model, frame: int, configurations: np.ndarray) -> np.ndarray:
    """End-effector positions along ``configurations``, at most :data:`TRACE_POINTS`, m.

    Returns:
        The points, shape (3, M), float32 as meshcat wants them.
    """
    data = model.createData()
    rows = np.unique(np.linspace(0, len(configurations) - 1, TRACE_POINTS).astype(int))
    points = np.empty((3, len(rows)), dtype=np.float32)
    for column, row in enumerate(rows):
        pin.forwardKinematics(model, data, configurations[row])
        points[:, column] = pin.updateFramePlacement(model, data, frame).translation
    return points


def _line(points: np.ndarray, rgba: tuple[float, ...]) -> mg.Line:
    """A polyline through ``points`` (3, M), in m, of colour ``rgba``."""
    return mg.Line(mg.PointsGeometry(points), mg.LineBasicMaterial(color=rgb_int(rgba)))


def _camera_direction() -> np.ndarray:
    """Unit vector from the scene's centre towards the camera."""
    return np.array(
        [
            np.cos(CAMERA_ELEVATION) * np.cos(CAMERA_AZIMUTH),
            np.cos(CAMERA_ELEVATION) * np.sin(CAMERA_AZIMUTH),
            np.sin(CAMERA_ELEVATION),
        ]
    )


def framing_distance(width: float, height: float, aspect: float = 16 / 9) -> float:
    """How far the camera stands so that a scene ``width`` m wide and ``height`` m tall fills
    :data:`FRAME_FILL` of a window of ``aspect`` (meshcat's camera: :data:`CAMERA_FOV`
    vertical), m."""
    vertical = np.tan(np.radians(CAMERA_FOV) / 2)
    horizontal = vertical * aspect
    return max(width / (2 * FRAME_FILL * horizontal), height / (2 * FRAME_FILL * vertical))


def _set_camera(vis: meshcat.Visualizer, target: np.ndarray, distance: float) -> None:
    """Look at ``target`` (m) from ``distance`` (m) along :func:`_camera_direction`."""
    x, y, z = distance * _camera_direction()
    vis["/Cameras/default"].set_transform(translation_matrix(target))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])  # y up


def _label_pose(position: np.ndarray) -> np.ndarray:
    """At ``position`` (m), square to the camera's line of sight (an upright plane seen from
    above reads skewed), its text upright on screen, 4x4."""
    facing = _camera_direction()
    right = np.cross([0.0, 0.0, 1.0], facing)
    right /= np.linalg.norm(right)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, np.cross(facing, right), facing])
    pose[:3, 3] = position
    return pose


def motion_box(robot: Robot, configurations: np.ndarray, data: pin.Data, tip: int) -> np.ndarray:
    """Smallest box that holds every joint origin and the tip (frame ``tip``) along
    ``configurations`` (at most :data:`BOX_SAMPLES` of them), in the run's base frame
    (``data``: the robot's, overwritten).

    Returns:
        Its lower and upper corner, shape (2, 3), m.
    """
    points = []
    for row in np.unique(np.linspace(0, len(configurations) - 1, BOX_SAMPLES).astype(int)):
        points.append(_tip(robot, data, tip, configurations[row]).copy())
        points += [placement.translation.copy() for placement in data.oMi]
    points = np.array(points)
    return np.array([points.min(axis=0), points.max(axis=0)])


_BODIES = (("q", "actual", None), ("q_d", "desired", GHOST_COLOR))
"""Signal, name and colour (``None``: the URDF's) of the robot and of its ghost."""

_TRACE_COLORS = {"q": CAPSULE_COLOR, "q_d": GHOST_COLOR}
"""Colour of the end-effector trace along each signal."""


def run_label(name: str, result: Result) -> str:
    """The text over a run: its name, and when it diverged (its motion stops there)."""
    if result.diverged:
        return f"{name} (diverged at {result.info['diverged_at']:.3g} s)"
    return name


def _draw_run(
    vis: meshcat.Visualizer,
    robot: Robot,
    name: str,
    label: tuple[mg.Mesh, np.ndarray],
    motion: dict[str, np.ndarray],
    data: pin.Data,
    size: float,
) -> None:
    """Label (its mesh and pose), traces and tip marker of run ``name``, the marker at its
    start (``data``: the robot's, for the kinematics), sized for a motion ``size`` m wide."""
    base = f"runs/{_node_name(name)}"
    tip = end_effector_frame(robot)
    vis[f"{base}/label"].set_object(label[0])
    vis[f"{base}/label"].set_transform(label[1])
    vis[f"{base}/tip"].set_object(
        mg.Sphere(TIP_RADIUS * size), mg.MeshLambertMaterial(color=rgb_int(TIP_COLOR))
    )
    vis[f"{base}/tip"].set_transform(translation_matrix(_tip(robot, data, tip, motion["q"][0])))
    for key, part, _ in _BODIES:
        if key in motion:
            trace = _trace(robot.model, tip, motion[key])
            vis[f"{base}/traces/{part}"].set_object(_line(trace, _TRACE_COLORS[key]))


def _tip(robot: Robot, data: pin.Data, frame: int, q: np.ndarray) -> np.ndarray:
    """Position of ``frame`` at configuration ``q``, m (``data``: the robot's, overwritten)."""
    pin.forwardKinematics(robot.model, data, q)
    return pin.updateFramePlacement(robot.model, data, frame).translation


def copy_name(position: int, part: str) -> str:
    """Name of the robot (``part`` "actual") or ghost ("desired") of the run at ``position``
    in :class:`vdcpin.visualization.meshes.RobotCopies`."""
    return f"run{position}_{part}"


def build_scene(
    vis: meshcat.Visualizer, robot: Robot, results: dict[str, Result], *, fps: float = 30.0
) -> None:
    """Draw every run side by side and animate them over their logged time.

    Args:
        vis: The meshcat visualizer (see :mod:`vdcpin.visualization.local_server`).
        robot: The robot of every run.
        results: Controller name to its run: signals ``t`` (s), ``q`` (N, nq) and, optionally,
            ``q_d`` (N, nv, joint coordinates), drawn as the ghost. Rows from the first
            non-finite one on (a diverged run) are left out, and so is a run that diverged
            before its first tick (it has nothing to show).
        fps: Animation frames per second of run time, 1/s; each frame shows the last sample
            at or before its time.

    Raises:
        ConfigError: No run (with a logged tick), a bad ``fps``, or a run's signals do not
            fit the robot.
    """
    if not results:
        raise ConfigError("no run to show")
    results = {name: result for name, result in results.items() if len(result["t"])}
    if not results:
        raise ConfigError("no run to show: every run diverged before its first tick")
    if not (np.isfinite(fps) and fps > 0):
        raise ConfigError(f"fps must be a positive number of frames per second, got {fps!r}")
    motions = {name: _checked_motion(robot, name, result) for name, result in results.items()}
    tip = end_effector_frame(robot)
    data = robot.model.createData()
    # Each run gets the width its motion and its label take, no more: it fills its share.
    # A diverged run's wild motion is left out: it would shrink every other run.
    stayed = [n for n in motions if not results[n].diverged] or list(motions)
    boxes = [
        motion_box(robot, motions[n][key], data, tip)
        for n in stayed
        for key in motions[n]
        if key != "t"
    ]
    box = np.array([np.min(boxes, axis=(0, 1)), np.max(boxes, axis=(0, 1))])
    size = box[1] - box[0]
    scale = max(float(size.max()), 0.1 * chain_length(robot))  # labels and tips sized to it
    labels = {
        name: text_label(run_label(name, results[name]), LABEL_HEIGHT * scale) for name in motions
    }
    # Over the far side of the box: the camera sees it above the robot, never across it.
    label_at = np.array([box[0, 0], box.mean(axis=0)[1], box[1, 2] + LABEL_HEIGHT * scale])
    share = max(size[1], *(label.geometry.width for label in labels.values()))
    spacing = share + GAP * scale
    copies, posed = [], []  # posed: (copy, configurations, frame rows)
    keyframes = Keyframes(fps)
    for position, (name, motion) in enumerate(motions.items()):
        base = f"runs/{_node_name(name)}"
        offset = translation_matrix([0.0, (position - (len(motions) - 1) / 2.0) * spacing, 0.0])
        vis[base].set_transform(offset)
        _draw_run(vis, robot, name, (labels[name], _label_pose(label_at)), motion, data, scale)
        rows = _frame_indices(motion["t"], fps)
        for key, part, color in _BODIES:
            if key in motion:
                copies.append(Copy(copy_name(position, part), offset, color, motion[key][0]))
                posed.append((copies[-1].name, motion[key], rows))
        tip_path = vis[f"{base}/tip"].path.lower()
        for row in rows:
            position = _tip(robot, data, tip, motion["q"][row])
            keyframes.add(tip_path, "", translation_matrix(position))
    robots = RobotCopies(robot.model, robot_geometry(robot), copies)
    vis[ROBOTS_NODE].set_object(robots)
    robots_path = vis[ROBOTS_NODE].path.lower()
    for name, configurations, rows in posed:
        for row in rows:
            for index, pose in robots.placements(configurations[row]).items():
                keyframes.add(robots_path, robots.node(name, index), pose)
    width = (len(motions) - 1) * spacing + share
    seen = np.array([np.sin(CAMERA_ELEVATION), 0.0, np.cos(CAMERA_ELEVATION)])  # on screen
    height = float(seen @ (size + [0.0, 0.0, 1.5 * LABEL_HEIGHT * scale]))
    target = np.array([box.mean(axis=0)[0], 0.0, (box[0, 2] + label_at[2]) / 2.0])
    _set_camera(vis, target, framing_distance(width, height))
    # Stored at the robots' node, meshcat's server replays the animation after them.
    animation = SetAnimation(keyframes, play=True, repetitions=math.inf)  # a loop: module doc
    vis.window.send(_AtPath(animation, robots_path))


class _AtPath:
    """A meshcat command sent as for node ``path`` (``set_animation`` itself says none)."""

    def __init__(self, command: SetAnimation, path: str) -> None:
        self.command = command
        self.path = path

    def lower(self) -> dict:
        """The command, with its path."""
        return {**self.command.lower(), "path": self.path}


def _legend(results: dict[str, Result]) -> str:
    """What each colour of the replay means (the ghost's only where a run has one), and which
    run stands where."""
    order = ", ".join(run_label(name, result) for name, result in results.items())
    ghost = any("q_d" in result.signals for result in results.values())
    entries = [
        ("the robot at the logged q (its URDF colours)", (0.55, 0.55, 0.55, 1.0), False),
        *([("ghost: the desired motion q_d", GHOST_COLOR, False)] if ghost else []),
        ("the tip's path", CAPSULE_COLOR, True),
        *([("the desired tip path", GHOST_COLOR, True)] if ghost else []),
        ("the tip now", TIP_COLOR, False),
    ]
    return legend(entries) + f"<div>left to right: {html.escape(order)}</div>"


def replay_html(
    robot: Robot,
    results: dict[str, Result],
    *,
    fps: float = 30.0,
    server: ServerLaunch | None = None,
) -> str:
    """:func:`build_scene` as one self-contained page: meshcat's viewer and every command,
    a legend, and the time of the frame shown.

    Args:
        robot: The robot of every run.
        results: Controller name to its run, as for :func:`build_scene`.
        fps: Animation frames per second, 1/s.
        server: A meshcat server launched ahead (:func:`launch_local_server`), used and
            stopped; by default one is started now.

    Returns:
        The page's HTML; it opens in a browser without any server, animation controls included.
    """
    with local_visualizer(server) as vis:
        build_scene(vis, robot, results, fps=fps)
        static = vis.static_html()
    shown = {name: result for name, result in results.items() if len(result["t"])}
    start = float(next(iter(shown.values()))["t"][0])
    return replay_page(
        static, title=f"vdcpin replay: {robot.name}", legend_html=_legend(shown), start=start
    )


def write_html(
    robot: Robot, results: dict[str, Result], path: str | Path, *, fps: float = 30.0
) -> Path:
    """Write :func:`replay_html` to a file.

    Args:
        robot: The robot of every run.
        results: Controller name to its run, as for :func:`build_scene`.
        path: The HTML file to write (its directory must exist).
        fps: Animation frames per second, 1/s.

    Returns:
        The path written.
    """
    return save_page(replay_html(robot, results, fps=fps), path)


REPLAY_FILE = "replay.html"
"""Name of the file written when the path given is a directory."""


def save_page(page: str, path: str | Path) -> Path:
    """Write ``page`` (HTML) to ``path``, whose directory must exist; a ``path`` that is a
    directory gets :data:`REPLAY_FILE` in it (as ``cp`` does).

    Raises:
        ConfigError: The file cannot be written; the error names it.
    """
    path = Path(path)
    if path.is_dir():
        path = path / REPLAY_FILE
    if not path.parent.is_dir():
        raise ConfigError(
            f"cannot write the HTML file: no directory {path.parent}", file=str(path)
        )
    try:
        path.write_text(page, encoding="utf-8")
    except OSError as error:
        raise ConfigError(
            f"cannot write the HTML file: {error.strerror}", file=str(path)
        ) from error
    return path


def serve(robot: Robot, results: dict[str, Result], *, fps: float = 30.0) -> str:
    """Serve :func:`replay_html` on 127.0.0.1 (:mod:`.page_server`: the scene is in the page,
    so the robot shows as soon as the page has loaded), until this Python process ends.

    Args:
        robot: The robot of every run.
        results: Controller name to its run, as for :func:`build_scene`.
        fps: Animation frames per second, 1/s.

    Returns:
        The viewer's URL, on 127.0.0.1.
    """
    return serve_page(replay_html(robot, results, fps=fps))
