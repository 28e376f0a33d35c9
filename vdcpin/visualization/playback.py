"""Play runs back in meshcat: the actual robot, the desired motion as a ghost, their tip traces.

Each run (controller name -> :class:`vdcpin.result.Result`) gets the nodes, under meshcat's root
``/meshcat``:

- ``runs/<name>``: the run's base, offset along y so that the runs stand side by side;
- ``runs/<name>/actual/visuals/<geometry>``: the robot at the logged ``q``;
- ``runs/<name>/desired/visuals/<geometry>``: a translucent ghost at ``q_d`` (if logged);
- ``runs/<name>/traces/actual`` and ``traces/desired``: end-effector paths, lines;
- ``runs/<name>/tip``: a marker on the actual end effector;
- ``runs/<name>/label``: the name (and when the run diverged), upright behind the robot.

One meshcat animation covers every run, so meshcat's controls (Open Controls, Animations) play,
pause and scrub them together. It plays in a loop from the moment the page receives it: meshcat
replays its scene to a browser (or writes it to HTML) animation first, so a single playback
could be over before a large mesh has even loaded.
"""

from __future__ import annotations

import math
from pathlib import Path, PurePath

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation, AnimationFrameVisualizer
from meshcat.transformations import translation_matrix
from pinocchio.visualize import MeshcatVisualizer
from pinocchio.visualize.meshcat_visualizer import applyScalingOnHomegeneousTransform

from ..exceptions import ConfigError
from ..result import Result
from ..robot import Robot
from .geometry import CAPSULE_COLOR, chain_length, end_effector_frame, robot_geometry
from .labels import text_label
from .local_server import local_visualizer, start_local_server, stop_local_server

GHOST_COLOR = (0.2, 0.45, 0.95, 0.3)
"""RGBA of the desired-motion ghost (translucent blue)."""

TIP_COLOR = (0.1, 0.75, 0.2, 1.0)
"""RGBA of the end-effector marker (green)."""

TIP_RADIUS = 0.05
"""Radius of the end-effector marker, in chain lengths."""

TRACE_POINTS = 1000
"""Largest number of points of an end-effector trace."""

LABEL_HEIGHT = 0.2
"""Height of a run's name, in chain lengths."""

SPACING_PER_REACH = 2.2
"""Distance between the bases of neighbouring runs, in chain lengths."""

CAMERA_ELEVATION = np.radians(40.0)
"""Angle of the camera above the horizon, rad."""

CAMERA_AZIMUTH = np.radians(-35.0)
"""Angle of the camera about z from the +x axis, rad (negative: on the side of -y)."""

CAMERA_FOV = 75.0
"""meshcat's default camera: its vertical field of view, degrees."""

FRAME_FILL = 0.8
"""Share of the window's width (or height) the robots span at the start."""


def _rgb_int(rgba: tuple[float, ...]) -> int:
    """``0xRRGGBB`` of an RGBA tuple in [0, 1]."""
    red, green, blue = (round(255 * c) for c in rgba[:3])
    return (red << 16) | (green << 8) | blue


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
    return mg.Line(mg.PointsGeometry(points), mg.LineBasicMaterial(color=_rgb_int(rgba)))


class _ColladaAsGeometry(MeshcatVisualizer):
    """Pinocchio's visualizer, loading Collada meshes as plain geometry.

    Pinocchio sends a Collada file as a meshcat object that keeps the file's own materials;
    as plain geometry it takes the colour given to ``loadViewerModel``, as the ghost needs.
    """

    def loadMeshFromFile(self, geometry_object: pin.GeometryObject) -> mg.Geometry | None:
        """The mesh of ``geometry_object``; a ``.dae`` file as meshcat geometry."""
        if PurePath(geometry_object.meshPath).suffix.lower() == ".dae":
            return mg.DaeMeshGeometry.from_file(geometry_object.meshPath)
        return super().loadMeshFromFile(geometry_object)


class _Body:
    """One robot drawn in meshcat through Pinocchio's ``MeshcatVisualizer``."""

    def __init__(
        self,
        vis: meshcat.Visualizer,
        robot: Robot,
        geometry: pin.GeometryModel,
        root: str,
        color: tuple[float, ...] | None,
    ) -> None:
        """Load ``geometry`` under node ``root``, in ``color`` (RGBA) or the URDF's colours."""
        visualizer = MeshcatVisualizer if color is None else _ColladaAsGeometry
        self.viewer = visualizer(robot.model, None, geometry)
        self.viewer.initViewer(viewer=vis)
        self.viewer.loadViewerModel(rootNodeName=root, visual_color=color)

    def key(self, frame: AnimationFrameVisualizer, q: np.ndarray) -> None:
        """Pose every geometry at configuration ``q`` in the animation ``frame``."""
        viewer = self.viewer
        pin.forwardKinematics(viewer.model, viewer.data, q)
        pin.updateGeometryPlacements(
            viewer.model, viewer.data, viewer.visual_model, viewer.visual_data
        )
        for index, geometry in enumerate(viewer.visual_model.geometryObjects):
            transform = applyScalingOnHomegeneousTransform(
                viewer.visual_data.oMg[index].homogeneous, geometry.meshScale
            )
            node = viewer.getViewerNodeName(geometry, pin.GeometryType.VISUAL)
            frame[node].set_transform(transform)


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


def _label_pose(reach: float) -> np.ndarray:
    """Upright, behind the base (away from the camera), facing the camera, 4x4."""
    facing = _camera_direction() * [1.0, 1.0, 0.0]
    facing /= np.linalg.norm(facing)
    right = np.cross([0.0, 0.0, 1.0], facing)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, [0.0, 0.0, 1.0], facing])
    pose[:3, 3] = -1.1 * reach * facing + [0.0, 0.0, LABEL_HEIGHT * reach]
    return pose


_BODIES = (("q", "actual", None), ("q_d", "desired", GHOST_COLOR))
"""Signal, node and colour (``None``: the URDF's) of the robot and of its ghost."""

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
    label: str,
    motion: dict[str, np.ndarray],
    geometry: pin.GeometryModel,
) -> dict[str, _Body]:
    """Label, traces, tip marker and robots of run ``name``, posed at its start.

    Returns:
        The robots drawn, by the signal that poses them (``q``, and ``q_d`` if logged).
    """
    base = f"runs/{_node_name(name)}"
    reach = chain_length(robot)
    tip = end_effector_frame(robot)
    vis[f"{base}/label"].set_object(text_label(label, LABEL_HEIGHT * reach))
    vis[f"{base}/label"].set_transform(_label_pose(reach))
    vis[f"{base}/tip"].set_object(
        mg.Sphere(TIP_RADIUS * reach), mg.MeshLambertMaterial(color=_rgb_int(TIP_COLOR))
    )
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, motion["q"][0])
    start = pin.updateFramePlacement(robot.model, data, tip).translation
    vis[f"{base}/tip"].set_transform(translation_matrix(start))
    bodies = {}
    for key, node, color in _BODIES:
        if key not in motion:
            continue
        trace = _trace(robot.model, tip, motion[key])
        vis[f"{base}/traces/{node}"].set_object(_line(trace, _TRACE_COLORS[key]))
        bodies[key] = _Body(vis, robot, geometry, f"{base}/{node}", color)
        bodies[key].viewer.display(motion[key][0])
    return bodies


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
    geometry = robot_geometry(robot)
    tip = end_effector_frame(robot)
    reach = chain_length(robot)
    spacing = SPACING_PER_REACH * reach
    animation = Animation(default_framerate=fps)
    data = robot.model.createData()
    for position, (name, motion) in enumerate(motions.items()):
        base = f"runs/{_node_name(name)}"
        offset = (position - (len(motions) - 1) / 2.0) * spacing
        vis[base].set_transform(translation_matrix([0.0, offset, 0.0]))
        bodies = _draw_run(vis, robot, name, run_label(name, results[name]), motion, geometry)
        for number, row in enumerate(_frame_indices(motion["t"], fps)):
            with animation.at_frame(vis, number) as frame:
                for key, body in bodies.items():
                    body.key(frame, motion[key][row])
                pin.forwardKinematics(robot.model, data, motion["q"][row])
                placement = pin.updateFramePlacement(robot.model, data, tip)
                frame[f"{base}/tip"].set_transform(translation_matrix(placement.translation))
    width = (len(motions) - 1) * spacing + 2.0 * reach
    _set_camera(vis, np.array([0.0, 0.0, 0.3 * reach]), framing_distance(width, 2.0 * reach))
    vis.set_animation(animation, play=True, repetitions=math.inf)  # a loop: see the module doc


def write_html(
    robot: Robot, results: dict[str, Result], path: str | Path, *, fps: float = 30.0
) -> Path:
    """Write :func:`build_scene` as one self-contained HTML file (meshcat's static export).

    The file holds meshcat's viewer script and every drawing command: it opens in a browser
    without any server, animation controls included.

    Args:
        robot: The robot of every run.
        results: Controller name to its run, as for :func:`build_scene`.
        path: The HTML file to write (its directory must exist).
        fps: Animation frames per second, 1/s.

    Returns:
        The path written.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise ConfigError(
            f"cannot write the HTML file: no directory {path.parent}", file=str(path)
        )
    with local_visualizer() as vis:
        build_scene(vis, robot, results, fps=fps)
        html = vis.static_html()
    try:
        path.write_text(html, encoding="utf-8")
    except OSError as error:
        raise ConfigError(
            f"cannot write the HTML file: {error.strerror}", file=str(path)
        ) from error
    return path


def serve(robot: Robot, results: dict[str, Result], *, fps: float = 30.0) -> str:
    """Start a meshcat server on 127.0.0.1 showing :func:`build_scene`.

    The server keeps running, in a subprocess, until this Python process ends.

    Args:
        robot: The robot of every run.
        results: Controller name to its run, as for :func:`build_scene`.
        fps: Animation frames per second, 1/s.

    Returns:
        The viewer's URL, on 127.0.0.1.
    """
    vis = start_local_server()
    try:
        build_scene(vis, robot, results, fps=fps)
    except BaseException:
        stop_local_server(vis)
        raise
    return vis.url()
