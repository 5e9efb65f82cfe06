"""Slam: streaming SLAM on a floor built in numpy (poses, map, covariance, stamps, state files,
bad input, threads and the GIL), the Carmen reader, and examples/python/slam_log.py = the CLI."""

import copy
import gzip
import math
import os
import pickle
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import nlocsm
from conftest import RESOLUTION, Scene, box, cast_ranges, corridor, rectangle

SOURCE_DIR = Path(os.environ.get("NLOCSM_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCRIPT = SOURCE_DIR / "examples/python/slam_log.py"
DATASETS = Path(os.environ.get("NLOCSM_SHARED_DIR", SOURCE_DIR.parent / "shared")) / "datasets"
CLI = os.environ.get("NLOCSM_CLI", "")
needs_cli = pytest.mark.skipif(not (CLI and os.access(CLI, os.X_OK)),
                               reason="needs the nlocsm CLI (NLOCSM_CLI)")

RANGE_SIGMA = 0.01  # m, as the C++ suite's synthetic log
NO_RETURN = 81.83  # the intel log's no-return code
MIN_RANGE = nlocsm.SlamConfig().min_range_m


class Flaser:
    """A Carmen FLASER: 180 readings from -90 degrees, one degree apart (+90 left out)."""
    beams = 180
    angle_min = -math.pi / 2
    angle_increment = math.pi / 180
    range_min = 0.05
    range_max = 25.0


def floor():
    """A 14 m x 10 m floor around a 6 m x 3 m block (a loop to close), with boxes along the
    walls and two slanted corners, so that every pose sees structure in both directions."""
    walls = rectangle((0.0, 0.0), (14.0, 10.0)) + rectangle((4.0, 3.5), (10.0, 6.5))
    walls += [((0.0, 7.0), (1.2, 8.2)), ((14.0, 2.5), (13.2, 3.5))]
    for x in (2.5, 7.0, 11.5):
        walls += box((x, 0.4), (0.6, 0.8), 0.0) + box((x + 1.0, 9.5), (0.5, 1.0), 0.0)
    walls += box((0.5, 3.0), (1.0, 0.6), 0.3) + box((13.5, 7.0), (1.0, 0.8), -0.2)
    return Scene(walls, 280, 200)


# Once and a bit around the block, so that the second pass closes the loop.
LOOP = [(2.0, 1.75), (12.0, 1.75), (12.0, 8.25), (2.0, 8.25), (2.0, 1.75), (12.0, 1.75)]


def ramp(total, top):
    """Steps summing to `total` that speed up to `top` and slow down again, as a robot drives."""
    a, b = top / 3, 2 * top / 3
    if total <= 2 * (a + b):
        n = max(1, math.ceil(total / a))
        return [total / n] * n
    n = math.ceil((total - 2 * (a + b)) / top)
    return [a, b] + [(total - 2 * (a + b)) / n] * n + [b, a]


def drive(waypoints, step=0.25, turn=math.radians(12), heading=math.pi):
    """Poses through the waypoints: turn on the spot, then drive. It starts facing the near west
    wall: a first scan down a corridor alone would leave the first steps' x to its far end."""
    poses = [(waypoints[0][0], waypoints[0][1], heading)]
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        d = nlocsm.normalize_angle(math.atan2(b[1] - a[1], b[0] - a[0]) - heading)
        if abs(d) > 1e-9:
            for s in ramp(abs(d), turn):
                heading += math.copysign(s, d)
                poses.append((a[0], a[1], heading))
        length, done = math.hypot(b[0] - a[0], b[1] - a[1]), 0.0
        for s in ramp(length, step):
            done += s
            poses.append((a[0] + done / length * (b[0] - a[0]),
                          a[1] + done / length * (b[1] - a[1]), heading))
    return poses


def noisy_odometry(truth, rng):
    """Odometry poses from the true increments plus noise: 1 cm + 5 % of the distance,
    0.5 degree + 5 % of the turn (sigma), chained from the origin."""
    odom = [nlocsm.Pose2D()]
    for a, b in zip(truth[:-1], truth[1:]):
        inc = nlocsm.Pose2D(*a).inverse() * nlocsm.Pose2D(*b)
        st = 0.01 + 0.05 * math.hypot(inc.x, inc.y)
        sr = math.radians(0.5) + 0.05 * abs(inc.theta)
        noisy = nlocsm.Pose2D(inc.x + st * rng.normal(), inc.y + st * rng.normal(),
                              inc.theta + sr * rng.normal())
        odom.append((odom[-1] * noisy).normalized())
    return odom


def ranges_at(scene, pose, rng, laser=Flaser, dropout=0.0):
    """Noisy ranges (NaN: no return), a `dropout` share of the beams lost at random."""
    r = cast_ranges(scene, pose, RANGE_SIGMA, rng, laser)
    r[rng.random(r.shape) < dropout] = np.nan
    return r


def points_of(ranges, laser=Flaser):
    return nlocsm.points_from_ranges(ranges, laser.angle_min, laser.angle_increment,
                                     range_min=MIN_RANGE)


def relative_to_first(poses):
    """Poses in the first pose's frame: the SLAM map's frame."""
    first = nlocsm.Pose2D(*poses[0]).inverse()
    return np.array([tuple(first * nlocsm.Pose2D(*p)) for p in poses])


def position_errors(poses, truth):
    return np.hypot(poses[:, 0] - truth[:, 0], poses[:, 1] - truth[:, 1])


def aligned(poses, truth):
    """The poses' positions moved by the rigid transform that fits them to the truth's best
    (least squares): what is left is the map's distortion, not where its frame happened to
    start. Also returns that transform (a Pose2D)."""
    src, dst = poses[:, :2], truth[:, :2]
    ms, md = src.mean(axis=0), dst.mean(axis=0)
    h = (src - ms).T @ (dst - md)
    theta = math.atan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    t = md - rotation @ ms
    fit = nlocsm.Pose2D(t[0], t[1], theta)
    return fit.transform(src), fit


def step_errors(poses, truth):
    """Per-step relation errors: translation (m) and rotation (rad) of each increment."""
    trans, rot = [], []
    for k in range(1, len(truth)):
        a = nlocsm.Pose2D(*poses[k - 1]).inverse() * nlocsm.Pose2D(*poses[k])
        b = nlocsm.Pose2D(*truth[k - 1]).inverse() * nlocsm.Pose2D(*truth[k])
        trans.append(math.hypot(a.x - b.x, a.y - b.y))
        rot.append(abs(nlocsm.normalize_angle(a.theta - b.theta)))
    return np.array(trans), np.array(rot)


class LoopRun:
    """The floor driven around the loop: truth, odometry, scans, and a finished session."""

    def __init__(self, seed):
        rng = np.random.default_rng(seed)
        self.scene = floor()
        self.truth = drive(LOOP)
        self.odometry = noisy_odometry(self.truth, rng)
        self.scans = [points_of(ranges_at(self.scene, t, rng)) for t in self.truth]
        self.slam = nlocsm.Slam()
        self.updates = [self.slam.add_scan(float(k), p, odometry=o)
                        for k, (p, o) in enumerate(zip(self.scans, self.odometry))]
        self.slam.finish()


@pytest.fixture
def loop_run(seed):
    return LoopRun(seed)


# --- poses, map, covariance --------------------------------------------------------------------

def test_poses_follow_the_truth_far_better_than_odometry(loop_run):
    run = loop_run
    trajectory = run.slam.trajectory()
    assert trajectory.shape == (len(run.truth), 4) and trajectory.dtype == np.float64
    np.testing.assert_array_equal(trajectory[:, 0], np.arange(len(run.truth), dtype=float))
    truth = relative_to_first(run.truth)
    poses, odometry = trajectory[:, 1:], relative_to_first([tuple(o) for o in run.odometry])
    trans, rot = step_errors(poses, truth)
    errors = position_errors(aligned(poses, truth)[0], truth)
    odometry_errors = position_errors(aligned(odometry, truth)[0], truth)
    print(f"step error mean {trans.mean():.4f} m / {math.degrees(rot.mean()):.3f} deg, max "
          f"{trans.max():.4f} m; aligned position error mean {errors.mean():.4f} max "
          f"{errors.max():.4f} m; odometry's mean {odometry_errors.mean():.4f} m")
    # 5 cm cells and 1 cm range noise: a match is good to a fraction of a cell, and the loop
    # closures keep the whole within a cell or two.
    assert trans.mean() < RESOLUTION / 4, trans
    assert rot.mean() < math.radians(0.25), rot
    assert trans.max() < RESOLUTION, trans
    assert errors.mean() < RESOLUTION / 2 and errors.max() < 2 * RESOLUTION, errors
    assert errors.mean() < odometry_errors.mean() / 5, (errors.mean(), odometry_errors.mean())
    st = run.slam.stats()
    assert st["outcomes"] == {"first": 1, "matched": len(run.truth) - 1, "degenerate": 0,
                              "no_points": 0, "failed": 0}
    assert st["back_end"]["accepted"] > 0 and st["back_end"]["error"] == ""
    assert st["scans"] == len(run.truth) and 0 < st["nodes"] < len(run.truth)


def test_updates_report_every_scan(loop_run):
    run = loop_run
    assert [u.index for u in run.updates] == list(range(len(run.truth)))
    assert run.updates[0].outcome == "first" and run.updates[0].node
    assert sum(u.node for u in run.updates) == run.slam.stats()["nodes"]
    for u in run.updates:
        assert isinstance(u.pose, nlocsm.Pose2D) and u.pose.is_finite()
        # pose = map_to_local * local_pose; map_to_odom * odometry = pose.
        expected = (u.map_to_local * u.local_pose).normalized()
        assert np.allclose(tuple(u.pose), tuple(expected), atol=1e-9)
        odom = run.odometry[u.index]
        assert np.allclose(tuple((u.map_to_odom * odom).normalized()), tuple(u.pose), atol=1e-9)
        assert not u.odometry_rejected and not u.stamp_backwards
        assert u.outcome == "first" or (0.3 < u.score <= 1.0 and u.match_us > 0)
        assert isinstance(u.lag, nlocsm.SlamLag) and u.lag.nodes_waiting >= 0
        cov = u.covariance
        assert cov.shape == (3, 3) and cov.dtype == np.float64
        np.testing.assert_allclose(cov, cov.T, atol=1e-15)
        assert (np.linalg.eigvalsh(cov) > 0).all(), cov
    # The poses given live are near the final ones (the corrections come in as the worker goes;
    # before a loop closes, the drift is uncorrected).
    live = np.array([tuple(u.pose) for u in run.updates])
    differences = position_errors(live, run.slam.trajectory()[:, 1:])
    assert differences.max() < 10 * RESOLUTION, differences


def test_the_map_holds_the_walls(loop_run):
    run = loop_run
    grid = run.slam.map()
    assert isinstance(grid, nlocsm.Grid) and grid.resolution == RESOLUTION
    p = grid.probabilities()
    assert ((p > 0.45) & (p < 0.55)).any(), "unobserved cells are 0.5"
    j, i = np.nonzero(p > 0.65)
    assert len(i) > 1000, len(i)
    # Occupied cells' centres from the map frame to the floor's: the first pose's frame, and
    # the fit of the trajectory to the truth in it.
    fit = aligned(run.slam.trajectory()[:, 1:], relative_to_first(run.truth))[1]
    centres = np.stack([grid.origin[0] + (i + 0.5) * RESOLUTION,
                        grid.origin[1] + (j + 0.5) * RESOLUTION], axis=1)
    world = (nlocsm.Pose2D(*run.truth[0]) * fit).transform(centres)
    a, d = run.scene.walls[:, 0], run.scene.walls[:, 1] - run.scene.walls[:, 0]
    t = np.clip(np.einsum("pwk,wk->pw", world[:, None, :] - a, d) / (d * d).sum(axis=1), 0, 1)
    dist = np.linalg.norm(world[:, None, :] - (a + t[..., None] * d), axis=2).min(axis=1)
    print(f"{len(dist)} occupied cells, distance to the nearest wall: median {np.median(dist):.4f}"
          f" m, 99th percentile {np.percentile(dist, 99):.4f} m, max {dist.max():.4f} m")
    # Cell centres lie up to half a cell off a wall, and walls are a cell or two thick.
    assert np.median(dist) < 0.6 * RESOLUTION, dist
    assert np.percentile(dist, 99) < 2 * RESOLUTION, dist
    # Free space is free: the cells around the robot's path.
    for x, y, _ in run.truth[::20]:
        cell = grid.world_to_cell(*(nlocsm.Pose2D(*run.truth[0]).inverse().transform(
            np.array([[x, y]]))[0]))
        assert cell is not None and grid.probability(*cell) < 0.3


def test_no_map_before_a_scan_with_points():
    slam = nlocsm.Slam()
    assert slam.map() is None
    u = slam.add_scan(0.0, np.full((10, 2), np.nan))  # NaN points: dropped, not an error
    assert u.outcome == "no_points" and slam.map() is None
    u = slam.add_scan(1.0, np.array([[1.0, 0.0], [1.0, 0.05], [np.nan, 2.0]]))
    assert u.outcome == "first"
    assert isinstance(slam.map(), nlocsm.Grid)
    assert slam.stats()["outcomes"]["no_points"] == 1


class ForwardLaser(Flaser):
    range_max = 8.0  # neither end of the corridor in view


class RoundLaser(ForwardLaser):
    beams, angle_min = 360, -math.pi


@pytest.mark.parametrize("laser", [ForwardLaser, RoundLaser], ids=["180deg", "360deg"])
def test_covariance_is_larger_along_a_corridor(laser, seed):
    rng = np.random.default_rng(seed + 1)
    scene = corridor()  # 2 m x 30 m along x
    slam = nlocsm.Slam()
    updates, xs = [], np.arange(10.0, 20.0, 0.2)
    for k, x in enumerate(xs):
        r = ranges_at(scene, (x, 1.525, 0.0), rng, laser)
        # A forward laser sees where the map ends ahead: matched as a feature, it would hold
        # the robot back against its odometry.
        updates.append(slam.add_scan(0.1 * k, ranges=r, angle_min=laser.angle_min,
                                     angle_increment=laser.angle_increment,
                                     range_min=MIN_RANGE, range_max=laser.range_max,
                                     odometry=(x - 10.0, 0.0, 0.0)))
    slam.finish()
    for u in updates[5:]:
        assert u.outcome in ("matched", "degenerate"), u
        cov = u.covariance
        np.testing.assert_allclose(cov, cov.T, atol=1e-15)
        assert (np.linalg.eigvalsh(cov) > 0).all(), cov
        # Along the corridor (x) only the odometry and the cells' noise say anything; across it
        # the walls fix y.
        assert cov[0, 0] > 2 * cov[1, 1], cov
        values, vectors = np.linalg.eigh(cov[:2, :2])
        assert abs(vectors[0, 1]) > math.cos(math.radians(15)), cov  # the major axis is x's
        assert values[1] > 2 * values[0] and math.sqrt(values[0]) < RESOLUTION, cov
    poses = slam.trajectory()[:, 1:]
    assert np.abs(poses[:, 0] - (xs - 10.0)).max() < 4 * RESOLUTION, "the odometry carried x"
    assert np.abs(poses[:, 1]).max() < RESOLUTION / 2 and np.abs(poses[:, 2]).max() < 0.01


def test_stamps_are_kept_and_one_going_backwards_is_counted(seed):
    rng = np.random.default_rng(seed + 2)
    scene, truth = floor(), drive(LOOP)[:12]
    stamps = [0.0, 0.1, 0.2, 0.3, 0.25, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
    slam = nlocsm.Slam()
    updates = [slam.add_scan(s, points_of(ranges_at(scene, t, rng)), odometry=t)
               for s, t in zip(stamps, truth)]
    assert [u.stamp_backwards for u in updates] == [k == 4 for k in range(len(stamps))]
    assert updates[4].outcome == "matched"
    slam.finish()
    trajectory = slam.trajectory()
    assert trajectory.shape == (len(stamps), 4)
    np.testing.assert_array_equal(trajectory[:, 0], stamps)
    st = slam.stats()
    assert st["stamps_backwards"] == 1 and st["stamps_not_finite"] == 0 and st["scans"] == 12
    slam2 = nlocsm.Slam()
    slam2.add_scan(math.nan, np.array([[1.0, 0.0]]))
    assert slam2.stats()["stamps_not_finite"] == 1


def test_ranges_equal_their_points_and_runs_are_deterministic(seed):
    rng = np.random.default_rng(seed + 3)
    scene, truth = floor(), drive(LOOP)[:60]
    odometry = noisy_odometry(truth, rng)
    ranges = [ranges_at(scene, t, rng, dropout=0.05) for t in truth]

    def session(given):
        slam = nlocsm.Slam()
        for k, (r, o) in enumerate(zip(ranges, odometry)):
            if given == "ranges":
                slam.add_scan(float(k), ranges=r, angle_min=Flaser.angle_min,
                              angle_increment=Flaser.angle_increment, range_min=MIN_RANGE,
                              odometry=o)
            elif given == "points":
                slam.add_scan(float(k), points_of(r), odometry=o)
            else:
                slam.add_scan(float(k), points_of(r).astype(np.float32), odometry=o)
        slam.finish()
        return slam.trajectory()

    from_ranges = session("ranges")
    np.testing.assert_array_equal(from_ranges, session("ranges"))
    np.testing.assert_array_equal(session("points"), from_ranges)
    # float32 points are a few micrometres off, and so the poses, give or take.
    from_float32 = session("float32")
    assert position_errors(from_float32[:, 1:], from_ranges[:, 1:]).max() < RESOLUTION / 5
    # A list with None for no return is the same scan.
    slam = nlocsm.Slam()
    listed = [None if math.isnan(v) else float(v) for v in ranges[0]]
    u = slam.add_scan(0.0, ranges=listed, angle_min=Flaser.angle_min,
                      angle_increment=Flaser.angle_increment, range_min=MIN_RANGE)
    assert u.outcome == "first"


def test_every_stats_field_is_in_the_dict(loop_run):
    """The C++ structs' fields, read from the headers, all reach Python."""
    def fields(header, struct):
        text = (SOURCE_DIR / "include/nlocsm/slam" / header).read_text()
        body = re.search(r"struct " + struct + r" \{(.*?)\n\};", text, re.S).group(1)
        return set(re.findall(r"^\s+[\w:]+ (\w+)(?:\[\d+\])?(?: = [^;]+)?;", body, re.M))

    st = loop_run.slam.stats()
    assert set(st) == fields("slam.hpp", "SlamStats")
    assert set(st["back_end"]) == fields("slam_back_end.hpp", "BackEndStats")
    assert set(st["outcomes"]) == {"first", "matched", "degenerate", "no_points", "failed"}
    assert all(isinstance(v, (int, float)) for v in st["back_end"].values()
               if not isinstance(v, str))


# --- config -----------------------------------------------------------------------------------

def test_config_as_yaml(tmp_path):
    default = nlocsm.SlamConfig()
    assert repr(default) == "SlamConfig()" and default == nlocsm.SlamConfig.from_yaml("")
    text = default.to_yaml()
    assert "loop_closure:\n  enabled: true\n" in text and "  refiner:\n" in text
    assert nlocsm.SlamConfig.from_yaml(text) == default
    c = nlocsm.SlamConfig.from_yaml("grid:\n  resolution_m: 0.1\nloop_closure:\n  enabled: false\n")
    assert c.resolution_m == 0.1 and not c.loop_closure_enabled and c != default
    assert repr(c) == "SlamConfig(grid.resolution_m=0.1, loop_closure.enabled=false)"
    path = tmp_path / "slam.yaml"
    path.write_text(c.to_yaml())
    assert nlocsm.SlamConfig.load(path) == c and nlocsm.SlamConfig.load(str(path)) == c
    assert pickle.loads(pickle.dumps(c)) == c and copy.deepcopy(c) == c
    c.max_range_m = 12.5
    c.min_range_m = 0.2
    c.loop_closure_enabled = True
    assert (c.max_range_m, c.min_range_m, c.loop_closure_enabled) == (12.5, 0.2, True)
    assert "max_range_m: 12.5" in c.to_yaml()
    assert nlocsm.Slam(c).config == c


def test_bad_configs_raise_value_error_naming_the_key(tmp_path):
    with pytest.raises(ValueError, match="unknown parameter 'grid.bogus'"):
        nlocsm.SlamConfig.from_yaml("grid:\n  bogus: 1\n")
    with pytest.raises(ValueError, match="resolution_m"):
        nlocsm.SlamConfig.from_yaml("grid:\n  resolution_m: -1\n")
    with pytest.raises(ValueError, match=r"mine\.yaml: .*enabled"):
        nlocsm.SlamConfig.from_yaml("loop_closure:\n  enabled: perhaps\n", "mine.yaml")
    with pytest.raises(ValueError, match="not YAML"):
        nlocsm.SlamConfig.from_yaml("grid: [1, 2\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text("window:\n  linear_base_m: abc\n")
    with pytest.raises(ValueError, match=r"bad\.yaml.*linear_base_m"):
        nlocsm.SlamConfig.load(bad)
    with pytest.raises(FileNotFoundError):
        nlocsm.SlamConfig.load(tmp_path / "missing.yaml")
    c = nlocsm.SlamConfig()
    with pytest.raises(ValueError, match="invalid SlamConfig: .*resolution"):
        c.resolution_m = math.nan
    with pytest.raises(ValueError, match="invalid SlamConfig"):
        c.min_range_m = -1.0
    assert c == nlocsm.SlamConfig(), "a refused change leaves the config as it was"
    with pytest.raises(TypeError):
        nlocsm.Slam(config="grid: {}")
    with pytest.raises(ValueError, match="laser mount is not finite"):
        nlocsm.Slam(laser_mount=(0.0, math.nan, 0.0))


# --- bad input ----------------------------------------------------------------------------------

def test_bad_scans_raise_with_messages():
    slam = nlocsm.Slam()
    pts = np.array([[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match="points or ranges, not both"):
        slam.add_scan(0.0, pts, ranges=[1.0], angle_min=0.0, angle_increment=0.1)
    with pytest.raises(ValueError, match="needs points"):
        slam.add_scan(0.0)
    with pytest.raises(ValueError, match="need angle_min and angle_increment"):
        slam.add_scan(0.0, ranges=[1.0, 2.0], angle_min=0.0)
    with pytest.raises(ValueError, match="go with ranges"):
        slam.add_scan(0.0, pts, angle_min=0.0)
    with pytest.raises(ValueError, match=r"shape \(N, 2\).*got shape \(2, 3\)"):
        slam.add_scan(0.0, np.zeros((2, 3)))
    with pytest.raises(TypeError, match="float64 or float32.*int64"):
        slam.add_scan(0.0, np.zeros((2, 2), dtype=np.int64))
    with pytest.raises(ValueError, match=r"ranges must be 1-D, got shape \(2, 2\)"):
        slam.add_scan(0.0, ranges=np.ones((2, 2)), angle_min=0.0, angle_increment=0.1)
    with pytest.raises(TypeError, match="ranges must be a numeric array"):
        slam.add_scan(0.0, ranges=np.array(["a"]), angle_min=0.0, angle_increment=0.1)
    with pytest.raises(TypeError, match="ranges must be numbers and None"):
        slam.add_scan(0.0, ranges=[1.0, "x"], angle_min=0.0, angle_increment=0.1)
    with pytest.raises(TypeError, match="ranges must be a 1-D array"):
        slam.add_scan(0.0, ranges="1 2 3", angle_min=0.0, angle_increment=0.1)
    with pytest.raises(ValueError, match="angle_increment must be finite"):
        slam.add_scan(0.0, ranges=[1.0], angle_min=0.0, angle_increment=math.inf)
    with pytest.raises(ValueError, match="range_max must not be NaN"):
        slam.add_scan(0.0, ranges=[1.0], angle_min=0.0, angle_increment=0.1, range_max=math.nan)
    with pytest.raises(ValueError, match=r"odometry must be a Pose2D or \(x, y, theta\).*2 items"):
        slam.add_scan(0.0, pts, odometry=(1.0, 2.0))
    with pytest.raises(TypeError, match="odometry must be a Pose2D"):
        slam.add_scan(0.0, pts, odometry="origin")
    assert slam.stats()["scans"] == 0, "a refused scan is not counted"
    u = slam.add_scan(0.0, pts.astype(np.float32), odometry=nlocsm.Pose2D(0.0, 0.0, 0.0))
    assert u.outcome == "first" and u.map_to_odom == nlocsm.Pose2D(0.0, 0.0, 0.0)
    u = slam.add_scan(0.1, [[1.0, 0.0], [0.0, 1.0]], odometry=(math.nan, 0.0, 0.0))
    assert u.map_to_odom is None
    slam.finish()
    slam.finish()  # idempotent
    assert slam.finished
    with pytest.raises(RuntimeError, match="after finish"):
        slam.add_scan(1.0, pts)


# --- state files ------------------------------------------------------------------------------

def test_save_and_load_continue_the_session(seed, tmp_path):
    rng = np.random.default_rng(seed + 4)
    scene, truth = floor(), drive(LOOP)
    odometry = noisy_odometry(truth, rng)
    scans = [points_of(ranges_at(scene, t, rng)) for t in truth]
    half = len(truth) // 2
    config = nlocsm.SlamConfig.from_yaml("nodes:\n  min_translation_m: 0.25\n")
    first = nlocsm.Slam(config)
    for k in range(half):
        first.add_scan(float(k), scans[k], odometry=odometry[k])
    path = tmp_path / "session.state"
    first.save(path)
    saved_map = first.map()
    loaded = nlocsm.Slam.load(path)
    assert loaded.config == config and loaded.laser_mount == first.laser_mount
    assert loaded.map().shape == saved_map.shape and loaded.map().origin == saved_map.origin
    np.testing.assert_array_equal(loaded.map().cells(), saved_map.cells())
    assert len(loaded.trajectory()) == 0, "a loaded session's trajectory is its own scans"
    # The robot stood still between the sessions: the loaded one starts at the last scan again,
    # where the first session left it, in the same map frame, and matches it against the saved
    # map it starts with (within a cell of where the first session had it).
    updates = [loaded.add_scan(float(k), scans[k], odometry=odometry[k])
               for k in range(half - 1, len(truth))]
    assert updates[0].outcome == "matched"
    last = first.trajectory()[-1, 1:]
    assert np.hypot(*(np.array(tuple(updates[0].pose))[:2] - last[:2])) < 0.05
    assert abs(updates[0].pose.theta - last[2]) < np.radians(1.0)
    loaded.finish()
    resumed = loaded.trajectory()
    assert len(resumed) == len(truth) - half + 1
    np.testing.assert_array_equal(resumed[:, 0], np.arange(half - 1, len(truth), dtype=float))
    # It goes on as a single session would: the first half's drift (the loop is not closed
    # before the save), corrected as the loop closes.
    truth_map = relative_to_first(truth)[half - 1:]
    errors = position_errors(resumed[:, 1:], truth_map)
    trans, rot = step_errors(resumed[:, 1:], truth_map)
    print(f"resumed session: position error mean {errors.mean():.4f} max {errors.max():.4f} m; "
          f"step error mean {trans.mean():.4f} m")
    assert trans.mean() < RESOLUTION / 4 and rot.mean() < math.radians(0.5), trans
    assert errors.max() < 4 * RESOLUTION, errors
    assert loaded.stats()["back_end"]["accepted"] > 0, "the second pass closes the loop"
    # Another config of the same resolution may replace the saved one; another resolution not.
    other = nlocsm.Slam.load(str(path), nlocsm.SlamConfig())
    assert other.config == nlocsm.SlamConfig()
    with pytest.raises(ValueError, match="resolution"):
        nlocsm.Slam.load(path, nlocsm.SlamConfig.from_yaml("grid:\n  resolution_m: 0.1\n"))


def test_bad_state_files_raise_with_the_librarys_message(tmp_path):
    slam = nlocsm.Slam()
    slam.add_scan(0.0, np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]))
    path = tmp_path / "good.state"
    slam.save(path)
    data = path.read_bytes()
    cut = tmp_path / "cut.state"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"cut\.state: truncated"):
        nlocsm.Slam.load(cut)
    cut.write_bytes(data[:10])
    with pytest.raises(ValueError, match="truncated"):
        nlocsm.Slam.load(cut)
    flipped = bytearray(data)
    flipped[-5] ^= 0xFF
    bad = tmp_path / "flipped.state"
    bad.write_bytes(bytes(flipped))
    with pytest.raises(ValueError, match="corrupted"):
        nlocsm.Slam.load(bad)
    newer = bytearray(data)
    newer[8:12] = (99).to_bytes(4, "little")
    bad.write_bytes(bytes(newer))
    with pytest.raises(ValueError, match="newer"):
        nlocsm.Slam.load(bad)
    bad.write_text("grid:\n  resolution_m: 0.05\n")
    with pytest.raises(ValueError, match="not an nlocsm SLAM state file"):
        nlocsm.Slam.load(bad)
    with pytest.raises(FileNotFoundError):
        nlocsm.Slam.load(tmp_path / "missing.state")
    with pytest.raises(OSError):
        slam.save(tmp_path / "no-such-dir" / "x.state")
    assert isinstance(nlocsm.Slam.load(path), nlocsm.Slam)


# --- threads and the GIL ----------------------------------------------------------------------

def test_the_gil_is_released_while_a_scan_is_matched(seed):
    rng = np.random.default_rng(seed + 5)
    scene, truth = floor(), drive(LOOP)
    # A search over every heading in fine steps: a match slow enough to time.
    slow = nlocsm.SlamConfig.from_yaml(
        "window:\n  linear_base_m: 3.0\n  linear_max_m: 3.0\n  angular_base_rad: 3.1\n"
        "  angular_max_rad: 3.1\n  angular_step_rad: 0.001\n  refine_prediction: false\n")
    slam = nlocsm.Slam(slow)
    scans = [points_of(ranges_at(scene, t, rng)) for t in truth[:4]]
    slam.add_scan(0.0, scans[0])  # the first scan is not matched
    durations = []

    def match_three():
        for k in (1, 2, 3):
            t0 = time.perf_counter()
            slam.add_scan(float(k), scans[k])
            durations.append(time.perf_counter() - t0)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        thread = threading.Thread(target=match_three)
        last, gap = time.perf_counter(), 0.0
        thread.start()
        while thread.is_alive():  # this loop stalls for as long as add_scan holds the GIL
            now = time.perf_counter()
            gap, last = max(gap, now - last), now
        thread.join()
    finally:
        sys.setswitchinterval(old)
    assert len(durations) == 3 and min(durations) > 0.03, f"too quick to tell: {durations}"
    assert gap < min(durations) / 2, (durations, gap)


def test_sessions_in_threads_equal_sequential_ones(seed):
    rng = np.random.default_rng(seed + 6)
    scene, truth = floor(), drive(LOOP)[:80]
    odometry = noisy_odometry(truth, rng)
    scans = [points_of(ranges_at(scene, t, rng)) for t in truth]

    def session():
        slam = nlocsm.Slam()
        for k, (p, o) in enumerate(zip(scans, odometry)):
            slam.add_scan(float(k), p, odometry=o)
        slam.finish()
        return slam.trajectory()

    expected = session()
    results, errors = [None] * 3, []

    def worker(t):
        try:
            results[t] = session()
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(t,)) for t in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for r in results:
        np.testing.assert_array_equal(r, expected)


# --- Carmen logs --------------------------------------------------------------------------------

def write_carmen_log(path, seed, style="fields", count=None, bad_line_at=None, backwards_at=None):
    """A Carmen log of the loop: 180-reading FLASER lines (no return: NO_RETURN) with the true
    pose and odometry fields; style "chain": ODOM messages restarting at the previous scan's
    pose (as the shared corrected logs), the scans' odometry fields copying the true pose.
    Returns the truth."""
    rng = np.random.default_rng(seed)
    scene, truth = floor(), drive(LOOP)[:count]
    odometry = noisy_odometry(truth, rng)
    lines = ["# synthetic log", "PARAM robot_frontlaser_offset 0.0 nohost 0"]
    stamp = 1000.0
    for k, t in enumerate(truth):
        if style == "chain" and k > 0:
            start = nlocsm.Pose2D(*truth[k - 1])
            inc = odometry[k - 1].inverse() * odometry[k]
            half = nlocsm.Pose2D(inc.x / 2, inc.y / 2, inc.theta / 2)
            for p in (start, (start * half).normalized(), (start * inc).normalized()):
                lines.append(f"ODOM {p.x:.9g} {p.y:.9g} {p.theta:.9g} 0 0 0 {stamp:.6f} host "
                             f"{stamp:.6f}")
        r = ranges_at(scene, t, rng, dropout=0.03)
        r = np.where(np.isnan(r), NO_RETURN, r)
        fields = tuple(odometry[k]) if style == "fields" else t
        stamp += -0.05 if k == backwards_at else 0.1
        lines.append("FLASER 180 " + " ".join(f"{v:.3f}" for v in r) +
                     " {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}".format(*t, *fields) +
                     f" {stamp:.6f} host {stamp + 0.001:.6f}")
        if k == bad_line_at:
            lines.append("FLASER 180 1.0 2.0 3.0")
    Path(path).write_text("\n".join(lines) + "\n")
    return truth


def test_the_reader_gives_the_logs_scans(seed, tmp_path):
    log = tmp_path / "floor.log"
    truth = write_carmen_log(log, seed + 7, style="chain", count=30, bad_line_at=10)
    rules = nlocsm.carmen_log_rules(log)
    assert isinstance(rules, nlocsm.CarmenLogRules)
    assert rules.scans == 30 and rules.no_return == pytest.approx(NO_RETURN, abs=1e-3)
    assert rules.odometry_chain and rules.odometry_source == "ODOM chain"
    assert rules.laser_mount == nlocsm.Pose2D(0.0, 0.0, 0.0)
    assert rules.first_stamp == pytest.approx(1000.1) and rules.last_stamp == pytest.approx(1003.0)
    reader = nlocsm.CarmenLogReader(str(log))
    scans = list(reader)
    assert len(scans) == 30 and reader.problems and "FLASER" in reader.problems[0]
    assert reader.problems[0].startswith(f"{log}:") and len(reader.problems) == 1
    assert reader.params == {"robot_frontlaser_offset": "0.0"} and reader.lines > 30
    s = scans[5]
    assert s.ranges.shape == (180,) and s.ranges.dtype == np.float64
    assert s.angle_min == pytest.approx(-math.pi / 2)
    assert s.angle_increment == pytest.approx(math.pi / 180)
    assert s.max_range == 0.0 and s.laser_mount is None
    assert s.ipc_timestamp == pytest.approx(1000.6) and s.timestamp == pytest.approx(1000.601)
    assert tuple(s.odometry) == pytest.approx(tuple(nlocsm.Pose2D(*truth[5]).normalized()),
                                              abs=1e-6)
    assert scans[0].odom_before.shape == (0, 3) and s.odom_before.shape == (3, 3)
    assert tuple(s.odom_before[0]) == pytest.approx(
        tuple(nlocsm.Pose2D(*truth[4]).normalized()), abs=1e-6)
    assert [x.line for x in scans[:2]] == [3, 7]
    points = s.points(MIN_RANGE, 30.0, rules.no_return)
    valid = (s.ranges >= MIN_RANGE) & (s.ranges < rules.no_return)
    assert points.shape == (valid.sum(), 2) and valid.sum() < 180
    np.testing.assert_allclose(np.hypot(points[:, 0], points[:, 1]), s.ranges[valid])
    assert s.points().shape == (180, 2), "without limits every reading is a point"
    assert s.points(max_range=2.0).shape[0] < points.shape[0]
    with pytest.raises(ValueError, match="no_return must not be NaN"):
        s.points(no_return=math.nan)
    # The odometry poses: the chain's increments integrated, bridged by the front end's pose.
    odometry = nlocsm.CarmenOdometryPoses(True, rules.odometry_chain)
    assert odometry.pose(scans[0]) is not None
    odometry.after(nlocsm.Pose2D())
    second = odometry.pose(scans[1])
    odometry.after(second)
    assert isinstance(second, nlocsm.Pose2D)
    none = nlocsm.CarmenOdometryPoses(False, True)
    assert none.pose(scans[0]) is None


def test_missing_files_and_folders_raise_os_errors(tmp_path):
    for read in (nlocsm.CarmenLogReader, nlocsm.carmen_log_rules, nlocsm.Slam.load,
                 nlocsm.SlamConfig.load):
        with pytest.raises(FileNotFoundError, match="not found"):
            read(tmp_path / "missing")
        with pytest.raises(IsADirectoryError, match="is a directory"):
            read(tmp_path)
    with pytest.raises(OSError):
        nlocsm.Slam().save(tmp_path)
    empty = tmp_path / "empty.log"
    empty.write_text("")
    assert nlocsm.carmen_log_rules(empty).scans == 0 and list(nlocsm.CarmenLogReader(empty)) == []
    with pytest.raises(ValueError, match="not an nlocsm SLAM state file"):
        nlocsm.Slam.load(empty)


# --- examples/python/slam_log.py = nlocsm slam ------------------------------------------------

def run_script(log, out, *extra):
    return subprocess.Popen([sys.executable, str(SCRIPT), str(log), "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def run_cli(log, out, *extra):
    return subprocess.Popen([CLI, "slam", str(log), "--out", str(out), "-q", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def both(script, cli):
    """Waits for both runs (in parallel: two cores); each must succeed. Their standard errors."""
    errs = []
    for p in (script, cli):
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
        errs.append(err)
    return errs


def assert_same_outputs(a, b):
    for name in ("trajectory.txt", "trajectory-stamp.txt"):
        x, y = (Path(a) / name).read_bytes(), (Path(b) / name).read_bytes()
        assert x == y, f"{name} differs"
        assert len(x) > 0


@needs_cli
@pytest.mark.parametrize("style", ["fields", "chain"])
def test_the_example_equals_the_cli(style, seed, tmp_path):
    log = tmp_path / "floor.log"
    truth = write_carmen_log(log, seed + 11, style=style, bad_line_at=50, backwards_at=70)
    py, cli = tmp_path / "py", tmp_path / "cli"
    summary, _ = both(run_script(log, py), run_cli(log, cli))
    assert_same_outputs(py, cli)
    assert f"{len(truth)} scans in" in summary and "stamps backwards 1" in summary
    assert "bad lines 1" in summary and "FLASER" in summary, summary
    rows = np.loadtxt(py / "trajectory.txt")
    assert rows.shape == (len(truth), 4)
    assert (py / "map.yaml").exists() and (py / "map.pgm").read_bytes() == \
        (cli / "map.pgm").read_bytes()


@needs_cli
def test_the_example_resumes_as_the_cli(seed, tmp_path):
    full = tmp_path / "full.log"
    write_carmen_log(full, seed + 13, count=140)
    lines = full.read_text().splitlines(keepends=True)
    flaser = [k for k, line in enumerate(lines) if line.startswith("FLASER")]
    # The second log starts with the first's last scan: the robot stood still in between.
    first, second = tmp_path / "first.log", tmp_path / "second.log"
    first.write_text("".join(lines[:flaser[80] + 1]))
    second.write_text("".join(lines[:2] + lines[flaser[80]:]))
    py_state, cli_state = tmp_path / "py.state", tmp_path / "cli.state"
    both(run_script(first, tmp_path / "py1", "--save-state", py_state),
         run_cli(first, tmp_path / "cli1", "--save-state", cli_state))
    assert_same_outputs(tmp_path / "py1", tmp_path / "cli1")
    both(run_script(second, tmp_path / "py2", "--resume", py_state),
         run_cli(second, tmp_path / "cli2", "--resume", cli_state))
    assert_same_outputs(tmp_path / "py2", tmp_path / "cli2")
    assert len((tmp_path / "py2/trajectory.txt").read_text().splitlines()) == 140 - 80


@needs_cli
def test_the_example_equals_the_cli_without_odometry_or_loop_closure(seed, tmp_path):
    log = tmp_path / "floor.log"
    write_carmen_log(log, seed + 17, count=100)
    both(run_script(log, tmp_path / "py", "--no-odometry", "--no-loop-closure"),
         run_cli(log, tmp_path / "cli", "--no-odometry", "--no-loop-closure"))
    assert_same_outputs(tmp_path / "py", tmp_path / "cli")


@needs_cli
@pytest.mark.skipif(not (DATASETS / "intel-corrected.log.gz").exists(),
                    reason="needs shared/datasets/intel-corrected.log.gz")
def test_the_example_equals_the_cli_on_the_intel_log(tmp_path):
    # Its first 500 scans (gzip again): the whole log takes twice as long, with the same result.
    lines, scans = [], 0
    with gzip.open(DATASETS / "intel-corrected.log.gz", "rt") as f:
        for line in f:
            scans += line.startswith(("FLASER", "ROBOTLASER1"))
            if scans > 500:
                break
            lines.append(line)
    log = tmp_path / "intel-500.log.gz"
    with gzip.open(log, "wt") as f:
        f.writelines(lines)
    t0 = time.perf_counter()
    both(run_script(log, tmp_path / "py"), run_cli(log, tmp_path / "cli"))
    print(f"both runs in {time.perf_counter() - t0:.1f} s")
    assert_same_outputs(tmp_path / "py", tmp_path / "cli")
    assert len((tmp_path / "py/trajectory.txt").read_text().splitlines()) == 500


def test_the_example_reports_errors(tmp_path):
    r = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "missing.log"), "--out",
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "log file not found" in r.stderr
    log = tmp_path / "empty.log"
    log.write_text("# nothing\n")
    r = subprocess.run([sys.executable, str(SCRIPT), str(log), "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "no FLASER or ROBOTLASER1 scan" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("grid:\n  bogus: 1\n")
    r = subprocess.run([sys.executable, str(SCRIPT), str(log), "--config", str(bad)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "unknown parameter 'grid.bogus'" in r.stderr
