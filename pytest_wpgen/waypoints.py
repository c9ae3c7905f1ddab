"""Waypoints: the immutable, validated value type every part of pytest-wpgen shares.

A waypoint set is an (N, 2) array (surface vessel: x north, y east) or an
(N, 3) array (underwater vehicle: x north, y east, z down), float64, metres,
NED frame, N >= 2.  The search space around a plan lives in
:mod:`pytest_wpgen.engine.space`.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import numpy as np

from .files import parse_json
from .frozen import frozen

__all__ = ["Waypoints"]


class Waypoints:
    """An immutable set of N >= 2 waypoints in NED (metres), shape (N, 2) or (N, 3).

    Construction validates the input and raises :class:`ValueError` naming the
    problem (wrong shape, fewer than two waypoints, NaN or infinite values).
    The underlying array is a float64 copy that no one can write (:attr:`array`, see
    :mod:`pytest_wpgen.frozen`).
    """

    __slots__ = ("_array",)

    def __init__(self, points: Any):
        if isinstance(points, Waypoints):
            self._array = points._array
            return
        try:
            array = np.array(points, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"waypoints must be numbers in an (N, 2) or (N, 3) array: {exc}") from None
        if array.ndim != 2 or array.shape[1] not in (2, 3):
            raise ValueError(
                f"waypoints must have shape (N, 2) (x north, y east) or (N, 3) (x, y, z down); "
                f"got shape {array.shape}"
            )
        if array.shape[0] < 2:
            raise ValueError(f"a waypoint set needs at least 2 waypoints; got {array.shape[0]}")
        bad = ~np.isfinite(array)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise ValueError(
                f"waypoint {row} has a non-finite coordinate {'xyz'[col]} = {array[row, col]!r}"
            )
        self._array = frozen(array)          # setflags(write=True) cannot lift it

    # --- array protocol -------------------------------------------------
    @property
    def array(self) -> np.ndarray:
        """The (N, D) read-only float64 array (m, NED)."""
        return self._array

    def __array__(self, dtype=None, copy=None):
        if dtype is None or np.dtype(dtype) == self._array.dtype:
            return self._array.copy() if copy else self._array
        return self._array.astype(dtype)

    def __len__(self) -> int:
        return self._array.shape[0]

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter(self._array)

    def __getitem__(self, index):
        return self._array[index]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Waypoints):
            return NotImplemented
        return self._array.shape == other._array.shape and bool(np.array_equal(self._array, other._array))

    def __hash__(self) -> int:
        return hash((self._array.shape, self._array.tobytes()))

    def __repr__(self) -> str:
        return f"Waypoints({self.tolist()!r})"

    # --- geometry ---------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of waypoints N."""
        return self._array.shape[0]

    @property
    def dim(self) -> int:
        """2 for a surface plan (x, y), 3 for an underwater plan (x, y, z down)."""
        return self._array.shape[1]

    @property
    def leg_lengths(self) -> np.ndarray:
        """(N-1,) Euclidean lengths (m) of the legs between consecutive waypoints."""
        return np.linalg.norm(np.diff(self._array, axis=0), axis=1)

    @property
    def min_spacing(self) -> float:
        """The smallest distance (m) between two consecutive waypoints."""
        return float(self.leg_lengths.min())

    def turn_angles(self) -> np.ndarray:
        """(N-2,) horizontal course changes (rad, in [0, pi]) at the inner waypoints."""
        d = np.diff(self._array[:, :2], axis=0)
        bearings = np.arctan2(d[:, 1], d[:, 0])
        turn = np.diff(bearings)
        return np.abs((turn + np.pi) % (2 * np.pi) - np.pi)

    def distance_to(self, other: "Waypoints | np.ndarray") -> float:
        """The paper's fit_distWPs (eq. 1): sqrt of the summed squared coordinate offsets (m)."""
        other = other if isinstance(other, Waypoints) else Waypoints(other)
        if other._array.shape != self._array.shape:
            raise ValueError(
                f"cannot compare waypoint sets of shapes {self._array.shape} and {other._array.shape}"
            )
        return float(np.sqrt(np.sum((self._array - other._array) ** 2)))

    def with_points(self, index: int, point) -> "Waypoints":
        """A copy with waypoint ``index`` replaced by ``point``."""
        array = self._array.copy()
        array[index] = point
        return Waypoints(array)

    # --- serialisation -------------------------------------------------------
    def tolist(self) -> list[list[float]]:
        """Nested Python lists, e.g. for a copyable literal in a test report."""
        return self._array.tolist()

    def to_json(self) -> str:
        """JSON text ``{"frame": "NED", "units": "m", "points": [[x, y(, z)], ...]}``."""
        return json.dumps({"frame": "NED", "units": "m", "points": self.tolist()})

    @classmethod
    def from_json(cls, text: str) -> "Waypoints":
        """Inverse of :meth:`to_json` (a bare list of points is accepted too)."""
        data = parse_json(text)
        if isinstance(data, dict):
            if "points" not in data:
                raise ValueError("waypoint JSON object has no 'points' entry")
            data = data["points"]
        return cls(data)
