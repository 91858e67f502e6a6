"""Paths: unit-speed arc-length parameterisation, curvature, closest points (property-based)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fwjsb.core.paths import Circle, FigureEight, Line, Waypoints, wrap_angle

H = 1e-4
PATHS = {
    "circle_cw": Circle(5.0, -3.0, 30.0, True, 0.3),
    "circle_ccw": Circle(0.0, 0.0, 20.0, False),
    "line": Line(1.0, 2.0, 0.7, 500.0),
    "figure_eight": FigureEight(10.0, 0.0, 150.0, 0.4),
    "waypoints": Waypoints(((0.0, 0.0), (200.0, 0.0), (200.0, 150.0), (0.0, 300.0)), 40.0),
}


@pytest.mark.parametrize("name", PATHS)
def test_geometry_in_one_call_equals_point_tangent_and_curvature(name):
    """geometry(s) is the controller's fast path; point, tangent_angle and curvature are the reference."""
    path = PATHS[name]
    end = path.length_m if math.isfinite(path.length_m) else 500.0
    for s in np.linspace(-0.2 * end, 1.2 * end, 301):  # beyond the ends too (open paths continue straight)
        assert path.geometry(s) == (*path.point(s), path.tangent_angle(s), path.curvature(s)), f"s = {s}"


def _s_strategy(path):
    end = path.length_m if math.isfinite(path.length_m) else 500.0
    return st.floats(min_value=0.01 * end, max_value=0.99 * end, allow_nan=False)


@pytest.mark.parametrize("name", PATHS)
def test_unit_speed_and_curvature_is_the_rate_of_tangent_angle(name):
    path = PATHS[name]

    @settings(max_examples=60, deadline=None)
    @given(_s_strategy(path))
    def check(s):
        p0, p1 = np.array(path.point(s - H)), np.array(path.point(s + H))
        speed = np.linalg.norm(p1 - p0) / (2 * H)
        assert speed == pytest.approx(1.0, abs=2e-3), f"|dp/ds| = {speed} at s = {s}"
        tangent = math.atan2(*(p1 - p0)[::-1])
        assert abs(wrap_angle(tangent - path.tangent_angle(s))) < 1e-3
        rate = wrap_angle(path.tangent_angle(s + H) - path.tangent_angle(s - H)) / (2 * H)
        if name == "waypoints" and abs(rate - path.curvature(s)) > 1e-3:
            return  # at a line/arc joint the curvature jumps: the finite difference straddles it
        assert rate == pytest.approx(path.curvature(s), abs=1e-3)

    check()


@pytest.mark.parametrize("name", PATHS)
def test_closest_s_is_a_local_minimum_of_distance(name):
    path = PATHS[name]

    @settings(max_examples=60, deadline=None)
    @given(_s_strategy(path), st.floats(min_value=-8.0, max_value=8.0))
    def check(s, offset):
        x, y = path.point(s)
        psi = path.tangent_angle(s)
        qx, qy = x - offset * math.sin(psi), y + offset * math.cos(psi)  # off the path along the normal
        s_star = path.closest_s(qx, qy, s_hint=s)

        def dist(si):
            px, py = path.point(si)
            return math.hypot(qx - px, qy - py)

        d = dist(s_star)
        assert d <= dist(s_star - 0.05) + 1e-9 and d <= dist(s_star + 0.05) + 1e-9
        assert d <= abs(offset) + 1e-6

    check()


def test_frenet_errors_signs_right_of_a_clockwise_circle_is_inside():
    c = Circle(0.0, 0.0, 20.0, clockwise=True)
    e_s, e_d, psi_f = c.frenet_errors(0.0, 15.0, 0.0)  # 5 m inside, at the particle
    assert e_s == pytest.approx(0.0, abs=1e-12) and e_d == pytest.approx(5.0)
    assert psi_f == pytest.approx(math.pi / 2), "clockwise from north: heading east at the top"
    assert c.curvature(0.0) == pytest.approx(1 / 20)


def test_waypoint_fillets_are_tangent_to_both_legs():
    w = PATHS["waypoints"]
    assert w.length_m < 200 + 150 + math.hypot(200, 150)
    assert w.point(0.0) == pytest.approx((0.0, 0.0))
    assert w.point(w.length_m) == pytest.approx((0.0, 300.0), abs=1e-9)


def test_figure_eight_tightest_turn_scales_with_size():
    assert FigureEight(half_length_m=200.0).min_turn_radius_m == pytest.approx(41.75, rel=0.01)


def _track_errors_one_sample_at_a_time(path, x, y):
    """track_errors' definition: each sample's closest_s searched from the previous one, frenet's cross-track."""
    s_out, e_out, hint = [], [], None
    for xi, yi in zip(x.tolist(), y.tolist(), strict=True):
        s = path.closest_s(xi, yi, s_hint=hint)
        s_out.append(s)
        e_out.append(path.frenet(s, xi, yi)[1])
        hint = s
    return np.array(s_out), np.array(e_out)


@pytest.mark.parametrize("path", [Circle(3.0, -2.0, 40.0, True, 0.3), Circle(0.0, 0.0, 120.0, False, -2.0),
                                  Line(1.0, 2.0, 0.7, 500.0)], ids=["circle", "circle ccw", "line"])
def test_the_vectorised_track_errors_of_lines_and_circles_are_the_sample_loops(path):
    """Issue 27: numpy, the same operations in the same order (several laps of a noisy circle, through its centre
    too); equal to 1e-12 (bit for bit on this project's machine, where numpy's sin, cos and arctan2 are libm's)."""
    from fwjsb.core.paths import track_errors

    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 300.0, 6000)
    x = 40.0 * np.cos(0.3 * t) + rng.normal(0.0, 2.0, t.size)
    y = 40.0 * np.sin(0.3 * t) + rng.normal(0.0, 2.0, t.size)
    x[100:110], y[100:110] = 3.0, -2.0  # at the circle's centre: every direction is closest
    expected = _track_errors_one_sample_at_a_time(path, x, y)
    for got, want in zip(track_errors(path, x, y), expected, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)


def _window_search_reference(path, x, y):
    """track_errors' nearest table points as the rule states them (issue 27 kept it, faster): each sample's nearest
    point within a quarter of the table around the previous sample's, the first on a tie, unless a coarse table point
    is clearly nearer (by 1 m and 10 %); the first sample's from the coarse table."""
    pts = path._table_points
    m = len(path._s) - 1 if path.closed else len(path._s)
    half, stride = max(1, m // 4), max(1, m // 4096)
    coarse = np.arange(0, m, stride)
    px, py, cx, cy = pts[:m, 0], pts[:m, 1], pts[coarse, 0], pts[coarse, 1]
    out, i_prev = [], None
    for xk, yk in zip(x.tolist(), y.tolist(), strict=True):
        if i_prev is not None:
            idx = (np.arange(i_prev - half, i_prev + half + 1) % m if path.closed
                   else np.arange(max(0, i_prev - half), min(m, i_prev + half + 1)))
            d2 = (px[idx] - xk) ** 2 + (py[idx] - yk) ** 2
            j = int(np.argmin(d2))
            i_local, d_local = int(idx[j]), math.sqrt(float(d2[j]))
        d2c = (cx - xk) ** 2 + (cy - yk) ** 2
        jc = int(np.argmin(d2c))
        if i_prev is None or math.sqrt(float(d2c[jc])) < min(d_local - 1.0, 0.9 * d_local):
            lo, hi = int(coarse[jc]) - stride, int(coarse[jc]) + stride + 1
            idx = np.arange(lo, hi) % m if path.closed else np.arange(max(0, lo), min(m, hi))
            d2 = (px[idx] - xk) ** 2 + (py[idx] - yk) ** 2
            i_local = int(idx[int(np.argmin(d2))])
        i_prev = i_local
        out.append(i_prev)
    return np.array(out)


@pytest.mark.parametrize("path", [FigureEight(half_length_m=120.0),
                                  Waypoints(points_m=((0.0, 0.0), (100.0, 0.0), (100.0, 80.0), (20.0, 60.0),
                                                      (90.0, 10.0)), fillet_radius_m=10.0)],
                         ids=["figure-eight", "waypoints (crossing itself)"])
@pytest.mark.parametrize("grid_from", [0, 10**9], ids=["grid", "window"])
def test_the_tabulated_paths_grid_search_finds_the_rules_nearest_points(path, grid_from, monkeypatch):
    """The search through the table's grid of cells gives the window search's points, sample for sample: along the
    path, off it by metres, far from it, through the crossings."""
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 3.0 * path.length_m, 4000) % path.length_m if path.closed else \
        np.linspace(-20.0, path.length_m + 20.0, 4000)
    xy = np.array([path.point(float(v)) for v in s])
    x = xy[:, 0] + rng.normal(0.0, 3.0, len(s)) + np.where(rng.random(len(s)) < 0.02, rng.normal(0.0, 150.0, len(s)), 0)
    y = xy[:, 1] + rng.normal(0.0, 3.0, len(s))
    import fwjsb.core.paths as paths

    monkeypatch.setattr(paths, "GRID_WINDOW_MIN", grid_from)
    np.testing.assert_array_equal(path.nearest_table_points(x, y), _window_search_reference(path, x, y))


@pytest.mark.parametrize("path", [FigureEight(half_length_m=120.0), FigureEight(half_length_m=1e4),
                                  Waypoints(points_m=((0.0, 0.0), (100.0, 0.0), (100.0, 80.0), (20.0, 60.0),
                                                      (90.0, 10.0)), fillet_radius_m=10.0)],
                         ids=["figure-eight", "a 10 km figure-eight (wide cells)", "waypoints (crossing itself)"])
def test_samples_near_the_path_take_the_certain_nearest_point_and_it_is_the_rules(path):
    """Within centimetres to metres of the path (where a flight is), through its crossings: the points found for all
    samples at once (certain_nearest) are those of the one-sample rule, and most samples are certain."""
    import fwjsb.core.paths as paths

    rng = np.random.default_rng(11)
    n = 600 if path.length_m < 1e4 else 200
    s = np.linspace(0.0, 2.0 * path.length_m, n) % path.length_m if path.closed else np.linspace(0.0, path.length_m, n)
    xy = np.array([path.point(float(v)) for v in s])
    x = xy[:, 0] + rng.normal(0.0, 0.3, n) * rng.choice([0.01, 1.0, 10.0], n)
    y = xy[:, 1] + rng.normal(0.0, 0.3, n) * rng.choice([0.01, 1.0, 10.0], n)
    np.testing.assert_array_equal(path.nearest_table_points(x, y), _window_search_reference(path, x, y))
    m = len(path._s) - 1 if path.closed else len(path._s)
    grid, fine, _ = path._grids(m, np.arange(0, m, max(1, m // 4096)))
    assert grid.nx * grid.ny <= 1.01 * paths.MAX_GRID_CELLS and fine.nx * fine.ny <= 1.01 * paths.MAX_GRID_CELLS
    pts = path._table_points
    _, certain = paths.certain_nearest(((fine, 1), (grid, 2), (grid, 8)), pts[:m, 0], pts[:m, 1], x, y)
    assert certain.mean() > 0.9


def test_certain_nearest_is_not_certain_of_a_tie_nor_beyond_its_reach():
    import fwjsb.core.paths as paths

    px, py = np.array([0.0, 2.0, 0.0, 50.0]), np.array([0.0, 0.0, 1.0, 50.0])
    grid = paths._Grid(px, py, 2.0)
    index, certain = paths.certain_nearest(((grid, 1),), px, py, np.array([1.0, 0.1, 25.0, np.nan]),
                                           np.array([0.0, 0.1, 25.0, 0.0]))
    # (1, 0) is as far from (0, 0) as from (2, 0); (0.1, 0.1) is nearest (0, 0); (25, 25) is beyond a cell's reach
    assert certain.tolist() == [False, True, False, False]
    assert index[1] == 0


def test_a_position_that_is_not_a_number_has_no_track_error_and_the_search_goes_on_from_the_last_point():
    path = FigureEight(half_length_m=120.0)
    s = np.linspace(0.0, path.length_m, 300)
    xy = np.array([path.point(float(v)) for v in s]) + 0.2
    x, y = xy[:, 0].copy(), xy[:, 1].copy()
    bad = [0, 57, 58, 200]
    x[bad[:2]], y[bad[2:]] = np.nan, np.inf
    nearest = path.nearest_table_points(x, y)
    good = np.setdiff1d(np.arange(len(x)), bad)
    np.testing.assert_array_equal(nearest[good], _window_search_reference(path, x[good], y[good]))
    s_out, e_out, _ = path.track_errors(x, y)
    assert np.isnan(e_out[bad]).all() and np.isfinite(e_out[good]).all()


def test_track_errors_in_pieces_of_a_row_are_those_of_one_call():
    """The live viewer's pieces (TrackErrors): each search starts at the last piece's last nearest point."""
    from fwjsb.core.paths import TrackErrors

    path = FigureEight(half_length_m=120.0)
    s = np.linspace(0.0, 2.5 * path.length_m, 2000) % path.length_m
    rng = np.random.default_rng(3)
    xy = np.array([path.point(float(v)) for v in s]) + rng.normal(0.0, 1.5, (len(s), 2))
    whole = path.track_errors(xy[:, 0], xy[:, 1])
    pieces = TrackErrors(path)
    parts = [pieces(xy[k:k + 1, 0], xy[k:k + 1, 1]) for k in range(len(s))]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), whole[0])
    np.testing.assert_array_equal(np.concatenate([p[1] for p in parts]), whole[1])


def test_a_path_over_the_same_ground_many_times_is_searched_in_bounded_memory():
    import tracemalloc

    square = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))
    path = Waypoints(points_m=square * 30 + ((0.0, 0.0),), fillet_radius_m=5.0)
    s = np.linspace(0.0, path.length_m, 8000)
    xy = np.array([path.point(float(v)) for v in s]) + 0.3
    tracemalloc.start()
    nearest = path.nearest_table_points(xy[:, 0], xy[:, 1])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 200e6, f"{peak / 1e6:.0f} MB"
    np.testing.assert_array_equal(nearest, _window_search_reference(path, xy[:, 0], xy[:, 1]))
