"""Files with known findings for the baseline tests, built from ``avalint.format.samples``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from avalint import dumps
from avalint.format import samples


def clean() -> bytes:
    return dumps(samples.grid(1, 1))


def unused(*positions: float) -> bytes:
    """A one-patch grid with an unused vertex at each of these positions (AVA205 each, in order)."""
    model = samples.grid(1, 1)
    extra = np.array([[p, p, p] for p in positions], np.float32).reshape(-1, 3)
    return dumps(replace(model, vertices=np.vstack([model.vertices, extra]).astype(np.float32)))


def end_id() -> bytes:
    """A clean grid whose end id differs from its header id (AVA105, an error)."""
    return dumps(replace(samples.grid(1, 1), end_id=b"XXXX"))


def open_patch() -> bytes:
    """One patch alone: AVA214 reports its four sides, all at /patches/0."""
    return dumps(samples.grid(1, 1))


def weldable() -> bytes:
    """Two patches, one using a copy of a shared vertex (AVA206), under a bone that leaves
    four used vertices unassigned (AVA505 x4, after the copy). Welding removes the copy and
    renumbers those four."""
    model = samples.grid(2, 1)
    vertices = model.vertices[[0, 1, 1, 2, 3, 4, 5]].astype(np.float32)
    renumber = np.array([0, 1, 3, 4, 5, 6])
    corners = renumber[model.patches.corners]
    corners[1][corners[1] == 1] = 2
    welded = replace(model, vertices=vertices, patches=samples.patches_for(vertices, corners))
    welded.bones = samples.bones_covering(3, 1)
    return dumps(welded)


def write(path: Path, data: bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def entries(path: Path) -> list[dict]:
    return json.loads(path.read_text())["entries"]


def avalint(*args, cwd) -> subprocess.CompletedProcess:
    """``python -m avalint ARGS`` as a real process."""
    environment = {k: v for k, v in os.environ.items() if not k.startswith(("AVALINT_", "NO_COLOR", "FORCE_COLOR"))}
    return subprocess.run(
        [sys.executable, "-m", "avalint", *map(str, args)], cwd=cwd, capture_output=True, env=environment, timeout=300,
    )


def negative(*where: tuple[int, str]) -> bytes:
    """A two-patch grid with these (patch, attribute) set below zero (AVA403 each)."""
    from avalint.format.codec.layout import ATTRIBUTE_INDEX

    model = samples.grid(2, 1)
    for patch, name in where:
        model.patches.attributes[patch, ATTRIBUTE_INDEX[name]] = -1.0
    return dumps(model)
