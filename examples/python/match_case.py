#!/usr/bin/env python3
"""Matches a match-batch case directory with the nlocsm Python module: a Python twin of
`nlocsm match CASE_DIR`.

    match_case.py CASE_DIR [--out results.jsonl] [--profile default|paper]

CASE_DIR holds map.yaml (+ its PGM), scans.jsonl and optionally case.json (the search window,
pool factor and point budget the case was made for, applied over the profile). Each scans.jsonl
line gives `points` ([x, y] in the sensor frame) or `ranges` with their angle_min,
angle_increment, range_min and range_max, and an `initial` pose. One results.jsonl line per scan
is written (the format of shared/spec/match-batch.md, keys as the CLI writes them); a line that
cannot be read gets a `bad_input` result instead of stopping the run, and the exit status is
then 2. Only the standard library, numpy and nlocsm are used.

Run from a build tree:  PYTHONPATH=build/release/python python3 examples/python/match_case.py \
    ../shared/cases/intel-perturbed --out results.jsonl
and score it:           python3 ../shared/tools/eval_matches.py ../shared/cases/intel-perturbed \
    results.jsonl
"""

import argparse
import collections
import json
import math
import os
import sys
import time

import numpy as np

import nlocsm

PROG = os.path.basename(sys.argv[0])


class BadLine(Exception):
    """A scans.jsonl line that cannot be matched; the message goes into its result line."""


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def finite_number(v, what):
    if not is_number(v):
        raise BadLine(f"{what} must be a number")
    v = float(v)
    if not math.isfinite(v):
        raise BadLine(f"{what} must be finite")
    return v


def reject_constant(name):
    # JSON has no NaN or Infinity; Python's json would accept them, the CLI's parser does not.
    raise ValueError(f"invalid literal {name}")


def read_case_settings(path, config):
    """Applies case.json's search settings to `config`, as the CLI does (missing file: none)."""
    try:
        with open(path, encoding="utf-8") as f:
            case = json.load(f, parse_constant=reject_constant)
    except FileNotFoundError:
        return
    except ValueError as e:
        raise SystemExit(f"{PROG}: {path}: invalid JSON: {e}")
    if not isinstance(case, dict):
        raise SystemExit(f"{PROG}: {path}: expected a JSON object")
    try:
        w = config.window
        for key in ("linear_window_m", "angular_window_rad", "angular_step_rad"):
            if key in case:
                setattr(w, key, finite_number(case[key], key))
        if "pool_factor" in case:
            if not isinstance(case["pool_factor"], int) or isinstance(case["pool_factor"], bool):
                raise BadLine("pool_factor must be an integer")
            config.pool_factor = case["pool_factor"]
        if "max_points" in case:
            v = case["max_points"]
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise BadLine("max_points must be a non-negative integer")
            config.max_points = v
    except BadLine as e:
        raise SystemExit(f"{PROG}: {path}: {e}")


def parse_scan_line(line, record):
    """Fills record["id"] as soon as it is known, returns (points (N, 2), initial pose)."""
    try:
        j = json.loads(line, parse_constant=reject_constant)
    except ValueError as e:  # json.JSONDecodeError and UnicodeDecodeError are ValueErrors
        raise BadLine(f"invalid JSON: {e}")
    if not isinstance(j, dict):
        raise BadLine("expected a JSON object")
    if "id" not in j:
        raise BadLine("missing 'id'")
    if isinstance(j["id"], str):
        record["id"] = j["id"]
    elif isinstance(j["id"], int) and not isinstance(j["id"], bool):
        record["id"] = str(j["id"])
    else:
        raise BadLine("'id' must be a string")
    if "initial" not in j:
        raise BadLine("missing 'initial'")
    init = j["initial"]
    if not isinstance(init, list) or len(init) != 3:
        raise BadLine("initial must be [x, y, theta]")
    initial = nlocsm.Pose2D(*(finite_number(v, f"initial[{k}]") for k, v in enumerate(init)))
    if ("points" in j) == ("ranges" in j):
        raise BadLine("needs exactly one of 'points' and 'ranges'")
    if "points" in j:
        pts = j["points"]
        if not isinstance(pts, list):
            raise BadLine("'points' must be an array of [x, y]")
        points = np.empty((len(pts), 2))
        for k, p in enumerate(pts):
            what = f"points[{k}]"
            if not isinstance(p, list) or len(p) != 2:
                raise BadLine(f"{what} must be [x, y]")
            points[k] = (finite_number(p[0], what), finite_number(p[1], what))
        return points, initial
    ranges = j["ranges"]
    if not isinstance(ranges, list):
        raise BadLine("'ranges' must be an array")
    for key in ("angle_min", "angle_increment", "range_min", "range_max"):
        if key not in j:
            raise BadLine(f"'ranges' needs '{key}'")
    geometry = {key: finite_number(j[key], key)
                for key in ("angle_min", "angle_increment", "range_min", "range_max")}
    for k, r in enumerate(ranges):
        if r is not None and not is_number(r):
            raise BadLine(f"ranges[{k}] must be a number or null")
    values = [None if r is None else float(r) for r in ranges]
    points = nlocsm.points_from_ranges(values, geometry["angle_min"], geometry["angle_increment"],
                                       range_min=geometry["range_min"],
                                       range_max=geometry["range_max"])
    return points, initial


def finite_or_none(v):
    # The CLI's JSON writer prints a non-finite number as null.
    return v if math.isfinite(v) else None


def result_line(scan_id, r, time_us):
    out = {
        "id": scan_id,
        "pose": [finite_or_none(v) for v in r.pose],
        "score": finite_or_none(r.score),
        "time_us": time_us,
        "status": r.status,
        "coarse_pose": [finite_or_none(v) for v in r.coarse_pose],
        "coarse_score": finite_or_none(r.coarse_score),
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "points": r.points_used,
        "rank": r.rank,
        "hessian": [[finite_or_none(float(v)) for v in row] for row in r.hessian],
    }
    if r.message:
        out["message"] = r.message
    return dump(out)


def error_line(scan_id, error):
    return dump({"id": scan_id, "pose": None, "score": 0.0, "time_us": 0.0,
                 "status": "bad_input", "message": error})


def dump(obj):
    # Sorted keys and no spaces, like the CLI's lines.
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                      allow_nan=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case_dir", help="case directory (map.yaml, scans.jsonl, case.json)")
    ap.add_argument("--out", "-o", default="-", help="results file ('-': standard output)")
    ap.add_argument("--profile", choices=["default", "paper"], default="default",
                    help="default (best settings) or paper (Algorithm 2 as written)")
    ap.add_argument("--quiet", "-q", action="store_true", help="no summary on standard error")
    args = ap.parse_args()

    config = nlocsm.MatchConfig.by_name(args.profile)
    read_case_settings(os.path.join(args.case_dir, "case.json"), config)
    if config.validate():
        raise SystemExit(f"{PROG}: bad parameter: {config.validate()}")
    try:
        grid = nlocsm.load_map(os.path.join(args.case_dir, "map.yaml"))
    except (OSError, ValueError) as e:
        raise SystemExit(f"{PROG}: {e}")
    matcher = nlocsm.ScanMatcher(grid, config)

    scans_path = os.path.join(args.case_dir, "scans.jsonl")
    try:
        scans = open(scans_path, "rb")
    except OSError as e:
        raise SystemExit(f"{PROG}: {scans_path}: cannot open ({e.strerror})")
    out = sys.stdout if args.out == "-" else open(args.out, "w", encoding="utf-8")
    statuses, times, bad_lines = collections.Counter(), [], 0
    with scans:
        for line_no, raw in enumerate(scans, 1):
            line = raw.rstrip(b"\n")
            if not line.strip(b" \t\r"):
                continue
            record = {"id": f"line-{line_no}"}
            try:
                points, initial = parse_scan_line(line, record)
            except BadLine as e:
                print(f"{PROG}: {scans_path}:{line_no}: {e}", file=sys.stderr)
                print(error_line(record["id"], str(e)), file=out)
                statuses["bad_input"] += 1
                bad_lines += 1
                continue
            t0 = time.perf_counter()
            r = matcher.match(points, initial)
            us = (time.perf_counter() - t0) * 1e6
            print(result_line(record["id"], r, us), file=out)
            statuses[r.status] += 1
            times.append(us)
    out.flush()
    if out is not sys.stdout:
        out.close()
    if not args.quiet:
        summary = " ".join(f"{k}={v}" for k, v in sorted(statuses.items()))
        median = f"; median time {sorted(times)[len(times) // 2]:.1f} us" if times else ""
        print(f"{PROG}: {len(times) + bad_lines} scans ({args.profile} profile): {summary}{median}",
              file=sys.stderr)
    return 2 if bad_lines else 0


if __name__ == "__main__":
    sys.exit(main())
