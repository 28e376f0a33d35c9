"""Reading a replay back: meshcat's commands, its animation tracks and the robots' object."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import umsgpack

FETCH = r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)'
"""A command in meshcat's own static export."""

LOADER = r"for \(const command of (\[.*?\])\)"
"""The commands of a vdcpin replay page, in the order they are applied."""

ROBOTS = "/meshcat/robots"
"""meshcat node of every run's robot and ghost."""


def replay_commands(html: str) -> list[dict]:
    """The decoded commands of a replay page, or of meshcat's own export, in order."""
    loader = re.search(LOADER, html)
    encoded = json.loads(loader.group(1)) if loader else re.findall(FETCH, html)
    return [umsgpack.unpackb(base64.b64decode(command)) for command in encoded]


def animation_clips(html: str) -> dict[str, dict]:
    """Node path to its animation clip, from the replay's one ``set_animation`` command."""
    (animation,) = [c for c in replay_commands(html) if c["type"] == "set_animation"]
    return {entry["path"]: entry["clip"] for entry in animation["animations"]}


def floats(ext: umsgpack.Ext) -> np.ndarray:
    """A packed float32 array, as meshcat's viewer reads it."""
    assert ext.type == 0x17
    return np.frombuffer(ext.data, dtype=np.float32)


def tracks(clip: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Track name to its key times (in frames) and values, one row per key."""
    result = {}
    for track in clip["tracks"]:
        times, values = floats(track["times"]), floats(track["values"])
        result[track["name"]] = (times, values.reshape(len(times), -1))
    return result


def robots_object(html: str) -> dict:
    """The three.js JSON of the robots' object."""
    (command,) = [
        c for c in replay_commands(html) if c["type"] == "set_object" and c["path"] == ROBOTS
    ]
    return command["object"]
