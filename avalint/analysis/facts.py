"""Shared geometric analyses of one model, computed once however many rules use them.

``Facts(model, options)`` is what ``ctx.facts`` holds. Every analysis is a lazily
cached numpy computation over all patches, edges or vertices at once; nothing
here loops in Python over the elements of a clean large file. A small model
(``SMALL_PATCHES``) is first checked for having nothing to report on Python
lists and a few whole-model comparisons: there a numpy call on a handful of
elements costs more than the loop. Large temporaries are made in slices through
small reused buffers where the result allows it.

Decisions the rules rely on (SPEC §2 is silent on them):

- Tolerances are relative to the diagonal of the bounding box of the *finite*
  vertex positions. A diagonal of 0 (no finite vertex, or all of them at one
  point) makes the absolute tolerance 0: only exact equality passes.
- Edge analysis (R9, AVA211–AVA214) takes every patch whose four corners are
  valid indices. An edge from a vertex to itself (a collapsed edge, as in a quad
  folded into a triangle) is skipped; a patch that would use the same unordered
  vertex pair twice (two distinct corners, or a fold across its diagonal) is
  left out of the edge analysis altogether, so it cannot share an edge with
  itself. AVA203 reports such patches.
- Non-finite coordinates are AVA202's: they never make vertices coincide and
  never make a crack.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar, overload

import numpy as np

from avalint.core.wording import quoted_name
from avalint.format import codes
from avalint.format.codec import layout as L

_EDGE_START = np.array([a for a, _ in L.EDGE_CORNERS])
_EDGE_END = np.array([b for _, b in L.EDGE_CORNERS])
EDGE_INTERIOR = np.array(L.EDGE_INTERIOR)  # (4, 2) control indices, in walking order (R9)
_INTERIOR32 = EDGE_INTERIOR.astype(np.int32)

# Cells of the coincidence grid are never finer than 2**-20 of the diagonal,
# so three cell coordinates (21 bits each) pack into one int64 key.
_CELL_BITS = 20
_SHIFT_BITS = 2
_SHIFTS = 1 << _SHIFT_BITS  # grids shifted along the main diagonal, a quarter cell apart
_STEP_FLOOR = 2.0 ** -(_CELL_BITS + 2)  # the shift step: a quarter of the finest cell
# The coincidence search compares at most this many pairs per vertex (plus a
# constant): a crafted crowd of nearby vertices cannot make it quadratic.
PAIRS_PER_VERTEX = 64
PAIRS_CONSTANT = 1 << 20


_T = TypeVar("_T")


class cached(Generic[_T]):
    """``functools.cached_property`` without its lock: the value is written into the instance's
    ``__dict__``, where later lookups find it before this (non-data) descriptor.

    Python 3.11's ``cached_property`` takes an ``RLock`` on every first access, which
    costs more than many of the analyses of a small model; an analysis computed twice
    by two threads gives the same value, so nothing needs the lock.
    """

    def __init__(self, func: Callable[[Any], _T]) -> None:
        self.func = func
        self.name = func.__name__
        self.__doc__ = func.__doc__

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, instance: None, owner: type | None = None) -> cached[_T]: ...
    @overload
    def __get__(self, instance: object, owner: type | None = None) -> _T: ...
    def __get__(self, instance: object | None, owner: type | None = None) -> _T | cached[_T]:
        if instance is None:
            return self
        value = instance.__dict__[self.name] = self.func(instance)
        return value


def vertex_offsets(model, indices: np.ndarray) -> np.ndarray | None:
    """Where vertices ``indices`` (in range) stand in the file, as ``pointer.locate`` finds
    ``/vertices/N``, all at once (int64); None without a layout."""
    layout = model.layout
    base = None if layout is None else layout.vertices_offset
    if base is None:
        return None
    return base + L.VERTEX_SIZE * indices.astype(np.int64)


def attribute_offsets(model, patches: np.ndarray, columns: np.ndarray) -> np.ndarray | None:
    """Where attribute ``columns[i]`` of patch ``patches[i]`` stands in the file, as ``pointer.locate`` finds
    ``/patches/P/attributes/NAME``, all at once (int64); None without a layout of every patch."""
    layout = model.layout
    if layout is None or len(layout.patch_offsets) != len(model.patches):
        return None
    base = layout.patch_offsets[patches].astype(np.int64) + L.PATCH_FIELD_OFFSETS["attributes"]
    return base + L.ATTRIBUTE_SIZE * columns.astype(np.int64)


def format_number(value: float) -> str:
    return f"{float(value):.9g}"


def format_point(point) -> str:
    return "(" + ", ".join(format_number(c) for c in np.asarray(point).reshape(-1)) + ")"


def all_finite(array: np.ndarray) -> bool:
    """No NaN or infinity anywhere in a float array.

    The minimum and the maximum are finite exactly when every value is (both
    reductions propagate NaN): two passes without a temporary, faster than one
    float64 sum. A small array is tested value by value.
    """
    if array.size <= _SMALL:
        return bool(np.isfinite(array).all())
    return math.isfinite(array.min()) and math.isfinite(array.max())  # a NaN is the minimum and the maximum


_SMALL = 4096  # values: up to this many, all_finite tests them one by one


def repack_losses(texture) -> frozenset[str]:
    """What re-packing ``texture`` from its ``pixels`` would change besides the packing (R10–R12).

    Empty when the pixels are all the stored chunk says: then a re-pack keeps the
    content (AVA302, AVA307, and AVA301 when the continuous-stream reading fills
    the texture exactly). Otherwise the codes of what would be lost or made up:
    AVA303 (missing bytes padded with zero), AVA304 (slack dropped), AVA301 (an
    overrun clipped at its row end, with no reading that fills the texture), and
    "undecoded" when there are no pixels to re-pack from (AVA305, AVA306, or a
    chunk that can never fill the texture, R12).
    """
    if not texture.stored:
        return frozenset()
    if not texture.has_pixels:
        return frozenset({"undecoded"})
    scan = texture.scan
    if scan.stream_exact:
        return frozenset()
    losses = set()
    if len(scan.overruns):
        losses.add(codes.RLE_OVERRUN.code)
    if scan.truncated_offset is not None:
        losses.add(codes.RLE_TRUNCATED.code)
    if scan.slack:
        losses.add(codes.RLE_SLACK.code)
    return frozenset(losses)


# An edge key with its position in the low bits must stay below 2**_KEY_BITS (Facts._sorted_keys);
# the low 32 bits of an int64 are its first int32 on a little-endian machine.
_KEY_BITS = 63
_COMBINED_FROM = 1 << 12  # edges: from this many, their keys carry their positions
_LOW_WORD = 0 if sys.byteorder == "little" else 1

# Up to this many patches, the checks that find nothing on a clean model loop over Python lists
# (``Facts.small``): on a few elements a numpy call costs more than the whole loop.
SMALL_PATCHES = 32

# Shared edges compared per slice (SharedEdges.distance), to bound temporaries.
_PAIRS_AT_ONCE = 1 << 14


def _point_records(points: np.ndarray) -> np.ndarray:
    """(K, 3) points as K records of 3 coordinates, for ``_take_points``."""
    points = np.ascontiguousarray(points)
    return points.view(np.dtype((np.void, 3 * points.itemsize))).reshape(-1)


def _take_points(records: np.ndarray, rows: np.ndarray, dtype) -> np.ndarray:
    """``points[rows]`` (shape ``rows.shape + (3,)``): one record a point is about twice
    as fast as numpy's fancy indexing of rows."""
    return records.take(rows).view(dtype).reshape(*rows.shape, 3)


def column_extremes(array: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(minimum, maximum) of each column of a non-empty 2-D array, NaN where a column holds one.

    The same as ``min(axis=0)``/``max(axis=0)``, several times faster on narrow
    columns: those reduce a few values per row, these whole blocks of rows at once.
    """
    rows, width = array.shape
    group = max(1, _BLOCK // width)  # rows reduced together, as one wide row
    whole = rows - rows % group
    if not whole:
        return array.min(axis=0), array.max(axis=0)
    blocks, rest = array[:whole].reshape(-1, group * width), array[whole:]
    extremes = []
    for reduce in (np.minimum, np.maximum):
        extreme = reduce.reduce(reduce.reduce(blocks, axis=0).reshape(group, width), axis=0)
        extremes.append(reduce(extreme, reduce.reduce(rest, axis=0)) if len(rest) else extreme)
    return extremes[0], extremes[1]


_BLOCK = 256  # values per wide row in column_extremes


def _tolerance(relative: float, diagonal: float) -> float:
    relative = float(relative)
    if not math.isfinite(relative) or relative <= 0.0:
        return 0.0
    return relative * diagonal


@dataclass(frozen=True)
class EdgeTable:
    """Every edge of the patches in edge analysis, sorted by unordered vertex pair (R9).

    ``entry`` lists edge ids (4·patch + side) so that the ids of one vertex pair
    are adjacent, in ascending order; ``group_start``/``group_size`` describe
    those runs. ``edge_start``/``edge_end`` give, by edge id, the vertices an
    edge is walked from and to. ``patch``, ``side``, ``start`` and ``end`` are
    the same facts per sorted position, gathered on first use.
    """

    entry: np.ndarray
    edge_start: np.ndarray
    edge_end: np.ndarray
    group_start: np.ndarray
    group_size: np.ndarray

    def __len__(self) -> int:
        return len(self.entry)

    @cached
    def patch(self) -> np.ndarray:
        return self.entry >> 2

    @cached
    def side(self) -> np.ndarray:
        return self.entry & 3

    @cached
    def start(self) -> np.ndarray:
        return self.edge_start[self.entry]

    @cached
    def end(self) -> np.ndarray:
        return self.edge_end[self.entry]

    @property
    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """(first, second) sorted positions of every edge shared by exactly two patches (not kept)."""
        first = self.group_start[self.group_size == 2]
        return first, first + 1

    @cached
    def boundary(self) -> np.ndarray:
        """Sorted positions of the edges used by one patch only."""
        return self.group_start[self.group_size == 1]

    @cached
    def non_manifold(self) -> np.ndarray:
        """Group numbers of the edges used by more than two patches."""
        return (self.group_size > 2).nonzero()[0]


class SharedEdges:
    """The edges shared by exactly two patches, with their R9 comparison.

    ``first``/``second`` are the patches (first < second), ``first_side``/
    ``second_side`` the edge numbers, ``same_direction`` True when both walk the
    edge from the same vertex (AVA213), ``distance`` (M, 2) the distance between
    corresponding interior points in the matching order (NaN when one is not
    finite), ``start``/``end`` the vertices as the first patch walks the edge.
    Each is worked out on first use from the two edge ids of every pair.

    ``unequal`` lists the pairs whose distance is not 0 for certain: those whose
    corresponding interior points are not all equal in float32 (all pairs when a
    control point is not finite, where equal infinities are NaN apart). Only
    these are measured; on a clean model the list is empty and ``distance`` is
    never needed.
    """

    def __init__(
        self,
        first_edge: np.ndarray,
        second_edge: np.ndarray,
        table: EdgeTable,
        controls: np.ndarray,
        *,
        finite: bool,
        small: bool,
    ) -> None:
        self.first_edge, self.second_edge = first_edge, second_edge
        self._table = table
        self._controls = controls
        self._points = controls.reshape(-1, 3)
        self._finite = finite  # every control point is finite
        self._small = small  # few patches: a table of every edge's points costs less than the index arithmetic

    def __len__(self) -> int:
        return len(self.first_edge)

    @cached
    def first(self) -> np.ndarray:
        return self.first_edge >> 2

    @cached
    def second(self) -> np.ndarray:
        return self.second_edge >> 2

    @cached
    def first_side(self) -> np.ndarray:
        return (self.first_edge & 3).astype(np.int8)

    @cached
    def second_side(self) -> np.ndarray:
        return (self.second_edge & 3).astype(np.int8)

    @cached
    def start(self) -> np.ndarray:
        return self._table.edge_start[self.first_edge]

    @cached
    def end(self) -> np.ndarray:
        return self._table.edge_end[self.first_edge]

    @cached
    def same_direction(self) -> np.ndarray:
        return self.start == self._table.edge_start[self.second_edge]

    def _interior_points(self, part: slice | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The (m, 2, 3) interior points of the first and of the second edge of the pairs ``part``, the
        second's in the order that matches the first's (R9: reversed when they walk the edge oppositely)."""
        records = _point_records(self._points)
        first, second = self.first_edge[part], self.second_edge[part]
        # Rows of the flattened (P·12, 3) control array: 3·edge id + a per-side offset (see _SIDE_ROWS).
        matched = (second & 3) | (self.same_direction[part].view(np.int8) << 2)
        first_rows = _SIDE_ROWS.take((first & 3) | 4).view(np.int32).reshape(-1, 2)
        first_rows += (first * 3)[:, None]
        second_rows = _SIDE_ROWS.take(matched).view(np.int32).reshape(-1, 2)
        second_rows += (second * 3)[:, None]
        dtype = self._points.dtype
        return _take_points(records, first_rows, dtype), _take_points(records, second_rows, dtype)

    def _all_interior_points(self) -> tuple[np.ndarray, np.ndarray]:
        """``_interior_points`` of every pair, from a table of every edge's interior points: a few calls
        on a small model, where the index arithmetic costs more than the table."""
        by_edge = interior_by_edge(self._controls)
        first, second = by_edge[self.first_edge], by_edge[self.second_edge]
        return first, np.where(self.same_direction[:, None, None], second, second[:, ::-1])

    @cached
    def unequal(self) -> np.ndarray:
        """Positions of the pairs whose distance may be other than 0 (see the class docstring)."""
        if not self._finite:
            return np.arange(len(self), dtype=np.intp)
        if self._small:
            first, second = self._all_interior_points()
            return (first != second).reshape(len(first), 6).any(axis=1).nonzero()[0]
        found = []
        # In slices of _PAIRS_AT_ONCE pairs: the temporaries stay a few hundred KB, reused from slice to slice.
        for begin in range(0, len(self), _PAIRS_AT_ONCE):
            first, second = self._interior_points(slice(begin, begin + _PAIRS_AT_ONCE))
            differ = first != second
            if differ.any():
                found.append(differ.reshape(len(differ), 6).any(axis=1).nonzero()[0] + begin)
        return np.concatenate(found) if found else np.zeros(0, np.intp)

    @cached
    def distance(self) -> np.ndarray:
        distance = np.zeros((len(self), 2), np.float64)
        unequal = self.unequal
        for begin in range(0, len(unequal), _PAIRS_AT_ONCE):
            pairs = unequal[begin : begin + _PAIRS_AT_ONCE]
            first, second = self._interior_points(pairs)
            with np.errstate(invalid="ignore", over="ignore"):
                # In float64: the float32 difference of ±3e38 overflows to inf, which
                # would read as non-finite and hide the widest crack of all.
                difference = np.subtract(first, second, dtype=np.float64)
                distance[pairs] = np.sqrt(np.einsum("mki,mki->mk", difference, difference))
        return distance


def interior_by_edge(controls: np.ndarray) -> np.ndarray:
    """(4·P, 2, 3): the two interior control points of every edge, by edge id, in walking order (R9)."""
    return controls.take(_INTERIOR_COLUMNS, axis=1).reshape(-1, 2, 3)


# By side, then by direction, the offsets of an edge's two interior rows from 3·edge id, as one int64 record:
# 12·patch + EDGE_INTERIOR[side] = 3·(4·patch + side) + EDGE_INTERIOR[side] - 3·side. Entries 0-3 list the
# points in reverse order (the second edge of a pair walked oppositely), 4-7 in walking order.
_INTERIOR_COLUMNS = _INTERIOR32.reshape(-1)  # each side's two interior control points, side after side
_SIDE_OFFSETS = _INTERIOR32 - 3 * np.arange(4, dtype=np.int32)[:, None]
_SIDE_ROWS = np.ascontiguousarray(np.concatenate([_SIDE_OFFSETS[:, ::-1], _SIDE_OFFSETS])).view(np.int64).reshape(-1)


# A cell holding more points than this is searched for identical positions first.
CROWD = 16


def _merge_crowds(points: np.ndarray, order: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Identical points of the crowded cells merged: (the points kept, each point's place among them), or None.

    ``order`` sorts the points by cell (ascending index within a cell) and
    ``starts`` marks where each cell begins in that order. Of each set of
    identical points in a cell of more than ``CROWD`` points only the lowest is
    kept; being at one position, the others are within tolerance of exactly
    what it is. None when nothing is merged.
    """
    run = np.cumsum(starts) - 1
    crowd = np.bincount(run)[run] > CROWD
    if not crowd.any():
        return None
    members = order[crowd]
    coordinates = points[members]
    # By position, then by index: the first of each set of identical points is its lowest.
    by_position = np.lexsort((members, coordinates[:, 2], coordinates[:, 1], coordinates[:, 0]))
    members, coordinates = members[by_position], coordinates[by_position]
    new = np.ones(len(members), bool)
    new[1:] = (coordinates[1:] != coordinates[:-1]).any(axis=1)
    representative = np.arange(len(points))
    representative[members] = members[np.maximum.accumulate(np.where(new, np.arange(len(members)), 0))]
    keep = representative == np.arange(len(points))
    if keep.all():
        return None  # a crowd of distinct positions: the pair budget bounds it
    return keep.nonzero()[0], (np.cumsum(keep) - 1)[representative]


def _fine_cells(points: np.ndarray, low: np.ndarray, step: float) -> np.ndarray:
    """(N, 3) int32: each point's cell of side ``step`` (>= 0: ``low`` is at most every point). The cells are
    below 2**22 (``_STEP_FLOOR``); computed in float64, whatever the points' type, in one small buffer."""
    fine = np.empty(points.shape, np.int32)
    buffer = np.empty((min(len(points), _ROWS_AT_ONCE), 3), np.float64)
    for begin in range(0, len(points), _ROWS_AT_ONCE):
        rows = slice(begin, begin + _ROWS_AT_ONCE)
        cells = buffer[: len(fine[rows])]
        np.subtract(points[rows], low, out=cells)
        cells /= step
        np.floor(cells, out=cells)
        fine[rows] = cells
    return fine


_ROWS_AT_ONCE = 1 << 14  # rows of a temporary computed at once: it stays in cache and is allocated once


def _grid_key(fine: np.ndarray, shift: int, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """``out``, filled with each point's cell in the grid shifted by ``shift``·s: the cells (fine + shift) //
    _SHIFTS of the three axes packed into one int64 (below 2**21 each), with two buffers of N."""
    np.add(fine[:, 0], shift, out=out)
    out >>= _SHIFT_BITS
    for axis in (1, 2):
        out <<= _CELL_BITS + 1
        np.add(fine[:, axis], shift, out=scratch)
        scratch >>= _SHIFT_BITS
        out |= scratch
    return out


_FEW_CELLS = 16  # shared cells of a grid found by comparing each vertex's cell with each of them

# Up to this many finite vertices, AVA206 compares every pair (the grids cost more).
ALL_PAIRS = 64


def _all_pairs_lowest(points: np.ndarray, index: np.ndarray, tolerance: float) -> np.ndarray:
    """For each of a few points, the lowest of ``index`` among the points within tolerance of it."""
    difference = points[:, None, :] - points[None, :, :]
    near = np.sqrt(np.einsum("ijk,ijk->ij", difference, difference)) <= tolerance
    return index[near.argmax(axis=0)]  # near[j, j]: the first True is the lowest


def all_distinct(key: np.ndarray) -> bool:
    """No two equal values in ``key`` (a plain sort: several times faster than the stable argsort)."""
    ordered = np.sort(key)
    return not bool((ordered[1:] == ordered[:-1]).any())


@dataclass(frozen=True)
class BoneVertices:
    """Every bone's vertex list as one table, in file order (one row a listed index).

    ``bone`` is the owner's index, ``position`` the row's place in its bone's
    list, ``vertex`` the index as stored and ``valid`` whether it names a
    vertex of the file. Built with one concatenate, so a model with 100 000
    bones costs one pass, not one array operation a bone.
    """

    bone: np.ndarray
    position: np.ndarray
    vertex: np.ndarray
    valid: np.ndarray


def _no_bone_vertices() -> BoneVertices:
    empty = np.zeros(0, np.int32)
    empty.flags.writeable = False  # one table shared by every model without bone vertices
    valid = np.zeros(0, bool)
    valid.flags.writeable = False
    return BoneVertices(empty, empty, empty, valid)


_NO_BONE_VERTICES = _no_bone_vertices()


class Facts:
    """Lazily cached analyses of ``model`` under ``options`` (see the module docstring)."""

    def __init__(self, model, options) -> None:
        self.model = model
        self.options = options

    # -- vertices and corners --------------------------------------------------
    @property
    def vertex_count(self) -> int:
        return len(self.model.vertices)

    @cached
    def corners(self) -> np.ndarray:
        """(P, 4) int64 corner indices."""
        return np.asarray(self.model.patches.corners, np.int64).reshape(-1, 4)

    @property
    def small(self) -> bool:
        """Few enough patches that the checks of a clean model are cheaper on Python lists (``SMALL_PATCHES``)."""
        return len(self.model.patches.corners) <= SMALL_PATCHES

    @cached
    def corner_lists(self) -> list[list[int]]:
        """The corners as Python lists of four ints, for the checks of a small model."""
        return self.model.patches.corners.tolist()

    @cached
    def corner_values(self) -> list[int]:
        """Every corner index as one Python list, for the checks of a small model."""
        return self.model.patches.corners.ravel().tolist()

    @cached
    def all_corners_valid(self) -> bool:
        """Every corner of every patch is a valid index (the common case, checked cheaply)."""
        corners = self.model.patches.corners
        if not len(corners):
            return True
        if self.small:
            low, high = min(self.corner_values), max(self.corner_values)
        else:
            low, high = int(corners.min()), int(corners.max())
        return low >= 0 and high < self.vertex_count

    @cached
    def corner_valid(self) -> np.ndarray:
        """(P, 4): the corner is a vertex index, 0 <= index < N (AVA201 otherwise)."""
        if self.all_corners_valid:
            return np.ones(self.corners.shape, bool)
        return (self.corners >= 0) & (self.corners < self.vertex_count)

    @cached
    def patch_valid(self) -> np.ndarray:
        """(P,): all four corners are valid indices."""
        if self.all_corners_valid:
            return np.ones(len(self.corners), bool)
        return np.all(self.corner_valid, axis=1)

    @cached
    def patch_distinct(self) -> np.ndarray:
        """(P,): the four corner indices are pairwise distinct (AVA203 otherwise)."""
        # Six comparisons of columns: several times faster than sorting each row of four.
        corners = self.model.patches.corners
        distinct = corners[:, 0] != corners[:, 1]
        for i, j in ((0, 2), (0, 3), (1, 2), (1, 3), (2, 3)):
            distinct &= corners[:, i] != corners[:, j]
        return distinct

    @cached
    def all_patches_distinct(self) -> bool:
        """Every patch has four distinct corner indices (the common case)."""
        if self.small:
            return all(len(set(corners)) == 4 for corners in self.corner_lists)
        return bool(self.patch_distinct.all())

    @cached
    def vertices_finite(self) -> bool:
        """Every coordinate of every vertex is finite (the common case): the extremes of each coordinate
        are, which also give the bounding box."""
        extremes = self.vertex_extremes
        return extremes is None or all(map(math.isfinite, extremes[0].tolist() + extremes[1].tolist()))

    @cached
    def vertex_finite(self) -> np.ndarray:
        """(N,): all three coordinates are finite."""
        vertices = self.model.vertices
        if self.vertices_finite:
            return np.ones(len(vertices), bool)
        return np.isfinite(vertices).all(axis=1)

    @cached
    def vertex_used(self) -> np.ndarray:
        """(N,): some valid patch corner is this vertex (bone references do not count)."""
        used = np.zeros(self.vertex_count, bool)
        corners = self.model.patches.corners
        used[corners.reshape(-1) if self.all_corners_valid else corners[self.corner_valid]] = True
        return used

    @cached
    def all_vertices_used(self) -> bool:
        """Every vertex is a corner of some patch (AVA205 otherwise; the common case)."""
        if self.small and self.all_corners_valid:
            return len(set(self.corner_values)) == self.vertex_count
        return bool(self.vertex_used.all())

    @cached
    def bone_vertices(self) -> BoneVertices:
        """The bones' vertex lists as one table (AVA502–AVA505 and the weld of AVA206 read it)."""
        bones = self.model.bones
        counts = np.fromiter((len(bone.vertices) for bone in bones), np.int64, len(bones)) if bones else None
        total = 0 if counts is None else int(counts.sum())
        if counts is None or total == 0:
            return _NO_BONE_VERTICES
        # int32 (the file's own type for the indices, and < 2**31 rows for any file): half the memory of int64.
        vertex = np.concatenate([bone.vertices for bone in bones])
        bone = np.repeat(np.arange(len(bones), dtype=np.int32), counts)
        position = np.arange(total, dtype=np.int32)
        position -= np.repeat((np.cumsum(counts) - counts).astype(np.int32), counts)
        valid = (vertex >= 0) & (vertex < self.vertex_count)
        return BoneVertices(bone, position, vertex, valid)

    def bone_label(self, index: int) -> str:
        """``bone 4 "arm"``: how a message names a bone (its name quoted, see ``quoted_name``)."""
        return f"bone {index} {quoted_name(self.model.bones[index].name)}"

    def bone_name_span(self, index: int) -> tuple[int | None, int | None]:
        """(offset, length) of bone ``index``'s name with its NUL, straight from the layout: a rule reporting
        100 000 names gives them their bytes without a pointer lookup each (None, None when not decoded)."""
        layout = self.model.layout
        if layout is None or index >= len(layout.bones):
            return None, None
        bone = layout.bones[index]
        return bone.name_offset, bone.name_length

    @cached
    def bone_vertex_repeated(self) -> bool:
        """Some vertex index is listed more than once by the bones, twice by one or by several
        (AVA503, AVA504): one mark per vertex, instead of sorting every listing."""
        table = self.bone_vertices
        if len(table.vertex) < 2:
            return False
        listed = table.vertex[table.valid]
        seen = np.zeros(self.vertex_count, bool)
        seen[listed] = True
        return int(np.count_nonzero(seen)) < len(listed)  # fewer vertices than listings: one listed twice

    @cached
    def vertex_referenced(self) -> np.ndarray:
        """(N,): a valid patch corner or bone vertex index names this vertex."""
        table = self.bone_vertices
        if not len(table.vertex):
            return self.vertex_used
        referenced = self.vertex_used.copy()
        referenced[table.vertex[table.valid]] = True
        return referenced

    # -- material attributes (R7) ---------------------------------------------
    @cached
    def attributes_finite(self) -> bool:
        """No NaN or infinity among the attributes of any patch: the extremes of every column are
        finite (a NaN in a column is its minimum and maximum, an infinity one of them)."""
        low, high = self.attribute_extremes
        return all(map(math.isfinite, low)) and all(map(math.isfinite, high))

    @cached
    def attribute_extremes(self) -> tuple[list[float], list[float]]:
        """``attribute_range`` as two lists of 16 floats, for checks one attribute at a time."""
        low, high = self.attribute_range
        return low.tolist(), high.tolist()

    @cached
    def attribute_range(self) -> tuple[np.ndarray, np.ndarray]:
        """(16,) minimum and maximum of each attribute over all patches (NaN where one is NaN)."""
        attributes = self.model.patches.attributes
        if not len(attributes):
            empty = np.zeros(attributes.shape[1], attributes.dtype)
            return empty, empty
        return column_extremes(attributes)

    # -- extent and tolerances -------------------------------------------------
    @cached
    def vertex_extremes(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(min, max) of each coordinate over all vertices (NaN where one is NaN), or None when there is none."""
        vertices = self.model.vertices
        return column_extremes(vertices) if len(vertices) else None

    @cached
    def bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(min, max) float64 of the finite vertices, or None when there is none."""
        # float32 -> float64 is exact, so min/max can be taken before converting;
        # the masked copy is only needed when some vertex is not finite.
        if self.vertices_finite:
            extremes = self.vertex_extremes
        else:
            finite = self.model.vertices[self.vertex_finite]
            extremes = column_extremes(finite) if len(finite) else None
        if extremes is None:
            return None
        return extremes[0].astype(np.float64), extremes[1].astype(np.float64)

    @cached
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal of the finite vertices (0 when none)."""
        if self.bounds is None:
            return 0.0
        low, high = self.bounds
        extent = high - low
        return math.sqrt(float(extent.dot(extent)))  # what np.linalg.norm computes, without its checks

    @cached
    def edge_tolerance(self) -> float:
        """Absolute ``edge-tolerance``: the option times the diagonal."""
        return _tolerance(self.options.edge_tolerance, self.diagonal)

    @cached
    def coincident_tolerance(self) -> float:
        """Absolute ``coincident-tolerance``: the option times the diagonal."""
        return _tolerance(self.options.coincident_tolerance, self.diagonal)

    # -- edges (R9) ------------------------------------------------------------
    @cached
    def patch_in_edges(self) -> np.ndarray:
        """(P,): the patch takes part in edge analysis (see the module docstring)."""
        # Four distinct corners make four distinct edges: only the others can repeat a pair.
        if self.all_patches_distinct:
            return self.patch_valid
        suspect = (~self.patch_distinct).nonzero()[0]
        corners = self.corners[suspect]
        start, end = corners[:, _EDGE_START], corners[:, _EDGE_END]
        low, high = np.minimum(start, end), np.maximum(start, end)
        collapsed = start == end
        twice = np.zeros(len(start), bool)
        for i in range(4):
            for j in range(i + 1, 4):
                twice |= (low[:, i] == low[:, j]) & (high[:, i] == high[:, j]) & ~collapsed[:, i] & ~collapsed[:, j]
        take = self.patch_valid.copy()
        take[suspect[twice]] = False
        return take

    @cached
    def edges(self) -> EdgeTable:
        """All 4·P edges keyed by unordered vertex pair, grouped by one stable sort."""
        # take along an axis: about twice as fast as fancy indexing the columns.
        # The file's own int32 corners: int32 edge columns and ids keep the table
        # (retained while the rules run) at half the size of int64 ones.
        edge_start, edge_end = self._edge_ends
        entries = None if self._every_edge_taken else self._taken_edges(edge_start, edge_end)
        start = edge_start if entries is None else edge_start[entries]
        end = edge_end if entries is None else edge_end[entries]
        order, key = self._sorted_keys(start, end)
        # Where each group of equal keys starts, and the end of the last one.
        limit = np.empty(len(key) + 1, bool)
        limit[0] = limit[-1] = True
        np.not_equal(key[1:], key[:-1], out=limit[1:-1])
        limits = limit.nonzero()[0].astype(np.int32)
        return EdgeTable(
            entry=order if entries is None else entries[order],
            edge_start=edge_start,
            edge_end=edge_end,
            group_start=limits[:-1],
            group_size=limits[1:] - limits[:-1],
        )

    @cached
    def _edge_ends(self) -> tuple[np.ndarray, np.ndarray]:
        """(4·P,) the vertices each edge is walked from and to, by edge id (4·patch + side)."""
        corners = self.model.patches.corners
        return corners.reshape(-1), corners.take(_EDGE_END, axis=1).reshape(-1)  # R9: edge k starts at corner k

    def _sorted_keys(self, start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(order, sorted keys) of edges by unordered vertex pair, low·N + high (< N**2 <= 2**62); stable:
        ascending edge id within a pair. The order is int32: 4·P < 2**31 for any file under 100 GB."""
        count = max(self.vertex_count, 1)
        bits = max(len(start) - 1, 1).bit_length()
        # Few edges: an argsort is fewer calls; many: fewer and smaller temporaries, if the key has room.
        if len(start) < _COMBINED_FROM or (count * count) << bits > 1 << _KEY_BITS:
            key = np.minimum(start, end, dtype=np.int64)
            key *= count
            key += np.maximum(start, end)
            order = key.argsort(kind="stable").astype(np.int32)
            return order, key[order]
        key = np.empty(len(start), np.int64)
        for begin in range(0, len(key), _ROWS_AT_ONCE):  # no temporary as large as the key
            rows = slice(begin, begin + _ROWS_AT_ONCE)
            part = key[rows]
            np.minimum(start[rows], end[rows], out=part)
            part *= count
            part += np.maximum(start[rows], end[rows])
            # The position in the low bits: one in-place sort of unique values gives the stable order
            # and the sorted keys at once, with no argsort result or gathered copy.
            part <<= bits
            part |= np.arange(begin, begin + len(part), dtype=np.int32)
        key.sort(kind="stable")  # already sorted runs (a grid's edges) cost little
        order = key.view(np.int32)[_LOW_WORD::2] & np.int32((1 << bits) - 1)
        key >>= bits
        return order, key

    @cached
    def edges_clean(self) -> bool:
        """True for a small model with nothing for AVA211–AVA213 to report, known without the edge table: every
        edge bounds at most two patches, which walk it in opposite directions and have equal interior points
        there. False when that is not so, or not known (a large model, invalid or repeated corners)."""
        if not (self.small and self._every_edge_taken and self.controls_finite):
            return False
        # On a few patches a loop over Python lists costs less than the numpy calls of the edge keys.
        walked: dict[tuple[int, int], int] = {}  # unordered pair -> the edge id walking it (-1: twice)
        first: list[int] = []
        second: list[int] = []
        edge = 0
        for corners in self.corner_lists:
            for side, (at, to) in enumerate(L.EDGE_CORNERS):  # R9: edge k walks corner k to the next one
                start, end = corners[at], corners[to]
                pair = (start, end) if start < end else (end, start)
                other = walked.get(pair)
                if other is None:
                    walked[pair] = edge + side
                elif other < 0:
                    return False  # three uses of one edge (AVA212)
                elif self.corner_values[other] == start:  # edge k starts at corner k: flat index = edge id
                    return False  # walked in the same direction (AVA213)
                else:
                    first.append(other)
                    second.append(edge + side)
                    walked[pair] = -1
            edge += 4
        if not first:
            return True
        by_edge = interior_by_edge(self.model.patches.controls)
        return bool((by_edge[first] == by_edge[second][:, ::-1]).all())  # opposite walks: reversed order (R9)

    @property
    def _every_edge_taken(self) -> bool:
        """Every patch has four valid, distinct corners: all its edges are in the edge analysis and
        none is collapsed (the common case, known without a pass over the edges)."""
        return self.all_corners_valid and self.all_patches_distinct  # then patch_in_edges is patch_valid

    def _taken_edges(self, edge_start: np.ndarray, edge_end: np.ndarray) -> np.ndarray | None:
        """The edge ids in edge analysis (None: all of them)."""
        take = np.repeat(self.patch_in_edges, 4) & (edge_start != edge_end)
        return None if take.all() else take.nonzero()[0].astype(np.int32)

    @cached
    def controls_finite(self) -> bool:
        """Every coordinate of every control point is finite (AVA202, and the shortcut of ``shared``)."""
        return all_finite(self.model.patches.controls)

    @cached
    def shared(self) -> SharedEdges:
        """The two-patch edges and how their interior points compare (R9)."""
        table = self.edges
        a, b = table.pairs
        controls = self.model.patches.controls
        return SharedEdges(
            table.entry[a], table.entry[b], table, controls, finite=self.controls_finite, small=self.small
        )

    # -- coincident vertices (AVA206) ------------------------------------------
    @cached
    def coincident_with(self) -> np.ndarray:
        """(N,) int64: the lowest-indexed vertex within ``coincident-tolerance`` of each vertex.

        A vertex with nothing lower within tolerance maps to itself; a vertex
        with a non-finite coordinate always does.
        """
        lowest = np.arange(self.vertex_count, dtype=np.int64)
        every = self.vertices_finite
        finite = lowest if every else self.vertex_finite.nonzero()[0]  # lowest, read only: every vertex
        if len(finite) < 2:
            return lowest
        tolerance = self.coincident_tolerance
        if tolerance >= self.diagonal:
            # No two finite vertices are farther apart than the diagonal: all of them coincide.
            coincide = lowest.copy()
            coincide[finite] = finite[0]
            return coincide
        vertices = self.model.vertices if every else self.model.vertices[finite]
        if len(finite) <= ALL_PAIRS:
            found = _all_pairs_lowest(vertices.astype(np.float64) + 0.0, finite, tolerance)
        else:
            sharing = self._sharing_a_cell(vertices, tolerance)
            if sharing is None:
                return lowest  # the common case: no two vertices share a cell in any grid, so none is near another
            # Only a vertex that shares a cell of some grid with another can be near one: the search looks
            # at those alone, in the same grids (the same origin and pair budget as over all of them).
            points = vertices[sharing].astype(np.float64)
            points += 0.0  # -0.0 -> 0.0
            assert self.bounds is not None  # there are finite vertices
            low = self.bounds[0].astype(np.float64) + 0.0
            found = lowest[finite] if every else finite.copy()
            found[sharing] = self._near_lowest(points, finite[sharing], tolerance, low=low,
                                               outside=len(finite) - len(sharing))
        if every:
            return found
        lowest[finite] = found
        return lowest

    def _step(self, tolerance: float) -> float:
        """s, the shift between the grids of ``_near_lowest`` (a quarter of their cell side)."""
        return max(tolerance * (1.0 + 1e-6), self.diagonal * _STEP_FLOOR)

    def _sharing_a_cell(self, vertices: np.ndarray, tolerance: float) -> np.ndarray | None:
        """The positions of the (finite) ``vertices`` that share a cell of some grid of ``_near_lowest`` with
        another, ascending; None when every cell of every grid holds one at most (then no two are within
        tolerance). One sort a grid, in place, and no float64 copy of the vertices."""
        assert self.bounds is not None  # there are finite vertices
        fine = _fine_cells(vertices, self.bounds[0], self._step(tolerance))
        key, scratch = np.empty(len(fine), np.int64), np.empty(len(fine), np.int64)
        sharing: np.ndarray | None = None
        for shift in range(_SHIFTS):
            _grid_key(fine, shift, key, scratch).sort()
            same = key[1:] == key[:-1]
            if not same.any():
                continue
            shared = np.unique(key[1:][same])  # the cells of this grid that hold two or more
            _grid_key(fine, shift, key, scratch)  # again, in vertex order
            if len(shared) <= _FEW_CELLS:  # a crowd or two: one comparison a cell beats a search a vertex
                hit = key == shared[0]
                for cell in shared[1:]:
                    hit |= key == cell
            else:
                hit = shared[np.minimum(np.searchsorted(shared, key), len(shared) - 1)] == key
            sharing = hit if sharing is None else sharing | hit
        return None if sharing is None else sharing.nonzero()[0]

    def _near_lowest(
        self, points: np.ndarray, index: np.ndarray, tolerance: float, *, merged: bool = False,
        low: np.ndarray | None = None, outside: int = 0,
    ) -> np.ndarray:
        """For each point, the lowest of ``index`` among the points within tolerance of it.

        The grids have cells of side 4·s, with s just over the tolerance, and are
        shifted by 0, s, 2s and 3s along the main diagonal. Along one axis the
        boundaries of all four grids together are s apart, so two points closer
        than s straddle a boundary in at most one grid per axis: with three axes,
        at least one of the four grids has both points in one cell. Only points
        sharing a cell are compared: each with the first (lowest) point of its
        cell, then with the points d places after it for growing d, each step
        looking only at the pairs of the step before that are still in one cell.

        Work is O(N log N) whatever the crowds: identical positions in a crowded
        cell are merged into their lowest vertex first (``_merge_crowds``), and
        the pairs compared are bounded (``PAIRS_PER_VERTEX``): only a crafted
        crowd of distinct positions in one cell reaches the bound, and its
        vertices then map to the lowest among those compared.

        ``low``: the grids' origin (the points' lowest corner by default); ``outside``: how many
        vertices were left out as sharing no cell with another (they count towards the budget).
        """
        origin = column_extremes(points)[0] if low is None else low
        fine = _fine_cells(points, origin, self._step(tolerance))
        result = index.astype(np.int64)
        budget = PAIRS_PER_VERTEX * (len(points) + outside) + PAIRS_CONSTANT

        def compare(i: np.ndarray, j: np.ndarray) -> None:
            difference = points[i] - points[j]
            near = np.sqrt(np.einsum("mk,mk->m", difference, difference)) <= tolerance
            np.minimum.at(result, j[near], index[i[near]])

        scratch = np.empty(len(fine), np.int64)
        for shift in range(_SHIFTS):
            key = _grid_key(fine, shift, np.empty(len(fine), np.int64), scratch)
            if all_distinct(key):
                continue  # every cell holds one point
            # Stable: within a cell the points stay in ascending index, so the
            # earlier point of a pair is always the lower vertex.
            order = np.argsort(key, kind="stable")
            key = key[order]
            starts = np.ones(len(key), bool)
            starts[1:] = key[1:] != key[:-1]
            if not merged:
                # Identical positions share a cell in every grid: merged once, here, they cost nothing later.
                kept = _merge_crowds(points, order, starts)
                if kept is not None:
                    representative, inverse = kept
                    return self._near_lowest(points[representative], index[representative], tolerance, merged=True,
                                             low=origin, outside=outside)[inverse]
                merged = True
            run_first = np.maximum.accumulate(np.where(starts, np.arange(len(key)), 0))
            crowded = (~starts).nonzero()[0]
            compare(order[run_first[crowded]], order[crowded])  # every point with the first of its cell, in one step
            budget -= len(crowded)
            # Sorted positions i whose point d places on shares its cell: those of d + 1 are among those of d.
            pairs, distance_step = crowded - 1, 1
            while budget > 0 and len(pairs):
                pairs = pairs[:budget]
                compare(order[pairs], order[pairs + distance_step])
                budget -= len(pairs)
                distance_step += 1
                pairs = pairs[pairs + distance_step < len(key)]
                pairs = pairs[key[pairs + distance_step] == key[pairs]]
        return result
