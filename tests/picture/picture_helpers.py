"""Models drawn by the picture tests, and PNG bytes back to pixels."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from avalint import dumps
from avalint.format import samples
from avalint.format.model import Model

WHITE = np.array([1.0, 1.0, 1.0], np.float32)


def pixels_of(png: bytes) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of PNG bytes."""
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG" and image.mode == "RGBA"
    return np.asarray(image)


def unit_quad(texture: np.ndarray | None = None) -> Model:
    """One flat patch facing +z: p1 (0, 1, 0) top left, p4 (1, 1, 0) top right, p13 (0, 0, 0)
    bottom left seen from the front; white, so a texture shows its own colors."""
    vertices = np.array([[0, 1, 0], [1, 1, 0], [1, 0, 0], [0, 0, 0]], np.float32)
    patches = samples.patches_for(vertices, [[0, 1, 2, 3]])
    patches.attributes[:, :3] = WHITE
    model = Model(vertices=vertices, patches=patches)
    return model if texture is None else samples.with_textures(model, {0: texture})


def strip(count: int = 2) -> Model:
    """``count`` unit patches side by side in the z = 0 plane, white, sharing their edges."""
    model = samples.grid(count, 1)
    model.patches.attributes[:, :3] = WHITE
    return model


def ava(model: Model) -> bytes:
    return dumps(model)
