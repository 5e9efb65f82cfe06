"""examples/python/match_case.py: the CLI's results from Python, bad lines as bad_input."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("NLOCSM_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCRIPT = SOURCE_DIR / "examples/python/match_case.py"
CASES = Path(os.environ.get("NLOCSM_SHARED_DIR", SOURCE_DIR.parent / "shared")) / "cases"
CLI = os.environ.get("NLOCSM_CLI", "")


def run_script(case, out, *extra):
    return subprocess.run([sys.executable, str(SCRIPT), str(case), "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=600)


def run_cli(case, out, *extra):
    return subprocess.run([CLI, "match", str(case), "--out", str(out), "-q", *extra],
                          capture_output=True, text=True, timeout=600)


def read(path):
    return [json.loads(line) for line in Path(path).read_text().splitlines()]


def without_time(rows):
    return [{k: v for k, v in r.items() if k != "time_us"} for r in rows]


needs_cli = pytest.mark.skipif(not (CLI and os.access(CLI, os.X_OK) and CASES.is_dir()),
                               reason="needs the nlocsm CLI (NLOCSM_CLI) and shared/cases")


@needs_cli
@pytest.mark.parametrize("case, profile", [("synth-corner", "default"), ("synth-bad", "default"),
                                           ("intel-perturbed", "default"),
                                           ("aces-perturbed", "paper")])
def test_results_equal_the_cli(case, profile, tmp_path):
    py, cli = tmp_path / "py.jsonl", tmp_path / "cli.jsonl"
    r = run_script(CASES / case, py, "--profile", profile)
    assert r.returncode == 0, r.stderr
    assert run_cli(CASES / case, cli, "--profile", profile).returncode == 0
    a, b = read(py), read(cli)
    assert len(a) == len(b) > 0
    # Every key but the timing, numbers compared as parsed: identical poses, scores, Hessians.
    assert without_time(a) == without_time(b)
    assert all(r["time_us"] > 0 for r in a)


def bad_case(tmp_path):
    """A blank 2 m x 2 m map with a few good and many bad scans.jsonl lines."""
    case = tmp_path / "case"
    case.mkdir()
    (case / "map.pgm").write_bytes(b"P5\n40 40\n255\n" + bytes([255]) * 1600)
    (case / "map.yaml").write_text("image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n")
    (case / "case.json").write_text('{"linear_window_m": 0.1, "max_points": 0}')
    good = {"id": "good", "points": [[1.0, 0.0], [0.0, 1.0]], "initial": [1.0, 1.0, 0.0]}
    lines = [
        json.dumps(good),
        "",
        "{not json",
        json.dumps({"points": [[1, 0]], "initial": [0, 0, 0]}),
        json.dumps({"id": "no-initial", "points": [[1, 0]]}),
        json.dumps({"id": "both", "points": [], "ranges": [], "initial": [0, 0, 0]}),
        json.dumps({"id": "short-point", "points": [[1, 0], [2]], "initial": [0, 0, 0]}),
        '{"id": "nan", "points": [[NaN, 0]], "initial": [0, 0, 0]}',
        json.dumps({"id": "no-geometry", "ranges": [1.0], "initial": [0, 0, 0]}),
        json.dumps({"id": "bad-range", "ranges": [1.0, "x"], "angle_min": 0, "angle_increment": 0.1,
                    "range_min": 0, "range_max": 5, "initial": [0, 0, 0]}),
        json.dumps({"id": 7, "ranges": [None, None], "angle_min": 0, "angle_increment": 0.1,
                    "range_min": 0, "range_max": 5, "initial": [0, 0, 0]}),
        json.dumps({"id": True, "points": [], "initial": [0, 0, 0]}),
        json.dumps([1, 2]),
    ]
    (case / "scans.jsonl").write_text("\n".join(lines) + "\n")
    return case


def test_bad_lines_become_bad_input_results(tmp_path):
    case = bad_case(tmp_path)
    r = run_script(case, tmp_path / "py.jsonl")
    assert r.returncode == 2, r.stderr
    rows = read(tmp_path / "py.jsonl")
    got = [(row["id"], row["status"], row.get("message", "")) for row in rows]
    assert got == [
        ("good", "out_of_map", "no point falls on an occupied cell anywhere in the search window"),
        ("line-3", "bad_input", got[1][2]),
        ("line-4", "bad_input", "missing 'id'"),
        ("no-initial", "bad_input", "missing 'initial'"),
        ("both", "bad_input", "needs exactly one of 'points' and 'ranges'"),
        ("short-point", "bad_input", "points[1] must be [x, y]"),
        ("line-8", "bad_input", got[6][2]),
        ("no-geometry", "bad_input", "'ranges' needs 'angle_min'"),
        ("bad-range", "bad_input", "ranges[1] must be a number or null"),
        ("7", "no_points", "no valid point in the scan"),
        ("line-12", "bad_input", "'id' must be a string"),
        ("line-13", "bad_input", "expected a JSON object"),
    ]
    assert got[1][2].startswith("invalid JSON") and got[6][2].startswith("invalid JSON")
    assert all(row["pose"] is None for row in rows if row["status"] == "bad_input")
    assert "scans.jsonl:3: invalid JSON" in r.stderr


@needs_cli
def test_bad_lines_match_the_cli(tmp_path):
    case = bad_case(tmp_path)
    assert run_script(case, tmp_path / "py.jsonl").returncode == 2
    assert run_cli(case, tmp_path / "cli.jsonl").returncode == 2
    a, b = read(tmp_path / "py.jsonl"), read(tmp_path / "cli.jsonl")
    assert [(r["id"], r["status"]) for r in a] == [(r["id"], r["status"]) for r in b]
    for x, y in zip(without_time(a), without_time(b)):
        if x["status"] != "bad_input" or not x["message"].startswith("invalid JSON"):
            assert x == y  # the JSON parsers' own messages differ; everything else is equal


def test_fatal_errors_exit_1(tmp_path):
    case = bad_case(tmp_path)
    (case / "case.json").write_text('{"pool_factor": 0}')
    r = run_script(case, tmp_path / "out.jsonl")
    assert r.returncode == 1 and "bad parameter: pool factor must be in [1, 64]" in r.stderr
    (case / "case.json").write_text('{"pool_factor": 2.5}')
    r = run_script(case, tmp_path / "out.jsonl")
    assert r.returncode == 1 and "pool_factor must be an integer" in r.stderr
    shutil.rmtree(case)
    r = run_script(case, tmp_path / "out.jsonl")
    assert r.returncode == 1 and "map file not found" in r.stderr
