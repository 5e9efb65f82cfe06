"""MatchConfig: every C++ field bound, the profiles, validate(), repr and value semantics."""

import copy
import math
import os
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

import nlocsm

SOURCE_DIR = Path(os.environ.get("NLOCSM_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def cpp_fields(struct):
    """Field names of `struct` as declared in include/nlocsm/match_config.hpp."""
    header = (SOURCE_DIR / "include/nlocsm/match_config.hpp").read_text()
    body = re.search(r"struct %s \{(.*?)\n\};" % struct, header, re.S).group(1)
    body = re.sub(r"//[^\n]*", "", body)
    return re.findall(r"^\s*[\w:]+\s+(\w+)(?:\s*=[^;]*)?;", body, re.M)


@pytest.mark.parametrize("cls, struct", [(nlocsm.MatchConfig, "MatchConfig"),
                                         (nlocsm.SearchWindow, "SearchWindow"),
                                         (nlocsm.RefinerConfig, "RefinerConfig")])
def test_every_cpp_field_is_bound(cls, struct):
    fields = cpp_fields(struct)
    assert len(fields) >= 5, "the header parser found too few fields"
    assert list(cls().to_dict()) == fields
    for name in fields:
        assert getattr(cls, name).__doc__, f"{struct}.{name} has no docstring"


def test_defaults_are_the_default_profile():
    c = nlocsm.MatchConfig()
    assert c == nlocsm.MatchConfig.default() == nlocsm.default_profile()
    assert c == nlocsm.MatchConfig.by_name("default") == nlocsm.profile_by_name("default")
    assert c.algorithm == nlocsm.Algorithm.NLO_CSM
    assert c.search == nlocsm.SearchMethod.BRUTE_FORCE
    assert (c.pool_factor, c.cell_exponent, c.max_points, c.max_point_range_m) == (4, 4.0, 90, 100.0)
    w = c.window
    assert (w.linear_window_m, w.angular_window_rad, w.angular_step_rad) == (0.25, 0.12, 0.0175)
    assert (w.translation_penalty, w.rotation_penalty) == (0.0, 0.0)
    r = c.refiner
    assert (r.coarse_to_fine, r.step_control, r.max_iterations, r.pseudo_inverse) == (True, True, 30, True)
    assert r.gradient == nlocsm.GradientFormula.CORRECTED


def test_paper_profile():
    p = nlocsm.MatchConfig.paper()
    assert p == nlocsm.paper_profile() == nlocsm.profile_by_name("paper")
    assert p != nlocsm.MatchConfig()
    assert p.cell_exponent == 1.0 and p.pool_factor == 4 and p.max_points == 90
    r = p.refiner
    assert (r.coarse_to_fine, r.step_control, r.max_iterations, r.max_step_cells,
            r.pseudo_inverse, r.pooled_residual_to_map_peak) == (False, False, 50, 0.0, False, False)


def test_unknown_profile_raises():
    for f in (nlocsm.MatchConfig.by_name, nlocsm.profile_by_name):
        with pytest.raises(ValueError,
                           match="unknown profile 'fast' \\(expected 'default', 'paper' or 'full-grid'\\)"):
            f("fast")


def test_full_grid_profile():
    g = nlocsm.MatchConfig.by_name("full-grid")
    assert g == nlocsm.MatchConfig.full_grid() == nlocsm.full_grid_profile()
    r = g.refiner
    # The default with Gauss-Newton on the full grid only and a plain inverse.
    assert (r.coarse_to_fine, r.pseudo_inverse, r.step_control) == (False, False, True)
    assert g.cell_exponent == nlocsm.MatchConfig().cell_exponent


def test_every_field_reads_back_what_was_written():
    c = nlocsm.MatchConfig()
    c.algorithm = nlocsm.Algorithm.CSM
    c.search = nlocsm.SearchMethod.BRANCH_AND_BOUND_ON_SEARCH_LEVEL
    c.pool_factor, c.cell_exponent, c.max_points, c.max_point_range_m = 8, 2.5, 0, 30.0
    # Nested objects are live: assigning through them changes this config.
    w = c.window
    w.linear_window_m, w.angular_window_rad, w.angular_step_rad = 1.5, 0.5, 0.01
    w.translation_penalty, w.rotation_penalty = 0.25, 0.5
    r = c.refiner
    r.coarse_to_fine, r.step_control, r.max_iterations = False, False, 7
    r.convergence_cell_fraction, r.pooled_convergence_cell_fraction = 1e-4, 0.2
    r.max_step_cells, r.pseudo_inverse, r.degeneracy_ratio = 2.0, False, 0.01
    r.gradient, r.pooled_residual_to_map_peak = nlocsm.GradientFormula.PAPER_LITERAL, False
    r.coarse_prior_translation_weight, r.coarse_prior_rotation_weight = 3.0, 4.0
    assert c.to_dict() | {"window": None, "refiner": None} == {
        "algorithm": nlocsm.Algorithm.CSM,
        "search": nlocsm.SearchMethod.BRANCH_AND_BOUND_ON_SEARCH_LEVEL, "window": None,
        "pool_factor": 8, "cell_exponent": 2.5, "max_points": 0, "max_point_range_m": 30.0,
        "refiner": None}
    assert c.window.to_dict() == {"linear_window_m": 1.5, "angular_window_rad": 0.5,
                                  "angular_step_rad": 0.01, "translation_penalty": 0.25,
                                  "rotation_penalty": 0.5}
    assert c.refiner.to_dict() == {
        "coarse_to_fine": False, "step_control": False, "max_iterations": 7,
        "convergence_cell_fraction": 1e-4, "pooled_convergence_cell_fraction": 0.2,
        "max_step_cells": 2.0, "pseudo_inverse": False, "degeneracy_ratio": 0.01,
        "gradient": nlocsm.GradientFormula.PAPER_LITERAL, "pooled_residual_to_map_peak": False,
        "coarse_prior_translation_weight": 3.0, "coarse_prior_rotation_weight": 4.0}
    # Replacing a nested object copies it in.
    c.window = nlocsm.SearchWindow(linear_window_m=0.1)
    assert c.window.linear_window_m == 0.1 and c.window.angular_window_rad == 0.12


def test_keyword_construction():
    c = nlocsm.MatchConfig(pool_factor=2, max_points=0,
                           window=nlocsm.SearchWindow(linear_window_m=0.5),
                           refiner=nlocsm.RefinerConfig(max_iterations=5))
    assert (c.pool_factor, c.max_points, c.window.linear_window_m, c.refiner.max_iterations) == \
        (2, 0, 0.5, 5)
    assert c.cell_exponent == 4.0  # untouched fields keep the defaults
    with pytest.raises(TypeError, match="MatchConfig\\(\\) got an unexpected keyword argument 'pool'"):
        nlocsm.MatchConfig(pool=2)
    with pytest.raises(TypeError, match="SearchWindow\\(\\) got an unexpected keyword"):
        nlocsm.SearchWindow(linear=1.0)


def test_wrong_types_raise():
    c = nlocsm.MatchConfig()
    with pytest.raises(TypeError):
        c.pool_factor = 2.5
    with pytest.raises(TypeError):
        c.max_points = -1
    with pytest.raises(TypeError):
        c.algorithm = "csm"
    with pytest.raises(AttributeError):
        c.pool_facter = 2  # a typo does not silently add an attribute
    with pytest.raises(TypeError):
        nlocsm.MatchConfig(window=0.5)


def test_repr_evaluates_back_to_an_equal_config():
    c = nlocsm.MatchConfig.paper()
    c.window.angular_step_rad = 0.1 + 0.2  # not a short decimal: repr must keep every digit
    c.search = nlocsm.SearchMethod.BRANCH_AND_BOUND
    text = repr(c)
    assert text.startswith("MatchConfig(algorithm=Algorithm.NLO_CSM, search=SearchMethod.BRANCH_AND_BOUND")
    assert "window=SearchWindow(linear_window_m=0.25" in text
    assert "gradient=GradientFormula.CORRECTED" in text
    assert eval(text, vars(nlocsm)) == c


def test_copy_and_pickle_are_independent():
    c = nlocsm.MatchConfig(pool_factor=2)
    for d in (copy.copy(c), copy.deepcopy(c), pickle.loads(pickle.dumps(c))):
        assert d == c
        d.window.linear_window_m = 3.0
        assert c.window.linear_window_m == 0.25


def test_validate_returns_none_or_the_message():
    assert nlocsm.MatchConfig().validate() is None
    assert nlocsm.MatchConfig.paper().validate() is None
    c = nlocsm.MatchConfig(pool_factor=0)
    assert c.validate() == "pool factor must be in [1, 64], got 0"


@pytest.mark.parametrize("path, value, message", [
    ("window.linear_window_m", math.nan, "linear window must be in [0, 50] m, got nan"),
    ("window.angular_window_rad", math.inf, "angular window must be in [0, 3.2] rad"),
    ("window.angular_step_rad", 0.0, "angular step must be in [1e-5, 3.2] rad"),
    ("window.translation_penalty", math.nan, "search penalties must be in [0, 1e6]"),
    ("cell_exponent", math.nan, "cell exponent must be in [0.1, 16]"),
    ("max_point_range_m", math.inf, "max point range must be positive"),
    ("refiner.max_iterations", -1, "iterations must be in [0, 10000]"),
    ("refiner.convergence_cell_fraction", math.nan, "convergence fraction must be >= 0"),
    ("refiner.max_step_cells", -math.inf, "max step must be >= 0 cells"),
    ("refiner.degeneracy_ratio", 1.0, "degeneracy ratio must be in [0, 1)"),
    ("refiner.coarse_prior_rotation_weight", math.nan, "prior weights must be in [0, 1e6]"),
])
def test_bad_values_are_refused_by_validate_and_the_matcher(path, value, message):
    c = nlocsm.MatchConfig()
    target, _, name = path.rpartition(".")
    setattr(c.refiner if target == "refiner" else c.window if target == "window" else c,
            name, value)
    assert message in c.validate()
    grid = nlocsm.Grid.filled(4, 4, 0.05)
    with pytest.raises(ValueError) as info:
        nlocsm.ScanMatcher(grid, c)
    assert str(info.value).startswith("invalid MatchConfig: ") and message in str(info.value)


def test_config_changes_reach_the_matcher():
    # max_points is applied: 200 points decimated to 50 (a field that is bound but ignored
    # would leave 90).
    grid = nlocsm.Grid.filled(100, 100, 0.05, fill=0.5)
    angles = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    points = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    r = nlocsm.ScanMatcher(grid, nlocsm.MatchConfig(max_points=50)).match(points, (2.5, 2.5, 0))
    assert r.points_used == 50
    c = nlocsm.MatchConfig(max_point_range_m=0.5)
    r = nlocsm.ScanMatcher(grid, c).match(points, (2.5, 2.5, 0))
    assert (r.points_used, r.points_dropped, r.status) == (0, 200, "no_points")
