"""Watching robots and runs in the browser with meshcat, served on 127.0.0.1 only."""

from .playback import build_scene, serve, write_html
from .sweep import joint_sweep

__all__ = ["build_scene", "joint_sweep", "serve", "write_html"]
