"""Calibration boards described in JSON: ArUco grid boards and ChArUco boards.

A board description is a JSON object::

    {"type": "aruco_grid", "dictionary": "6X6_100", "markers_x": 5, "markers_y": 7,
     "marker_length": 120, "separation": 20, "units": "mm", "scale": 0.283,
     "origin_offset": [96, 136, 0]}

* ``type``: ``"aruco_grid"`` (OpenCV's GridBoard) or ``"charuco"`` (CharucoBoard; then
  ``markers_x``/``markers_y`` count the chessboard squares and ``square_length`` replaces
  ``separation``).
* ``dictionary``: a predefined OpenCV dictionary without the ``DICT_`` prefix.
* ``marker_length``, ``separation``, ``square_length``: lengths in ``units`` (``"m"``,
  ``"cm"`` or ``"mm"``) times ``scale`` (optional, default 1): the factor from the file's
  numbers to the printed size.
* ``origin_offset`` (optional, default [0, 0, 0]): where the board frame's origin lies in
  OpenCV's board frame, in ``units`` on the printed board (the scale is not applied), or
  ``"center"`` for the middle of the board.
* ``first_id`` (optional, default 0): the id of the first marker (aruco_grid boards).
* ``platform_radius`` (optional, in ``units`` like the offset): the radius of the platform
  region around the origin where an object stands (default: a third of the board's shorter
  side).

The board frame is OpenCV's (4.7 and later): x along the rows of markers, y down the
columns (as the board is printed), z into the board, moved to ``origin_offset``.
Every length a :class:`Board` returns is in metres.
"""

from __future__ import annotations

import json
import math
import numbers
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Tuple, Union

import numpy as np

from . import _aruco

__all__ = ["BOARD_TYPES", "DICTIONARIES", "Board", "load_board"]

BOARD_TYPES = ("aruco_grid", "charuco")
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: Predefined OpenCV dictionaries and their number of markers.
DICTIONARIES = {
    **{f"{b}X{b}_{n}": n for b in (4, 5, 6, 7) for n in (50, 100, 250, 1000)},
    "ARUCO_ORIGINAL": 1024,
    "APRILTAG_16h5": 30,
    "APRILTAG_25h9": 35,
    "APRILTAG_36h10": 2320,
    "APRILTAG_36h11": 587,
    "ARUCO_MIP_36h12": 250,
}
_FIELDS = {
    "type",
    "dictionary",
    "markers_x",
    "markers_y",
    "marker_length",
    "separation",
    "square_length",
    "units",
    "scale",
    "origin_offset",
    "first_id",
    "platform_radius",
}


def _int_field(d: Mapping[str, Any], key: str, minimum: int, default=None) -> int:
    v = d.get(key, default)
    if v is None:
        raise ValueError(f"board.{key}: missing")
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < minimum:
        raise ValueError(f"board.{key}: expected an integer >= {minimum}, got {v!r}")
    return int(v)


def _length_field(d: Mapping[str, Any], key: str, default=None) -> float:
    v = d.get(key, default)
    if v is None:
        raise ValueError(f"board.{key}: missing")
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v <= 0:
        raise ValueError(f"board.{key}: expected a positive length, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class Board:
    """A validated board description (module doc); build it with :meth:`from_dict` or
    :func:`load_board`. Lengths are in metres."""

    type: str
    dictionary: str
    markers_x: int
    markers_y: int
    marker_length: float  # metres, printed
    separation: float  # metres between markers (aruco_grid) or square length (charuco)
    origin_offset: Tuple[float, float, float]  # metres, in OpenCV's board frame
    first_id: int
    platform_radius: float  # metres

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Board":
        """Validate a description; ValueError naming the field (``board.<field>: ...``)."""
        if not isinstance(d, Mapping):
            raise ValueError(f"board: expected a JSON object, got {type(d).__name__}")
        unknown = sorted(set(d) - _FIELDS)
        if unknown:
            raise ValueError(f"board.{unknown[0]}: unknown field (known: {', '.join(sorted(_FIELDS))})")
        kind = d.get("type")
        if kind not in BOARD_TYPES:
            raise ValueError(f"board.type: expected one of {', '.join(BOARD_TYPES)}, got {kind!r}")
        name = d.get("dictionary")
        if not isinstance(name, str):
            raise ValueError(f"board.dictionary: expected a name like '6X6_100', got {name!r}")
        name = name[5:] if name.upper().startswith("DICT_") else name
        match = {k.upper(): k for k in DICTIONARIES}.get(name.upper())
        if match is None:
            raise ValueError(f"board.dictionary: unknown ArUco dictionary {name!r} (known: {', '.join(DICTIONARIES)})")
        units = d.get("units")
        if units not in UNITS:
            raise ValueError(f"board.units: expected one of {', '.join(UNITS)}, got {units!r}")
        unit = UNITS[units]
        scale = _length_field(d, "scale", 1.0)
        nx = _int_field(d, "markers_x", 1 if kind == "aruco_grid" else 2)
        ny = _int_field(d, "markers_y", 1 if kind == "aruco_grid" else 2)
        marker = _length_field(d, "marker_length") * scale * unit
        if kind == "aruco_grid":
            if "square_length" in d:
                raise ValueError("board.square_length: only for charuco boards (aruco_grid uses separation)")
            second = _length_field(d, "separation") * scale * unit
            n_markers = nx * ny
            width, height = nx * marker + (nx - 1) * second, ny * marker + (ny - 1) * second
        else:
            if "separation" in d:
                raise ValueError("board.separation: only for aruco_grid boards (charuco uses square_length)")
            second = _length_field(d, "square_length") * scale * unit
            if marker >= second:
                raise ValueError("board.marker_length: must be smaller than square_length")
            n_markers = (nx * ny) // 2
            width, height = nx * second, ny * second
        first = _int_field(d, "first_id", 0, 0)
        if kind == "charuco" and first != 0:
            raise ValueError("board.first_id: only aruco_grid boards may start at another id than 0")
        if first + n_markers > DICTIONARIES[match]:
            raise ValueError(
                f"board.markers_x: {n_markers} markers from id {first} do not fit dictionary {match} "
                f"({DICTIONARIES[match]} markers)"
            )
        off = d.get("origin_offset", [0.0, 0.0, 0.0])
        if off == "center":
            offset = (0.5 * width, 0.5 * height, 0.0)
        else:
            try:
                arr = np.asarray(off, dtype=np.float64)
            except (TypeError, ValueError):
                arr = np.zeros(0)
            if arr.shape != (3,) or not np.all(np.isfinite(arr)) or isinstance(off, (str, bytes)):
                raise ValueError(f"board.origin_offset: expected [x, y, z] in {units} or 'center', got {off!r}")
            offset = (float(arr[0]) * unit, float(arr[1]) * unit, float(arr[2]) * unit)
        radius = _length_field(d, "platform_radius") * unit if "platform_radius" in d else min(width, height) / 3.0
        return cls(kind, match, nx, ny, marker, second, offset, first, radius)

    # -- geometry -----------------------------------------------------------------------
    @property
    def size(self) -> Tuple[float, float]:
        """(width, height) of the marker area in metres."""
        if self.type == "aruco_grid":
            L, S = self.marker_length, self.separation
            return self.markers_x * L + (self.markers_x - 1) * S, self.markers_y * L + (self.markers_y - 1) * S
        return self.markers_x * self.separation, self.markers_y * self.separation

    def marker_corners(self) -> Tuple[np.ndarray, np.ndarray]:
        """(ids (N,), corners (N, 4, 3)) of an aruco_grid board's markers in the board frame
        (metres), corners clockwise from the top-left as OpenCV orders them."""
        if self.type != "aruco_grid":
            raise ValueError("board: marker_corners is for aruco_grid boards")
        L, step = self.marker_length, self.marker_length + self.separation
        j, i = np.mgrid[0 : self.markers_y, 0 : self.markers_x]
        tl = np.stack([i.ravel() * step, j.ravel() * step, np.zeros(i.size)], 1)
        square = np.array([[0, 0, 0], [L, 0, 0], [L, L, 0], [0, L, 0]], dtype=np.float64)
        corners = tl[:, None, :] + square[None] - np.asarray(self.origin_offset)
        return self.first_id + np.arange(i.size), corners

    def cv_board(self):
        """The OpenCV board object (needs cv2.aruco)."""
        return _aruco.make_cv_board(
            self.type,
            self.dictionary,
            self.markers_x,
            self.markers_y,
            self.marker_length,
            self.separation,
            self.first_id,
        )

    def image(self, pixels_per_metre: float, margin_m: float = 0.0) -> np.ndarray:
        """The printed board as an 8-bit grey image at ``pixels_per_metre``, with a white margin
        of ``margin_m`` metres; pixel (u, v) shows the point ((u + 0.5) / ppm - margin, ...)
        of OpenCV's board frame (before the origin offset)."""
        if not (isinstance(pixels_per_metre, numbers.Real) and pixels_per_metre > 0):
            raise ValueError(f"pixels_per_metre: expected a positive number, got {pixels_per_metre!r}")
        w, h = self.size
        m = int(round(margin_m * pixels_per_metre))
        size = (int(round(w * pixels_per_metre)) + 2 * m, int(round(h * pixels_per_metre)) + 2 * m)
        return _aruco.board_image(self.cv_board(), size, m)

    def to_dict(self) -> dict:
        """A description (metres) that :meth:`from_dict` reads back to an equal board."""
        d = {
            "type": self.type,
            "dictionary": self.dictionary,
            "markers_x": self.markers_x,
            "markers_y": self.markers_y,
            "marker_length": self.marker_length,
            "units": "m",
            "origin_offset": list(self.origin_offset),
            "first_id": self.first_id,
            "platform_radius": self.platform_radius,
        }
        d["separation" if self.type == "aruco_grid" else "square_length"] = self.separation
        return d


def load_board(path: Union[str, "os.PathLike[str]"]) -> Board:
    """A :class:`Board` from a JSON file; ValueError naming the file and the field."""
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{p}: no such board file") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{p}: not a JSON board description ({exc})") from None
    try:
        return Board.from_dict(data)
    except ValueError as exc:
        raise ValueError(f"{p}: {exc}") from None
