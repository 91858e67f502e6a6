"""Paths for the virtual particle, parameterised by arc length s (m).

Every path gives, at arc length s: the point p(s) = (x, y) in the local frame (x north, y east), the
tangent angle psi_f(s) (from north, clockwise, as heading is), the signed curvature Cc(s) = d psi_f / ds
(> 0 turning right, i.e. clockwise seen from above), its length, and the closest s to a point.

With the normal n = (-sin psi_f, cos psi_f) (to the right of the direction of travel), the errors of
the paper's Serret-Frenet frame are e_s = (p - p(s)) . t and e_d = (p - p(s)) . n, and their rates are
exactly eq. error_changed_model: e_s' = v cos(psi~) - s' + Cc e_d s', e_d' = v sin(psi~) - Cc e_s s'.

Closed paths (Circle, FigureEight) accept any s and wrap it: they loop. Open ones (Line, Waypoints) end at
s = length_m: a flight ends with status `path_complete` when its virtual particle gets there (sim.run); their
geometry still continues straight along the end tangent, so that the last errors are well defined.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

TWO_PI = 2.0 * math.pi
TABLE_MAX = 400_000  # points in a tabulated path's closest-point table (6.4 MB)


def wrap_angle(a: float) -> float:
    """Angle in (-pi, pi]."""
    return a - TWO_PI * math.floor((a + math.pi) / TWO_PI)


class Path:
    """Interface; see the module docstring."""

    closed: bool = False
    length_m: float = math.inf

    def point(self, s: float) -> tuple[float, float]:
        raise NotImplementedError

    def tangent_angle(self, s: float) -> float:
        raise NotImplementedError

    def curvature(self, s: float) -> float:
        raise NotImplementedError

    def closest_s(self, x: float, y: float, s_hint: float | None = None) -> float:
        raise NotImplementedError

    def follow_s(self, x: float, y: float, s_prev: float) -> float:
        """The closest point to (x, y), for a point that moved a little since its closest point was s_prev: what a
        law that follows the path's closest point (the autopilots' L1 and NPFG) asks every step."""
        return self.closest_s(x, y, s_hint=s_prev)

    def tightest_turn(self) -> tuple[float, float]:
        """(radius m, arc length s m where it is) of the path's tightest turn; radius inf for a straight path."""
        raise NotImplementedError

    def leg_of(self, s: float) -> tuple[int, int]:
        """(leg, number of legs) at s, counted from 1: a polyline's legs; every other path is one leg."""
        return 1, 1

    def geometry(self, s: float) -> tuple[float, float, float, float]:
        """(x, y, psi_f, Cc) at s in one call: what the controller needs every step. Paths whose point,
        tangent and curvature share work (the circle's angle, a table lookup) override it."""
        x, y = self.point(s)
        return x, y, self.tangent_angle(s), self.curvature(s)

    def frenet(self, s: float, x: float, y: float) -> tuple[float, float, float, float]:
        """(e_s, e_d, psi_f, Cc): the errors of the point (x, y) relative to the particle at s, and the
        path's tangent angle and curvature there."""
        px, py, psi_f, curvature = self.geometry(s)
        dx, dy = x - px, y - py
        c, sn = math.cos(psi_f), math.sin(psi_f)
        return dx * c + dy * sn, -dx * sn + dy * c, psi_f, curvature

    def frenet_errors(self, s: float, x: float, y: float) -> tuple[float, float, float]:
        """(e_s, e_d, psi_f) of the point (x, y) relative to the particle at s."""
        return self.frenet(s, x, y)[:3]

    def sample(self, n: int = 400) -> np.ndarray:
        """(n, 2) points along the path, for drawing."""
        end = self.length_m if math.isfinite(self.length_m) else 200.0
        return np.array([self.point(s) for s in np.linspace(0.0, end, n)])


def track_errors(path: Path, x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(s, cross-track) of each recorded position: the arc length of the path's closest point and the signed
    distance to it (> 0 right of the path, as e_d). The same for every law: the tracking metrics read these.

    Each closest point is searched near the previous one, so a figure-eight's crossing does not make the closest
    point jump to the other lobe; the first is the global closest point. Past an open path's end, s runs on along
    the line extending it (s < 0 or s > length), and the cross-track is the distance to that line, as the errors
    are defined everywhere else in this module.
    """
    return TrackErrors(path)(x_m, y_m)


class TrackErrors:
    """track_errors() a piece of a flight at a time (the live viewer gets a few rows at a time): each piece's search
    starts where the last one's ended, so the pieces' values are those of one call on all the rows, bit for bit."""

    def __init__(self, path: Path):
        self.path = path
        self._last = None  # the previous sample's closest s (a table index on a tabulated path); None: none yet

    def __call__(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        x, y = np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float)
        vectorised = self.path.track_errors(x, y, self._last) if hasattr(self.path, "track_errors") else None
        if vectorised is not None:  # the path's own search over the whole piece
            s_out, e_out, self._last = vectorised
            return s_out, e_out
        n = len(x)
        s_out, e_out = np.empty(n), np.empty(n)
        hint, path = self._last, self.path
        for i, (xi, yi) in enumerate(zip(x.tolist(), y.tolist(), strict=True)):
            s = path.closest_s(xi, yi, s_hint=hint)
            s_out[i] = s
            e_out[i] = path.frenet(s, xi, yi)[1]
            hint = s
        self._last = hint
        return s_out, e_out


@dataclass(frozen=True)
class Line(Path):
    """The straight line through `start` with tangent angle `heading_rad`, s = 0 at `start`."""

    start_x_m: float = 0.0
    start_y_m: float = 0.0
    heading_rad: float = 0.0
    length_m: float = 1000.0  # where the line ends (the flight ends there with status path_complete)

    def point(self, s):
        return (self.start_x_m + s * math.cos(self.heading_rad), self.start_y_m + s * math.sin(self.heading_rad))

    def tangent_angle(self, s):
        return self.heading_rad

    def curvature(self, s):
        return 0.0

    def closest_s(self, x, y, s_hint=None):
        return (x - self.start_x_m) * math.cos(self.heading_rad) + (y - self.start_y_m) * math.sin(self.heading_rad)

    def track_errors(self, x: np.ndarray, y: np.ndarray, s_prev: float | None = None):
        """(s, cross-track, the last s) of track_errors(): closest_s and frenet's cross-track, in numpy (the same
        operations in the same order, ~50x cheaper than a loop over the samples)."""
        c, sn = math.cos(self.heading_rad), math.sin(self.heading_rad)
        s = (x - self.start_x_m) * c + (y - self.start_y_m) * sn
        dx, dy = x - (self.start_x_m + s * c), y - (self.start_y_m + s * sn)
        return s, -dx * sn + dy * c, (float(s[-1]) if len(s) else s_prev)

    def tightest_turn(self):
        return math.inf, 0.0


@dataclass(frozen=True)
class Circle(Path):
    """A circle; s = 0 at the point due north of the centre (angle `start_angle_rad` from north).

    clockwise=True flies it clockwise seen from above (a right turn, Cc = +1/R).
    """

    centre_x_m: float = 0.0
    centre_y_m: float = 0.0
    radius_m: float = 20.0
    clockwise: bool = True
    start_angle_rad: float = 0.0
    closed = True

    def __post_init__(self):
        object.__setattr__(self, "length_m", TWO_PI * self.radius_m)

    @property
    def _dir(self) -> float:
        return 1.0 if self.clockwise else -1.0

    def geometry(self, s):  # the one formula; point, tangent_angle and curvature read from it
        d, r = self._dir, self.radius_m
        a = self.start_angle_rad + d * s / r  # the angle of p(s) seen from the centre
        return (self.centre_x_m + r * math.cos(a), self.centre_y_m + r * math.sin(a),
                wrap_angle(a + d * 0.5 * math.pi), d / r)

    def point(self, s):
        x, y, _, _ = self.geometry(s)
        return x, y

    def tangent_angle(self, s):
        return self.geometry(s)[2]

    def curvature(self, s):
        return self._dir / self.radius_m

    def tightest_turn(self):
        return self.radius_m, 0.0

    def closest_s(self, x, y, s_hint=None):
        a = math.atan2(y - self.centre_y_m, x - self.centre_x_m)
        s = self._dir * wrap_angle(a - self.start_angle_rad) * self.radius_m % self.length_m
        if s_hint is not None:  # the particle's s keeps counting laps: stay on the hint's lap
            s += self.length_m * round((s_hint - s) / self.length_m)
        return s

    def track_errors(self, x: np.ndarray, y: np.ndarray, s_prev: float | None = None):
        """(s, cross-track, the last s) of track_errors(): closest_s (each on the previous one's lap) and frenet's
        cross-track, in numpy, the same operations in the same order. The laps are counted at once (a cumulative
        sum), then checked against closest_s's own rule, each s on the lap of the one before; a sample where they
        disagree (a half-lap jump between two samples) sends the piece through the loop over the samples."""
        d, r, length = self._dir, self.radius_m, self.length_m
        a = np.arctan2(y - self.centre_y_m, x - self.centre_x_m) - self.start_angle_rad
        base = d * (a - TWO_PI * np.floor((a + math.pi) / TWO_PI)) * r % length  # wrap_angle, vectorised
        if not len(base):
            return base, base.copy(), s_prev
        first = base[0] if s_prev is None else base[0] + length * round((s_prev - base[0]) / length)
        laps = np.empty(len(base))
        laps[0] = round((first - base[0]) / length)
        laps[1:] = np.round((base[:-1] - base[1:]) / length)
        s = base + length * np.cumsum(laps)
        s[0] = first
        if len(s) > 1 and not np.array_equal(s[1:], base[1:] + length * np.round((s[:-1] - base[1:]) / length)):
            return None
        ang = self.start_angle_rad + d * s / r  # frenet(s, x, y)[1] through geometry(s)
        psi_f = ang + d * 0.5 * math.pi
        psi_f = psi_f - TWO_PI * np.floor((psi_f + math.pi) / TWO_PI)
        dx, dy = x - (self.centre_x_m + r * np.cos(ang)), y - (self.centre_y_m + r * np.sin(ang))
        return s, -dx * np.sin(psi_f) + dy * np.cos(psi_f), float(s[-1])


GRID_CELL_M = 2.0  # a tabulated path's points are bucketed in cells this wide (its table is <= 0.5 m apart)
FINE_CELL_M = 0.5  # and in cells this wide for certain_nearest's first pass (most samples are within 0.5 m)
GRID_WINDOW_MIN = 1024  # table points either side of the last nearest one, above which the grid beats measuring all
MAX_GRID_CELLS = 1 << 20  # a grid's cells widen to keep within this many (8 MB of index; a path's three grids take
# <= ~30 ms to build, once a path; the 2 m cells of a 10 km figure-eight were 84 million, 1.3 GB and 2.5 s to build)


class _Grid:
    """Points bucketed by square cell: the ones within a distance of a position, without measuring them all. The
    cells are `cell` wide, or wider on a path too large for MAX_GRID_CELLS of them (what a search finds does not
    depend on the width: only how many points it looks at)."""

    def __init__(self, px: np.ndarray, py: np.ndarray, cell: float):
        span_x, span_y = float(px.max() - px.min()), float(py.max() - py.min())
        cell = max(cell, math.sqrt(span_x * span_y / MAX_GRID_CELLS), max(span_x, span_y) / MAX_GRID_CELLS)
        self.cell, self.x0, self.y0 = cell, float(px.min()), float(py.min())
        ix = ((px - self.x0) // cell).astype(np.int64)
        iy = ((py - self.y0) // cell).astype(np.int64)
        self.nx, self.ny = int(ix.max()) + 1, int(iy.max()) + 1
        key = ix * self.ny + iy
        self.order = np.argsort(key, kind="stable")  # point indices, cell by cell
        self.start = np.concatenate(([0], np.cumsum(np.bincount(key, minlength=self.nx * self.ny))))

    def near(self, x: float, y: float, r: float) -> np.ndarray:
        """Indices of every point within r of (x, y), and some a little farther (the cells' corners)."""
        ix0, ix1 = (max(0, int((x - r - self.x0) // self.cell)), min(self.nx - 1, int((x + r - self.x0) // self.cell)))
        iy0, iy1 = (max(0, int((y - r - self.y0) // self.cell)), min(self.ny - 1, int((y + r - self.y0) // self.cell)))
        if ix0 > ix1 or iy0 > iy1:
            return self.order[:0]
        start, ny = self.start, self.ny
        return np.concatenate([self.order[start[i * ny + iy0]:start[i * ny + iy1 + 1]] for i in range(ix0, ix1 + 1)])


CERTAIN_CHUNK = 8192  # samples at a time (a sample meets ~10-100 table points in its block)
CERTAIN_MAX_CANDIDATES = 1 << 21  # and at most this many table points met at once (~100 MB of work arrays)


def certain_nearest(grids: tuple[tuple[_Grid, int], ...], px, py, x: np.ndarray,
                    y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index, certain) for every sample: the point of (px, py) nearest it, found in the block of cells around the
    sample's own, and whether it certainly is the nearest of all: unique (no other point at the same distance) and
    nearer than the block's reach (every point outside a block of r cells on each side is at least r cells away).
    `grids`: (grid, r) for each pass, the samples not certain after one tried in the next. All samples at once, in
    numpy; the distances are computed as the one-sample searches compute them, so `certain` holds bit for bit."""
    index, certain = np.zeros(len(x), dtype=np.int64), np.zeros(len(x), dtype=bool)
    todo = np.arange(len(x))
    for grid, r in grids:
        chunks = [todo[lo:lo + CERTAIN_CHUNK] for lo in range(0, len(todo), CERTAIN_CHUNK)]
        while chunks:
            part = chunks.pop()
            found = _certain_nearest_chunk(grid, r, px, py, x[part], y[part])
            if found is None:  # too many candidates at once (a path over the same ground many times): in halves
                chunks += [part[:len(part) // 2], part[len(part) // 2:]]
                continue
            index[part], certain[part] = found
        todo = todo[~certain[todo]]
    return index, certain


def _certain_nearest_chunk(grid: _Grid, r: int, px, py, x: np.ndarray,
                           y: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """certain_nearest for some samples; None if they meet more than CERTAIN_MAX_CANDIDATES table points (and are more
    than one sample: a sample meets at most the whole table)."""
    n, ny = len(x), grid.ny
    with np.errstate(invalid="ignore"):  # a NaN position: no cell, no candidate
        ix = np.nan_to_num((x - grid.x0) // grid.cell, nan=-10.0 * r, posinf=-10.0 * r, neginf=-10.0 * r)
        iy = np.nan_to_num((y - grid.y0) // grid.cell, nan=-10.0 * r, posinf=-10.0 * r, neginf=-10.0 * r)
    ix = np.clip(ix, -10 * r, grid.nx + 10 * r).astype(np.int64)
    iy = np.clip(iy, -10 * r, ny + 10 * r).astype(np.int64)
    row_lo, row_hi = np.clip(iy - r, 0, ny - 1), np.clip(iy + r, 0, ny - 1)
    rows_met = (iy + r >= 0) & (iy - r <= ny - 1)
    # each block is 2r + 1 columns of cells, each a contiguous run of grid.order (cells are ordered by column)
    cols = ix[:, None] + np.arange(-r, r + 1)[None, :]
    met = rows_met[:, None] & (cols >= 0) & (cols < grid.nx)
    cols = np.clip(cols, 0, grid.nx - 1)
    first = np.where(met, grid.start[cols * ny + row_lo[:, None]], 0)
    length = np.where(met, grid.start[cols * ny + row_hi[:, None] + 1], 0) - first
    length = length.ravel()
    total = int(length.sum())
    if total > CERTAIN_MAX_CANDIDATES and n > 1:
        return None
    run_start = np.cumsum(length) - length
    cand = grid.order[np.repeat(first.ravel() - run_start, length) + np.arange(total)]
    per_sample = length.reshape(n, -1).sum(axis=1)
    sample = np.repeat(np.arange(n), per_sample)
    d2 = (px[cand] - x[sample]) ** 2 + (py[cand] - y[sample]) ** 2
    index, certain = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool)
    has = per_sample > 0
    if not has.any():
        return index, certain
    starts = (np.cumsum(per_sample) - per_sample)[has]
    best = np.minimum.reduceat(d2, starts)
    at_best = d2 == np.repeat(best, per_sample[has])
    ties = np.add.reduceat(at_best, starts)
    where_best = np.flatnonzero(at_best)
    first_best = where_best[np.searchsorted(where_best, starts)]  # the first candidate at the best distance
    index[has] = cand[first_best]
    certain[has] = (ties == 1) & (np.sqrt(best) < 0.999 * r * grid.cell)
    return index, certain


def _nearest_within(grid: _Grid, px, py, x: float, y: float, r: float) -> int | None:
    """The index of the point nearest (x, y) (the first on a tie), if it is nearer than r; else None."""
    if not r > 0.0:
        return None
    cand = grid.near(x, y, r)
    if not len(cand):
        return None
    d2 = (px[cand] - x) ** 2 + (py[cand] - y) ** 2
    best = d2.min()
    if not math.sqrt(float(best)) < r:
        return None
    return int(cand[d2 == best].min())


class _TabulatedPath(Path):
    """A path from segments or a parametric curve, tabulated once, with exact local geometry."""

    _s: np.ndarray  # arc length table

    def _locate(self, s: float) -> float:
        if self.closed:
            return s % self.length_m
        return s

    def closest_s(self, x, y, s_hint=None):
        pts = self._table_points
        d2 = (pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2
        if s_hint is not None:  # search near the hint first: a figure-eight crosses itself
            window = np.abs(self._wrap_diff(self._s, s_hint)) < 0.25 * self.length_m
            if window.any():
                d2 = np.where(window, d2, np.inf)
        s = float(self._s[int(np.argmin(d2))])
        for _ in range(20):  # Newton on d/ds |p - p(s)|^2 / 2 = -(p - p(s)) . t
            e_s, e_d, _, curvature = self.frenet(s, x, y)
            s_new = s + e_s / max(1.0 - curvature * e_d, 0.1)
            if abs(s_new - s) < 1e-10:
                break
            s = s_new
        if self.closed and s_hint is not None:
            s += self.length_m * round((s_hint - s) / self.length_m)
        return s

    def follow_s(self, x, y, s_prev):
        """Newton from s_prev (a few local steps, no table search: ~30x cheaper than closest_s); the table search
        only if Newton does not settle within 4 steps of at most 10 m each."""
        s = s_prev
        for _ in range(4):
            e_s, e_d, _, curvature = self.frenet(s, x, y)
            step = e_s / max(1.0 - curvature * e_d, 0.1)
            if abs(step) > 10.0:
                break
            s += step
            if abs(step) < 1e-6:
                return s
        return self.closest_s(x, y, s_hint=s_prev)

    def _table_range(self, lo: int, hi: int, m: int) -> np.ndarray:
        """Table indices lo..hi-1, around the end on a closed path, cut at the ends on an open one."""
        return np.arange(lo, hi) % m if self.closed else np.arange(max(0, lo), min(m, hi))

    def _grids(self, m: int, coarse: np.ndarray) -> tuple[_Grid, _Grid, _Grid]:
        """The table's points bucketed by cell, in fine cells, and its coarse copy (built once per path)."""
        if getattr(self, "_grid_cache", None) is None:
            pts = self._table_points
            object.__setattr__(self, "_grid_cache", (_Grid(pts[:m, 0], pts[:m, 1], GRID_CELL_M),
                                                     _Grid(pts[:m, 0], pts[:m, 1], FINE_CELL_M),
                                                     _Grid(pts[coarse, 0], pts[coarse, 1], 4.0 * GRID_CELL_M)))
        return self._grid_cache

    def _nearest_in_window(self, grid: _Grid, px, py, m: int, half: int, i_prev: int, xk: float, yk: float):
        """(index, distance) of the table point nearest (xk, yk) among those within `half` table points of i_prev
        (circularly on a closed path), the first in the window's order on a tie: the argmin over the window's
        distances. i_prev is in its window, so the nearest is no farther than i_prev's own point: only the grid's
        points within that distance are looked at (a few, where the window holds a quarter of the table)."""
        d_prev = math.sqrt((px[i_prev] - xk) ** 2 + (py[i_prev] - yk) ** 2)
        cand = grid.near(xk, yk, d_prev * (1.0 + 1e-9) + 1e-9)
        first = i_prev - half
        if self.closed:
            pos = (cand - first) % m
            keep = pos <= 2 * half
        else:
            first = max(0, first)
            pos = cand - first
            keep = (pos >= 0) & (cand < min(m, i_prev + half + 1))
        cand, pos = cand[keep], pos[keep]
        d2 = (px[cand] - xk) ** 2 + (py[cand] - yk) ** 2
        best = d2.min()
        j = int(pos[d2 == best].min())
        return (j + first) % m if self.closed else j + first, math.sqrt(float(best))

    def nearest_table_points(self, x: np.ndarray, y: np.ndarray, i_prev: int | None = None) -> np.ndarray:
        """The index of each sample's nearest table point, searched within a quarter of the path around the previous
        sample's (from i_prev; None: anywhere), the first on a tie, unless a point of a coarse copy of the table is
        clearly nearer (the other lobe of a figure-eight, once the airplane has left the branch it was near). The
        search looks only at the table's points within reach, through a grid of cells, when the window is large, and
        not at all where certain_nearest is certain (issue 27: a figure-eight's 20,000-point table, 84 -> 20 -> ~1 us a
        sample; the same points)."""
        pts = self._table_points
        m = len(self._s) - 1 if self.closed else len(self._s)  # a closed table repeats its first point at the end
        half = max(1, m // 4)
        stride = max(1, m // 4096)  # the coarse copy of the table
        coarse = np.arange(0, m, stride)
        cx, cy = pts[coarse, 0], pts[coarse, 1]
        px, py = pts[:m, 0], pts[:m, 1]
        nearest = np.empty(len(x), dtype=np.int64)
        grid, fine_grid, coarse_grid = self._grids(m, coarse)
        # Most samples are within metres of the path: their nearest point of the whole table is found for all of
        # them at once (within 0.5 m, then 4 m, then 16 m), and where it is certainly the nearest and lies in the
        # sample's window, it is the rule's point (the window's unique nearest; no coarse point can be nearer): the
        # search below is for the others (issue 27: 19 -> ~1 us a sample on a figure-eight; the same points).
        found, certain = certain_nearest(((fine_grid, 1), (grid, 2), (grid, 8)), px, py, x, y)
        # A sample whose certain point lies in the window of the previous sample's certain point follows it: after a
        # sample that took its certain point, a run of followers takes theirs, without a look at each.
        follows = np.zeros(len(x), dtype=bool)
        follows[1:] = certain[1:] & certain[:-1] & self._in_window(found[1:], found[:-1], half, m)
        run_ends = np.append(np.flatnonzero(~follows), len(x))  # a run of followers ends at the next non-follower
        xs, ys, found_at, certain_at = x.tolist(), y.tolist(), found.tolist(), certain.tolist()
        k = 0
        while k < len(x):
            xk, yk = xs[k], ys[k]
            if not (math.isfinite(xk) and math.isfinite(yk)):  # no position: the previous point, and no search from it
                nearest[k] = i_prev if i_prev is not None else 0
                k += 1
                continue
            if i_prev is not None and certain_at[k] and self._in_window(found_at[k], i_prev, half, m):
                i_local = found_at[k]
            else:
                i_local = self._searched_nearest(grid, coarse_grid, px, py, cx, cy, coarse, m, half, stride,
                                                 i_prev, xk, yk)
            nearest[k] = i_prev = i_local
            k += 1
            if k < len(x) and follows[k] and i_local == found_at[k - 1]:
                end = int(run_ends[np.searchsorted(run_ends, k)])
                nearest[k:end] = found[k:end]
                i_prev, k = found_at[end - 1], end
        return nearest

    def _in_window(self, index, i_prev, half: int, m: int):
        """Whether table index `index` is within `half` points of i_prev (around the end on a closed path): ints or
        arrays of them."""
        return (index - i_prev + half) % m <= 2 * half if self.closed else abs(index - i_prev) <= half

    def _searched_nearest(self, grid, coarse_grid, px, py, cx, cy, coarse, m: int, half: int, stride: int,
                          i_prev: int | None, xk: float, yk: float) -> int:
        """One sample's nearest table point by the rule (nearest_table_points), searched."""
        if i_prev is not None and half > GRID_WINDOW_MIN:
            i_local, d_local = self._nearest_in_window(grid, px, py, m, half, i_prev, xk, yk)
        elif i_prev is not None:  # a small table: measuring the whole window is cheaper
            idx = self._table_range(i_prev - half, i_prev + half + 1, m)
            d2 = (px[idx] - xk) ** 2 + (py[idx] - yk) ** 2
            j = int(np.argmin(d2))
            i_local, d_local = int(idx[j]), math.sqrt(float(d2[j]))
        # Elsewhere on the path (the other lobe of a figure-eight), a point clearly nearer (by 1 m and 10 %) takes
        # over: at the start, or once the airplane has left the branch it was near.
        if i_prev is None:
            d2c = (cx - xk) ** 2 + (cy - yk) ** 2
            jc = int(np.argmin(d2c))
        else:  # only a coarse point nearer than that can take over: the nearest of those, if any
            jc = _nearest_within(coarse_grid, cx, cy, xk, yk, min(d_local - 1.0, 0.9 * d_local))
        if jc is not None:
            idx = self._table_range(int(coarse[jc]) - stride, int(coarse[jc]) + stride + 1, m)
            d2 = (px[idx] - xk) ** 2 + (py[idx] - yk) ** 2
            i_local = int(idx[int(np.argmin(d2))])
        return i_local

    def track_errors(self, x: np.ndarray, y: np.ndarray, i_prev: int | None = None):
        """(s, cross-track, the last nearest table index) of track_errors() on the table, the search starting near
        table index `i_prev` (None: anywhere): each sample's nearest table point (nearest_table_points), then each
        position projected on the table's segment on either side of it (vectorised). The table is dense (<= 0.5 m),
        so the projection is the closest point to within a millimetre."""
        pts, s_tab = self._table_points, self._s
        m = len(s_tab) - 1 if self.closed else len(s_tab)  # a closed table repeats its first point at the end
        nearest = self.nearest_table_points(x, y, i_prev)
        # project on the segments before and after the nearest point; keep the nearer projection
        best_d2 = np.full(len(x), np.inf)
        s_out, e_out = np.full(len(x), np.nan), np.full(len(x), np.nan)  # NaN where a position is not a number
        for lo in (nearest - 1, nearest):
            if self.closed:
                a, b = lo % m, lo % m + 1
            else:
                a = np.clip(lo, 0, m - 2)
                b = a + 1
            ax, ay, bx, by = pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1]
            dx, dy = bx - ax, by - ay
            seg2 = np.maximum(dx * dx + dy * dy, 1e-300)
            u = ((x - ax) * dx + (y - ay) * dy) / seg2
            # within the segment, except beyond an open path's ends, where the end segment extends straight
            open_path = not self.closed
            u_lo = np.where(open_path & (a == 0), -np.inf, 0.0)
            u_hi = np.where(open_path & (b == m - 1), np.inf, 1.0)
            u = np.clip(u, u_lo, u_hi)
            qx, qy = ax + u * dx, ay + u * dy
            d2 = (x - qx) ** 2 + (y - qy) ** 2
            better = d2 < best_d2
            seg = np.sqrt(seg2)
            cross = ((x - qx) * -dy + (y - qy) * dx) / seg  # (p - q) . n, n = (-t_east, t_north): right of the path
            s_here = s_tab[a] + u * (s_tab[b] - s_tab[a])
            best_d2 = np.where(better, d2, best_d2)
            s_out = np.where(better, s_here, s_out)
            e_out = np.where(better, cross, e_out)
        return s_out, e_out, (int(nearest[-1]) if len(nearest) else i_prev)  # where the next piece's search starts

    def _wrap_diff(self, a, b):
        d = a - (b % self.length_m if self.closed else b)
        if self.closed:
            d = (d + 0.5 * self.length_m) % self.length_m - 0.5 * self.length_m
        return d


@dataclass(frozen=True)
class FigureEight(_TabulatedPath):
    """A lemniscate of Gerono: (a sin u, -(a/2) sin 2u) in its own axes, rotated so that it crosses its
    centre with tangent angle `heading_rad`; s = 0 at the crossing and the first lobe turns right.

    Its tightest turn is min_turn_radius_m (about a / 4.8): size it for the airplane's bank limit.
    """

    centre_x_m: float = 0.0
    centre_y_m: float = 0.0
    half_length_m: float = 200.0
    heading_rad: float = 0.0
    closed = True
    _n: int = field(default=20001, repr=False)

    def __post_init__(self):
        u = np.linspace(0.0, TWO_PI, self._n)
        speed = np.array([math.hypot(*self._d1(ui)) for ui in u])
        s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(u))])
        object.__setattr__(self, "_u", u)
        object.__setattr__(self, "_s", s)
        object.__setattr__(self, "length_m", float(s[-1]))
        object.__setattr__(self, "_table_points", np.array([self._xy(ui) for ui in u]))

    @property
    def _rotation(self) -> float:  # the local tangent at the crossing points at -45 deg
        return self.heading_rad + math.pi / 4

    def _d1(self, u):
        a = self.half_length_m
        return a * math.cos(u), -a * math.cos(2 * u)

    def _xy(self, u):
        a = self.half_length_m
        lx, ly = a * math.sin(u), -0.5 * a * math.sin(2 * u)
        c, s = math.cos(self._rotation), math.sin(self._rotation)
        return self.centre_x_m + c * lx - s * ly, self.centre_y_m + s * lx + c * ly

    def _u_of(self, s):
        return float(np.interp(self._locate(s), self._s, self._u))

    def point(self, s):
        return self._xy(self._u_of(s))

    def tangent_angle(self, s):
        return self._tangent_at(self._u_of(s))

    def _tangent_at(self, u):
        x1, y1 = self._d1(u)
        return wrap_angle(math.atan2(y1, x1) + self._rotation)

    def curvature(self, s):
        return self._curvature_at(self._u_of(s))

    def _curvature_at(self, u):
        a = self.half_length_m
        x1, y1 = self._d1(u)
        x2, y2 = -a * math.sin(u), 2 * a * math.sin(2 * u)
        return (x1 * y2 - y1 * x2) / (x1 * x1 + y1 * y1) ** 1.5

    def geometry(self, s):
        u = self._u_of(s)
        x, y = self._xy(u)
        return x, y, self._tangent_at(u), self._curvature_at(u)

    @property
    def min_turn_radius_m(self) -> float:
        return self.tightest_turn()[0]

    def tightest_turn(self):
        s_grid = np.linspace(0, self.length_m, 2001)
        k = [abs(self.curvature(s)) for s in s_grid]
        i = int(np.argmax(k))
        return float(1.0 / k[i]), float(s_grid[i])


@dataclass(frozen=True)
class Waypoints(_TabulatedPath):
    """A polyline through the waypoints with circular fillets of `fillet_radius_m` at the corners."""

    points_m: tuple[tuple[float, float], ...] = ((0.0, 0.0), (200.0, 0.0), (200.0, 200.0))
    fillet_radius_m: float = 40.0

    def __post_init__(self):
        segs = _fillet_segments(np.asarray(self.points_m, dtype=float), self.fillet_radius_m)
        starts = np.concatenate([[0.0], np.cumsum([sg.length for sg in segs])])
        object.__setattr__(self, "_segments", segs)
        object.__setattr__(self, "_starts", starts)
        object.__setattr__(self, "length_m", float(starts[-1]))
        # The closest-point table: every 0.5 m, at most TABLE_MAX points, each segment sampled with numpy (a
        # point-by-point table of a long path took minutes at validation).
        s_tab = np.linspace(0.0, self.length_m, min(TABLE_MAX, max(200, int(self.length_m / 0.5))))
        object.__setattr__(self, "_s", s_tab)
        object.__setattr__(self, "_table_points", self._points_at(s_tab))

    def _points_at(self, s_tab: np.ndarray) -> np.ndarray:
        """p(s) for sorted s within [0, length], segment by segment: the same formulas as point()."""
        out = np.empty((len(s_tab), 2))
        index = np.clip(np.searchsorted(self._starts, s_tab, side="right") - 1, 0, len(self._segments) - 1)
        for i, seg in enumerate(self._segments):
            mask = index == i
            ds = s_tab[mask] - self._starts[i]
            if isinstance(seg, _Arc):
                a = seg.angle0 + seg.direction * ds / seg.radius
                out[mask, 0], out[mask, 1] = seg.cx + seg.radius * np.cos(a), seg.cy + seg.radius * np.sin(a)
            else:
                out[mask, 0] = seg.x0 + ds * math.cos(seg.heading)
                out[mask, 1] = seg.y0 + ds * math.sin(seg.heading)
        return out

    def tightest_turn(self):
        arcs = [(seg.radius, float(start)) for seg, start in zip(self._segments, self._starts, strict=False)
                if isinstance(seg, _Arc)]
        return min(arcs) if arcs else (math.inf, 0.0)

    def leg_of(self, s):
        """Leg k runs from waypoint k to k + 1. Legs meet at the point of the path closest to each inner waypoint:
        the middle of its fillet, or the waypoint itself where the path goes straight through it."""
        corners, hint = [], 0.0
        for a, b in zip(self.points_m[:-1], self.points_m[1:-1], strict=False):
            hint += math.dist(a, b)
            corners.append(self.closest_s(b[0], b[1], s_hint=hint))
        return 1 + int(np.searchsorted(corners, s, side="right")), len(self.points_m) - 1

    def _segment(self, s):
        i = int(np.searchsorted(self._starts, s, side="right")) - 1
        i = min(max(i, 0), len(self._segments) - 1)
        return self._segments[i], s - float(self._starts[i])  # a Python float (see _fillet_segments)

    def point(self, s):
        seg, ds = self._segment(s)
        return seg.point(ds)

    def tangent_angle(self, s):
        seg, ds = self._segment(s)
        return seg.tangent(ds)

    def curvature(self, s):
        seg, ds = self._segment(s)
        return self._segment_curvature(seg, ds)

    @staticmethod
    def _segment_curvature(seg, ds):
        if ds < 0 or ds > seg.length:  # beyond the ends: the straight extension
            return 0.0
        return seg.curvature

    def geometry(self, s):
        seg, ds = self._segment(s)
        x, y = seg.point(ds)
        return x, y, seg.tangent(ds), self._segment_curvature(seg, ds)


@dataclass(frozen=True)
class _Straight:
    x0: float
    y0: float
    heading: float
    length: float
    curvature: float = 0.0

    def point(self, ds):
        return self.x0 + ds * math.cos(self.heading), self.y0 + ds * math.sin(self.heading)

    def tangent(self, ds):
        return self.heading


@dataclass(frozen=True)
class _Arc:
    cx: float
    cy: float
    radius: float
    angle0: float  # of the start point, seen from the centre
    direction: float  # +1 clockwise (right turn), -1 counter-clockwise
    length: float

    @property
    def curvature(self):
        return self.direction / self.radius

    def point(self, ds):
        if ds > self.length:  # past the end: straight on along the end tangent
            x, y = self.point(self.length)
            h = self.tangent(self.length)
            return x + (ds - self.length) * math.cos(h), y + (ds - self.length) * math.sin(h)
        a = self.angle0 + self.direction * ds / self.radius
        return self.cx + self.radius * math.cos(a), self.cy + self.radius * math.sin(a)

    def tangent(self, ds):
        a = self.angle0 + self.direction * min(ds, self.length) / self.radius
        return wrap_angle(a + self.direction * 0.5 * math.pi)


def _fillet_segments(pts: np.ndarray, radius: float) -> list:
    if len(pts) < 2:
        raise ValueError("waypoints: need at least two points")
    # Segments hold Python floats, not numpy scalars: the law's exact sign, (x > 0) - (x < 0), is an int for a
    # float and a TypeError for a numpy bool.
    headings = [math.atan2(float(b[1] - a[1]), float(b[0] - a[0])) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    segs: list = []
    cursor = pts[0].copy()
    for i in range(1, len(pts) - 1):
        h_in, h_out = headings[i - 1], headings[i]
        turn = wrap_angle(h_out - h_in)
        if abs(turn) < 1e-9:
            continue
        cut = radius * math.tan(abs(turn) / 2.0)  # distance from the corner to each tangent point
        leg_in = float(np.linalg.norm(pts[i] - cursor))
        leg_out = float(np.linalg.norm(pts[i + 1] - pts[i]))
        if cut > leg_in + 1e-9 or cut > leg_out + 1e-9:
            raise ValueError(f"waypoints: fillet of radius {radius} m does not fit at corner {i}")
        t_in = pts[i] - cut * np.array([math.cos(h_in), math.sin(h_in)])
        if leg_in - cut > 1e-9:
            segs.append(_Straight(float(cursor[0]), float(cursor[1]), h_in, leg_in - cut))
        d = 1.0 if turn > 0 else -1.0
        normal = h_in + d * 0.5 * math.pi  # towards the centre
        cx, cy = float(t_in[0]) + radius * math.cos(normal), float(t_in[1]) + radius * math.sin(normal)
        angle0 = math.atan2(float(t_in[1]) - cy, float(t_in[0]) - cx)
        segs.append(_Arc(cx, cy, radius, angle0, d, radius * abs(turn)))
        cursor = pts[i] + cut * np.array([math.cos(h_out), math.sin(h_out)])
    last = float(np.linalg.norm(pts[-1] - cursor))
    segs.append(_Straight(float(cursor[0]), float(cursor[1]), headings[-1], last))
    return segs
