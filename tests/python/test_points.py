"""points_from_ranges and Pose2D."""

import copy
import math
import pickle

import numpy as np
import pytest

import nlocsm


def test_points_from_ranges_follows_the_laser_scan_geometry():
    ranges = np.array([1.0, 2.0, 3.0, 4.0])
    pts = nlocsm.points_from_ranges(ranges, -0.5, 0.25)
    a = -0.5 + 0.25 * np.arange(4)
    expected = np.stack([ranges * np.cos(a), ranges * np.sin(a)], axis=1)
    assert pts.shape == (4, 2) and pts.dtype == np.float64
    np.testing.assert_allclose(pts, expected, rtol=0, atol=1e-15)


def test_no_returns_are_skipped_but_keep_their_angle():
    # Reading 1 is missing: reading 2 still lies at angle_min + 2 * increment.
    for ranges in ([1.0, None, 2.0, 5.0, 0.01], np.array([1.0, np.nan, 2.0, 5.0, 0.01])):
        pts = nlocsm.points_from_ranges(ranges, 0.0, math.pi / 2, range_min=0.05, range_max=4.0)
        np.testing.assert_allclose(pts, [[1.0, 0.0], [-2.0, 0.0]], atol=1e-15)
    pts = nlocsm.points_from_ranges([np.inf, -1.0, 0.0, 3], 0.0, 0.1)
    np.testing.assert_allclose(pts, [[3 * math.cos(0.3), 3 * math.sin(0.3)]])
    assert nlocsm.points_from_ranges([], 0.0, 0.1).shape == (0, 2)
    # Integer readings (e.g. millimetres) are numbers too.
    assert nlocsm.points_from_ranges(np.array([2, 3]), 0.0, 0.0).tolist() == [[2.0, 0.0], [3.0, 0.0]]


@pytest.mark.parametrize("kwargs, message", [
    ({"angle_min": math.nan}, "angle_min must be finite, got nan"),
    ({"angle_increment": math.inf}, "angle_increment must be finite, got inf"),
    ({"range_min": math.nan}, "range_min must be finite"),
    ({"range_max": math.inf}, "range_max must be finite, got inf"),
])
def test_non_finite_geometry_raises(kwargs, message):
    args = {"angle_min": 0.0, "angle_increment": 0.1} | kwargs
    with pytest.raises(ValueError, match=message):
        nlocsm.points_from_ranges([1.0], **args)


@pytest.mark.parametrize("ranges, error, message", [
    (np.zeros((2, 3)), ValueError, "ranges must be 1-D, got shape (2, 3)"),
    (np.array(["1"]), TypeError, "ranges must be a numeric array"),
    (np.zeros(3, dtype=bool), TypeError, "got dtype bool"),
    ([1.0, "2"], TypeError, "ranges[1] must be a number or None, got str"),
    ("123", TypeError, "ranges must be a 1-D array or a sequence of numbers and None, got str"),
    (5.0, TypeError, "got float"),
])
def test_bad_ranges_raise(ranges, error, message):
    with pytest.raises(error) as info:
        nlocsm.points_from_ranges(ranges, 0.0, 0.1)
    assert message in str(info.value)


def test_pose2d():
    p = nlocsm.Pose2D(1.0, 2.0, math.pi / 2)
    assert (p.x, p.y, p.theta) == (1.0, 2.0, math.pi / 2)
    assert tuple(p) == (1.0, 2.0, math.pi / 2) and len(p) == 3 and p[-1] == p[2]
    np.testing.assert_array_equal(np.asarray(p), [1.0, 2.0, math.pi / 2])
    x, y, theta = p
    assert (x, y) == (1.0, 2.0)
    with pytest.raises(IndexError):
        p[3]
    assert nlocsm.Pose2D() == nlocsm.Pose2D(0, 0, 0) and nlocsm.Pose2D() != (0, 0, 0)
    # Composition and inverse.
    q = p * nlocsm.Pose2D(1.0, 0.0, 0.0)
    np.testing.assert_allclose(tuple(q), (1.0, 3.0, math.pi / 2), atol=1e-15)
    np.testing.assert_allclose(tuple(p * p.inverse()), (0, 0, 0), atol=1e-15)
    np.testing.assert_allclose(p.transform(np.array([[1.0, 0.0], [0.0, 1.0]])),
                               [[1.0, 3.0], [0.0, 2.0]], atol=1e-15)
    assert nlocsm.Pose2D(0, 0, 3 * math.pi).normalized().theta == pytest.approx(math.pi)
    assert not nlocsm.Pose2D(math.nan).is_finite()
    assert nlocsm.normalize_angle(-math.pi) == math.pi
    assert math.isnan(nlocsm.normalize_angle(math.nan))
    p.x = 5.0
    assert p.x == 5.0
    for c in (copy.copy(p), copy.deepcopy(p), pickle.loads(pickle.dumps(p))):
        assert c == p
    assert eval(repr(p), vars(nlocsm)) == p
