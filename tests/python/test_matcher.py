"""ScanMatcher: the C++ suite's known answers, result fields, batch, threads, GIL, bad input."""

import math
import sys
import threading
import time

import numpy as np
import pytest

import nlocsm
from conftest import (RESOLUTION, corridor, make_trials, rotation_error, simulate_scan,
                      translation_error)

DEFAULT = nlocsm.MatchConfig.default()
# Gauss-Newton stops once a step moves less than convergence_cell_fraction of a cell (0.25 mm on
# these 5 cm grids), a rotation measured at the scan's RMS radius. With the walls on cell
# centres nothing else limits the error, so the bounds are a few such steps.
CONVERGED = DEFAULT.refiner.convergence_cell_fraction * RESOLUTION
NOISE = 0.0005  # 0.5 mm range noise as in the shipped cases


def rms_radius(points):
    return float(np.sqrt((points ** 2).sum(axis=1).mean()))


def run(matcher, trials):
    """Translation errors and rotation errors seen at the scan's RMS radius (both metres)."""
    trans, rot = [], []
    for truth, initial, points in trials:
        r = matcher.match(points, initial)
        assert r.pose.is_finite() and r.status == "ok", r
        trans.append(translation_error(r.pose, truth))
        rot.append(rotation_error(r.pose, truth) * rms_radius(points))
    return np.array(trans), np.array(rot)


@pytest.mark.parametrize("scene_name", ["corner", "indoor"])
def test_window_offsets_are_recovered_below_a_millimetre(scene_name, seed, request):
    scene = request.getfixturevalue(scene_name)
    trials = make_trials(scene, 40, 0.0, np.random.default_rng(seed))
    trans, rot = run(nlocsm.ScanMatcher(scene.grid, DEFAULT), trials)
    assert np.median(trans) < CONVERGED, trans  # a quarter of a millimetre
    assert trans.max() < 8 * CONVERGED, trans  # 2 mm for the odd slow convergence
    assert rot.max() < 8 * CONVERGED, rot


@pytest.mark.parametrize("scene_name", ["corner", "indoor"])
def test_range_noise_adds_its_share(scene_name, seed, request):
    scene = request.getfixturevalue(scene_name)
    trials = make_trials(scene, 40, NOISE, np.random.default_rng(seed + 1))
    trans, rot = run(nlocsm.ScanMatcher(scene.grid, DEFAULT), trials)
    # Averaged over the scan's points the noise moves the pose by about NOISE / sqrt(points).
    share = 3 * NOISE / math.sqrt(DEFAULT.max_points)
    assert np.median(trans) < CONVERGED + share, trans
    assert trans.max() < 8 * CONVERGED + 3 * NOISE, trans
    assert rot.max() < 8 * CONVERGED + 3 * NOISE, rot


def test_conventional_csm_is_exact_to_its_grid(indoor, seed):
    c = nlocsm.MatchConfig(algorithm=nlocsm.Algorithm.CSM)
    c.window.angular_step_rad = 0.005
    trials = make_trials(indoor, 10, 0.0, np.random.default_rng(seed + 2))
    m = nlocsm.ScanMatcher(indoor.grid, c)
    errors = []
    for truth, initial, points in trials:
        r = m.match(points, initial)
        assert r.status == "ok" and r.iterations == 0  # no Gauss-Newton after the search
        errors.append((abs(r.pose.x - truth[0]), abs(r.pose.y - truth[1]),
                       rotation_error(r.pose, truth)))
    errors = np.array(errors)
    # The nearest candidate of its grid is half a step from the truth, but on the quantised map
    # a neighbour can score as well: within a cell in x and y, and in theta within half a step
    # plus the turn over which points at the scan's RMS radius stay within half a cell.
    radius = min(rms_radius(p) for _, _, p in trials)
    bounds = [RESOLUTION, RESOLUTION, c.window.angular_step_rad / 2 + RESOLUTION / 2 / radius]
    assert (errors.max(axis=0) <= bounds).all(), errors
    assert (np.median(errors[:, :2], axis=0) <= RESOLUTION / 2).all(), errors


def test_result_fields_and_hessian(corner):
    truth = (7.992798, 14.028616, math.radians(0.0594))  # the paper's corner match
    points = simulate_scan(corner, truth)
    m = nlocsm.ScanMatcher(corner.grid)
    r = m.match(points, nlocsm.Pose2D(7.90, 14.10, math.radians(0.5)))
    assert r.status == "ok" and r.ok and r.message == "" and r.rank == 3
    assert translation_error(r.pose, truth) < 8 * CONVERGED
    assert -math.pi < r.pose.theta <= math.pi
    # Points on the p = 0.9 walls, read by bilinear interpolation at the matched pose.
    assert 0.85 < r.score <= 0.91
    assert r.coarse_score > 0 and translation_error(r.coarse_pose, truth) < 0.2
    assert r.iterations > 0 and r.evaluations >= r.iterations
    assert r.points_used == len(points) and r.points_dropped == 0
    h = r.hessian
    assert h.shape == (3, 3) and h.dtype == np.float64
    np.testing.assert_array_equal(h, h.T)
    assert np.linalg.eigvalsh(h).min() > 0  # fully observed: positive definite
    # A second identical match gives bit-identical results (buffers reused, nothing left over).
    r2 = m.match(points.copy(), (7.90, 14.10, math.radians(0.5)))
    np.testing.assert_array_equal(r2.hessian, h)
    assert tuple(r2.pose) == tuple(r.pose) and r2.score == r.score
    assert "status='ok'" in repr(r)
    # The hessian is a fresh copy each time.
    h[0, 0] = -1.0
    assert r.hessian[0, 0] != -1.0


def test_float32_points_match_like_their_float64_values(corner):
    points = simulate_scan(corner, (5.0, 8.0, 0.3))
    m = nlocsm.ScanMatcher(corner.grid)
    p32 = points.astype(np.float32)
    r32 = m.match(p32, (5.1, 7.9, 0.35))
    r64 = m.match(p32.astype(np.float64), (5.1, 7.9, 0.35))
    assert tuple(r32.pose) == tuple(r64.pose)
    assert translation_error(r32.pose, (5.0, 8.0)) < 8 * CONVERGED


def test_strided_and_list_points_match_like_contiguous_ones(corner):
    points = simulate_scan(corner, (5.0, 8.0, 0.3))
    m = nlocsm.ScanMatcher(corner.grid)
    want = tuple(m.match(points, (5.1, 7.9, 0.35)).pose)
    wide = np.zeros((len(points), 5))
    wide[:, 1], wide[:, 3] = points[:, 0], points[:, 1]
    assert tuple(m.match(wide[:, 1::2], (5.1, 7.9, 0.35)).pose) == want
    assert tuple(m.match(np.asfortranarray(points), np.array([5.1, 7.9, 0.35])).pose) == want
    assert tuple(m.match(points.tolist(), [5.1, 7.9, 0.35]).pose) == want


def test_degenerate_corridor_surfaces_its_status(seed):
    scene = corridor()
    rng = np.random.default_rng(seed)
    m = nlocsm.ScanMatcher(scene.grid)
    truth = (rng.uniform(11, 20), rng.uniform(1, 2), rng.uniform(-0.1, 0.1))
    r = m.match(simulate_scan(scene, truth), (truth[0] + 0.1, truth[1] - 0.1, truth[2] + 0.05))
    assert r.status == "degenerate" and r.rank == 2 and not r.ok
    assert "observes only 2 of 3" in r.message
    assert abs(r.pose.y - truth[1]) < 8 * CONVERGED
    assert np.isfinite(r.hessian).all()


def test_batch_equals_individual_matches(indoor, seed):
    trials = make_trials(indoor, 12, NOISE, np.random.default_rng(seed + 3))
    m = nlocsm.ScanMatcher(indoor.grid)
    single = [m.match(p, i) for _, i, p in trials]
    scans = [p for _, _, p in trials]
    for initials in (np.array([i for _, i, _ in trials]), [nlocsm.Pose2D(*i) for _, i, _ in trials]):
        batch = m.match_batch(scans, initials)
        assert isinstance(batch, list) and len(batch) == len(trials)
        for a, b in zip(single, batch):
            assert (tuple(a.pose), a.score, a.status, a.iterations, a.evaluations) == \
                (tuple(b.pose), b.score, b.status, b.iterations, b.evaluations)
            np.testing.assert_array_equal(a.hessian, b.hessian)
    assert m.match_batch([], np.zeros((0, 3))) == []


def test_threads_sharing_one_matcher_equal_sequential_calls(indoor, seed):
    # Without the matcher's lock, concurrent calls (the GIL released) would share its buffers.
    trials = make_trials(indoor, 30, NOISE, np.random.default_rng(seed + 4))
    scans, initials = [p for _, _, p in trials], [i for _, i, _ in trials]
    m = nlocsm.ScanMatcher(indoor.grid)
    expected = [m.match(p, i) for p, i in zip(scans, initials)]
    key = lambda r: (tuple(r.pose), r.score, r.iterations, r.hessian.tobytes())  # noqa: E731
    n_threads, reps = 4, 12
    results, errors = {}, []
    start = threading.Barrier(n_threads)

    def worker(t):
        try:
            start.wait()
            got = []
            for rep in range(reps):
                # Mostly batches (long stretches without the GIL), some single calls between.
                if (t + rep) % 3 == 0:
                    got += [m.match(p, i) for p, i in zip(scans, initials)]
                else:
                    got += m.match_batch(scans, initials)
            results[t] = got
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(t,)) for t in range(n_threads)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for t in range(n_threads):
        assert [key(r) for r in results[t]] == [key(r) for r in expected] * reps, f"thread {t}"


def longest_pause_of_python_while(call):
    """Runs call() in a thread; returns (its duration, the longest gap between iterations of a
    Python loop on this thread meanwhile). A call holding the GIL stalls the loop throughout."""
    done = threading.Event()
    span = []

    def target():
        t0 = time.perf_counter()
        call()
        span.append(time.perf_counter() - t0)
        done.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        thread = threading.Thread(target=target)
        last, gap = time.perf_counter(), 0.0
        thread.start()
        while not done.is_set():
            now = time.perf_counter()
            gap, last = max(gap, now - last), now
        thread.join()
    finally:
        sys.setswitchinterval(old)
    return span[0], gap


def test_the_gil_is_released_while_matching(indoor, seed):
    # A wide window makes a single match slow enough to measure against the loop's gaps.
    c = nlocsm.MatchConfig(algorithm=nlocsm.Algorithm.CSM)
    c.window.linear_window_m, c.window.angular_window_rad = 3.0, 3.14
    m = nlocsm.ScanMatcher(indoor.grid, c)
    trials = make_trials(indoor, 2, 0.0, np.random.default_rng(seed + 5))
    _, initial, points = trials[0]
    duration, gap = longest_pause_of_python_while(lambda: m.match(points, initial))
    assert duration > 0.05, "the match is too quick to tell"
    assert gap < duration / 2, (duration, gap)
    scans, initials = [p for _, _, p in trials], [i for _, i, _ in trials]
    duration, gap = longest_pause_of_python_while(lambda: m.match_batch(scans, initials))
    assert gap < duration / 2, (duration, gap)


def test_nan_points_are_dropped_and_counted(corner):
    points = simulate_scan(corner, (5.0, 8.0, 0.3))
    m = nlocsm.ScanMatcher(corner.grid)
    bad = points.copy()
    bad[::10, 0] = np.nan
    bad[1::10, 1] = np.inf
    r = m.match(bad, (5.1, 7.9, 0.35))
    n_bad = len(points[::10]) + len(points[1::10])
    assert r.points_dropped == n_bad and r.points_used == len(points) - n_bad
    assert r.status == "ok" and translation_error(r.pose, (5.0, 8.0)) < 8 * CONVERGED
    r = m.match(np.full((5, 2), np.nan), (5.1, 7.9, 0.35))
    assert (r.status, r.points_used, r.points_dropped) == ("no_points", 0, 5)
    assert r.message == "no valid point in the scan"


def test_an_empty_scan_is_a_status_not_an_exception(corner):
    m = nlocsm.ScanMatcher(corner.grid)
    r = m.match(np.zeros((0, 2)), (5.0, 5.0, 0.0))
    assert r.status == "no_points" and tuple(r.pose) == (5.0, 5.0, 0.0)


def test_a_non_finite_initial_pose_is_a_status(corner):
    m = nlocsm.ScanMatcher(corner.grid)
    points = simulate_scan(corner, (5.0, 8.0, 0.3))
    r = m.match(points, (math.nan, 8.0, 0.3))
    assert r.status == "invalid_input" and r.message == "initial pose is not finite"
    assert r.pose.is_finite()


def test_scans_off_the_map_are_out_of_map(corner):
    m = nlocsm.ScanMatcher(corner.grid)
    r = m.match(np.array([[1.0, 0.0], [0.0, 1.0]]), (100.0, 100.0, 0.0))
    assert r.status == "out_of_map"


@pytest.mark.parametrize("points, error, message", [
    (np.zeros((5, 2), dtype=np.int32), TypeError, "float64 or float32 array of shape (N, 2), got dtype int32"),
    (np.zeros((5, 2), dtype=np.float16), TypeError, "got dtype float16"),
    (np.zeros((5, 2), dtype=complex), TypeError, "got dtype complex128"),
    ([[1, 2], [3, 4]], TypeError, "got dtype int64"),
    ("points", TypeError, "got dtype <U6"),
    (None, TypeError, "got dtype object"),
    (np.zeros((5, 3)), ValueError, "must have shape (N, 2) (one x, y row per point), got shape (5, 3)"),
    (np.zeros(10), ValueError, "got shape (10,)"),
    (np.zeros(0), ValueError, "got shape (0,)"),
    (np.zeros((2, 5, 2)), ValueError, "got shape (2, 5, 2)"),
    ([[1.0, 2.0], [3.0]], TypeError, "numpy cannot convert"),
])
def test_bad_points_raise(corner, points, error, message):
    m = nlocsm.ScanMatcher(corner.grid)
    with pytest.raises(error) as info:
        m.match(points, (5.0, 5.0, 0.0))
    assert str(info.value).startswith("points must") and message in str(info.value)


@pytest.mark.parametrize("initial, error, message", [
    ((1.0, 2.0), ValueError, "initial must be a Pose2D or (x, y, theta) (a sequence of 3 numbers), got 2 items"),
    (np.zeros(4), ValueError, "got 4 items"),
    ("abc", TypeError, "got str"),
    (5.0, TypeError, "got float"),
    ((1.0, "2", 3.0), TypeError, "got an item of type str"),
    ((1.0, None, 3.0), TypeError, "got an item of type NoneType"),
])
def test_bad_initial_poses_raise(corner, initial, error, message):
    m = nlocsm.ScanMatcher(corner.grid)
    with pytest.raises(error) as info:
        m.match(np.zeros((3, 2)), initial)
    assert message in str(info.value)


def test_bad_batches_raise(corner):
    m = nlocsm.ScanMatcher(corner.grid)
    scans = [np.zeros((3, 2)), np.zeros((4, 2))]
    with pytest.raises(ValueError, match="got 2 scans but 3 initial poses"):
        m.match_batch(scans, np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"initials must have shape \(M, 3\).*got shape \(2, 2\)"):
        m.match_batch(scans, np.zeros((2, 2)))
    with pytest.raises(TypeError, match="initials must be a numeric"):
        m.match_batch(scans, np.zeros((2, 3), dtype=bool))
    with pytest.raises(ValueError, match=r"initials\[1\] must be a Pose2D"):
        m.match_batch(scans, [(0, 0, 0), (0, 0)])
    with pytest.raises(ValueError, match=r"scans\[1\] must have shape \(N, 2\)"):
        m.match_batch([np.zeros((3, 2)), np.zeros((3, 3))], np.zeros((2, 3)))
    with pytest.raises(TypeError, match=r"scans\[0\] must be a float64 or float32"):
        m.match_batch([np.zeros((3, 2), dtype=int)], np.zeros((1, 3)))
    with pytest.raises(TypeError, match="scans must be a sequence"):
        m.match_batch(5, np.zeros((1, 3)))


def test_set_window_and_config(corner):
    m = nlocsm.ScanMatcher(corner.grid, nlocsm.MatchConfig(pool_factor=2))
    cfg = m.config
    assert cfg.pool_factor == 2
    cfg.pool_factor = 8  # a copy: the matcher keeps its own
    assert m.config.pool_factor == 2
    m.set_window(nlocsm.SearchWindow(linear_window_m=0.5))
    assert m.config.window.linear_window_m == 0.5
    with pytest.raises(ValueError, match="linear window must be in"):
        m.set_window(nlocsm.SearchWindow(linear_window_m=math.nan))
    assert m.config.window.linear_window_m == 0.5
    np.testing.assert_array_equal(m.grid.cells(), corner.grid.cells())
    assert "ScanMatcher(grid=Grid(width=200, height=320" in repr(m)


def test_a_wider_window_reaches_a_farther_initial_pose(corner):
    truth = (5.0, 8.0, 0.3)
    points = simulate_scan(corner, truth)
    initial = (5.6, 8.0, 0.3)  # 60 cm off: outside the default 25 cm window
    m = nlocsm.ScanMatcher(corner.grid)
    assert translation_error(m.match(points, initial).pose, truth) > 0.1
    m.set_window(nlocsm.SearchWindow(linear_window_m=0.8))
    assert translation_error(m.match(points, initial).pose, truth) < 8 * CONVERGED
