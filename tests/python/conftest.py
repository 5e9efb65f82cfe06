"""Shared fixtures of the nlocsm Python tests: synthetic rooms built in numpy, exact ray casting.

The scenes repeat src/sim/scenes.cpp's geometry (walls on cell centres of a 5 cm grid, so the
grid has no half-cell bias and only the optimiser limits the error) without binding the C++
simulator: the tests then also check that a map and scans made outside the library match.
"""

import math
import os

import numpy as np
import pytest

import nlocsm

RESOLUTION = 0.05
WALL_P = 0.9
FREE_P = 0.1


def rectangle(lo, hi):
    (x0, y0), (x1, y1) = lo, hi
    return [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))]


def box(center, size, angle):
    frame = nlocsm.Pose2D(center[0], center[1], angle)
    hx, hy = size[0] / 2, size[1] / 2
    c = frame.transform(np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]))
    return [(tuple(c[k]), tuple(c[(k + 1) % 4])) for k in range(4)]


class Scene:
    """Walls (a list of segments) and their (height, width) probability raster."""

    def __init__(self, walls, width, height):
        self.walls = np.array(walls, dtype=float)  # (W, 2, 2)
        self.probabilities = rasterize(self.walls, width, height)
        self.grid = nlocsm.Grid(self.probabilities, RESOLUTION, (0.0, 0.0))


def rasterize(walls, width, height):
    """Cells whose centre is within half a cell of a wall get WALL_P, the others FREE_P."""
    i, j = np.meshgrid(np.arange(width), np.arange(height))  # [j, i] layout, row 0 at y = 0
    centres = np.stack([(i + 0.5) * RESOLUTION, (j + 0.5) * RESOLUTION], axis=-1)
    out = np.full((height, width), FREE_P)
    for a, b in walls:
        d = b - a
        t = np.clip(((centres - a) @ d) / (d @ d), 0.0, 1.0)
        dist = np.linalg.norm(centres - (a + t[..., None] * d), axis=-1)
        out[dist <= RESOLUTION / 2 + 1e-9] = WALL_P
    return out


def corner_room():
    """10 m x 16 m room (the paper's Figure 14), as sim::corner_room()."""
    return Scene(rectangle((0.075, 0.075), (9.925, 15.925)), 200, 320)


def indoor_scene():
    """8 m x 15 m rooms with doorways, a slanted wall and boxes, as sim::indoor_scene()."""
    walls = rectangle((0.075, 0.075), (7.925, 14.925))
    walls += [((0.075, 5.025), (3.025, 5.025)), ((4.025, 5.025), (7.925, 5.025)),
              ((0.075, 10.025), (5.025, 10.025)), ((6.025, 10.025), (7.925, 10.025)),
              ((4.025, 10.025), (4.025, 12.025)), ((4.025, 13.025), (4.025, 14.925)),
              ((2.025, 1.525), (2.025, 3.525)), ((5.0, 6.5), (6.8, 8.3))]
    walls += box((6.0, 2.0), (0.6, 0.4), 0.0) + box((1.5, 7.5), (0.5, 0.5), 0.0)
    walls += box((2.5, 12.5), (0.8, 0.3), 0.5) + box((6.5, 12.0), (0.4, 0.4), 0.0)
    return Scene(walls, 160, 300)


def corridor():
    """2 m x 30 m featureless corridor along x, as sim::corridor()."""
    return Scene(rectangle((0.525, 0.525), (30.525, 2.525)), 620, 60)


class Laser:
    beams = 90
    angle_min = -math.pi
    angle_increment = 2 * math.pi / 90
    range_min = 0.05
    range_max = 10.0


def cast_ranges(scene, pose, noise=0.0, rng=None, laser=Laser):
    """Exact ranges from `pose` to the first wall per beam (NaN: no return), plus noise."""
    x, y, theta = pose
    angles = theta + laser.angle_min + laser.angle_increment * np.arange(laser.beams)
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (B, 2)
    a, e = scene.walls[:, 0], scene.walls[:, 1] - scene.walls[:, 0]  # (W, 2)
    q = a - np.array([x, y])

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    denom = cross(d[:, None, :], e[None, :, :])  # (B, W)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross(q[None, :, :], e[None, :, :]) / denom
        u = cross(q[None, :, :], d[:, None, :]) / denom
    hit = (np.abs(denom) >= 1e-12) & (t > 1e-9) & (u >= 0.0) & (u <= 1.0)
    r = np.where(hit, t, np.inf).min(axis=1)
    if noise > 0.0:
        r = r + rng.normal(0.0, noise, size=r.shape)
    r[(r < laser.range_min) | (r > laser.range_max)] = np.nan
    return r


def simulate_scan(scene, pose, noise=0.0, rng=None):
    """Sensor-frame points of a scan at `pose`, through nlocsm.points_from_ranges."""
    return nlocsm.points_from_ranges(cast_ranges(scene, pose, noise, rng), Laser.angle_min,
                                     Laser.angle_increment, range_min=Laser.range_min,
                                     range_max=Laser.range_max)


def random_free_pose(scene, clearance, rng):
    """A pose over cells with `clearance` metres of free space around them, any heading."""
    p = scene.probabilities
    height, width = p.shape
    r = math.ceil(clearance / RESOLUTION)
    while True:
        x, y = rng.uniform(0, width * RESOLUTION), rng.uniform(0, height * RESOLUTION)
        theta = rng.uniform(-3.14159, 3.14159)
        i, j = int(x / RESOLUTION), int(y / RESOLUTION)
        if r <= i < width - r and r <= j < height - r and \
                (p[j - r:j + r + 1, i - r:i + r + 1] < 0.5).all():
            return (x, y, theta)


def make_trials(scene, count, noise, rng, linear=0.25, angular=0.12):
    """Truths over free space; initial = truth + an offset anywhere in the search window."""
    trials = []
    for _ in range(count):
        truth = random_free_pose(scene, 0.3, rng)
        initial = (truth[0] + rng.uniform(-linear, linear), truth[1] + rng.uniform(-linear, linear),
                   truth[2] + rng.uniform(-angular, angular))
        trials.append((truth, initial, simulate_scan(scene, truth, noise, rng)))
    return trials


def translation_error(pose, truth):
    return math.hypot(pose[0] - truth[0], pose[1] - truth[1])


def rotation_error(pose, truth):
    return abs(nlocsm.normalize_angle(pose[2] - truth[2]))


@pytest.fixture
def seed():
    """A seed for a random test: NLOCSM_TEST_SEED or a fixed default; printed, so a failure
    shows how to repeat it."""
    value = int(os.environ.get("NLOCSM_TEST_SEED", "20240617"))
    print(f"random seed {value} (set NLOCSM_TEST_SEED to change it)")
    return value


@pytest.fixture(scope="session")
def corner():
    return corner_room()


@pytest.fixture(scope="session")
def indoor():
    return indoor_scene()
