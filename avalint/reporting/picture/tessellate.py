"""Patches -> surface points, normals and (u, v) for the pictures (R15).

The surface is evaluated in one place, ``avalint.format.surface``, for the
pictures and the glTF export alike; this module only chooses how finely a
picture samples it.
"""

from __future__ import annotations

import numpy as np

from avalint.format.surface import EDGE_GRID as EDGE_GRID
from avalint.format.surface import MAX_COORDINATE as MAX_COORDINATE
from avalint.format.surface import Grids as Grids
from avalint.format.surface import bernstein as bernstein
from avalint.format.surface import control_grids as control_grids
from avalint.format.surface import edge_curves as edge_curves
from avalint.format.surface import surface as surface


def resolution_for(patches: int, budget: int = 400_000) -> int:
    """Grid points per patch side: 16 for a few patches, down to 2 (the corners) for many,
    so the quads drawn stay near ``budget`` whatever the file."""
    if patches <= 0:
        return 16
    return int(np.clip(int(np.sqrt(budget / patches)) + 1, 2, 16))
