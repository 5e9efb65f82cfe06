#!/usr/bin/env python3
"""Streaming SLAM on a Carmen log with the nlocsm Python module: a Python twin of `nlocsm slam`.

    slam_log.py LOG [--out DIR] [--config FILE.yaml] [--save-state F] [--resume F]
                [--no-odometry] [--no-loop-closure]

The CLI's loop, scan by scan: one pass over the log for the rules that hold for all of it
(no-return code, odometry source, laser mount), then each scan's valid readings and odometry
pose go to Slam.add_scan, and the front end's pose back to the odometry. Writes into DIR
(default slam-out):

    trajectory.txt        "index x y theta" per scan of this log ("%d %.6f %.6f %.6f")
    trajectory-stamp.txt  "stamp x y theta" per scan, the ipc timestamps ("%.6f" each)
    map.yaml + map.pgm    the final map (none when no scan had a valid reading)

the formats `nlocsm slam` writes, and the same numbers: the library is deterministic once
finish() has run. One summary line goes to standard error; bad log lines are reported and
skipped. Only the standard library and nlocsm are used.

Run from a build tree:  PYTHONPATH=build/release/python python3 examples/python/slam_log.py \
    ../shared/datasets/intel-corrected.log.gz --out intel-py
"""

import argparse
import collections
import os
import sys
import time

import nlocsm

PROG = os.path.basename(sys.argv[0])
MAX_PROBLEMS_SHOWN = 20  # as the CLI


def parse_args(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    p.add_argument("log", help="Carmen log (plain or gzip): FLASER / ROBOTLASER1, ODOM, PARAM")
    p.add_argument("--out", "-o", default="slam-out", help="output folder (default slam-out)")
    p.add_argument("--config", help="YAML with any of the parameters of nlocsm slam --print-config")
    p.add_argument("--save-state", help="save the session to this file at the end")
    p.add_argument("--resume", help="continue a saved session (its config unless --config)")
    p.add_argument("--no-odometry", action="store_true",
                   help="ignore the log's odometry: predict from the previous motion")
    p.add_argument("--no-loop-closure", action="store_true",
                   help="no loop closure: the front end's poses")
    return p.parse_args(argv)


def start_session(args, config, rules):
    """A new Slam, or the resumed one, with --config's config (or None) and --no-loop-closure
    applied."""
    if args.resume:
        if args.no_loop_closure:
            # The saved config is inside the state file: read it from a first load.
            if config is None:
                config = nlocsm.Slam.load(args.resume).config
            config.loop_closure_enabled = False
        return nlocsm.Slam.load(args.resume, config)
    config = config if config is not None else nlocsm.SlamConfig()
    if args.no_loop_closure:
        config.loop_closure_enabled = False
    return nlocsm.Slam(config, rules.laser_mount)


def write_outputs(out, stamps, rows, grid):
    with open(os.path.join(out, "trajectory.txt"), "w", encoding="ascii") as f:
        for k, (_, x, y, theta) in enumerate(rows):
            f.write("%d %.6f %.6f %.6f\n" % (k, x, y, theta))
    with open(os.path.join(out, "trajectory-stamp.txt"), "w", encoding="ascii") as f:
        for stamp, (_, x, y, theta) in zip(stamps, rows):
            f.write("%.6f %.6f %.6f %.6f\n" % (stamp, x, y, theta))
    if grid is None:
        print(f"{PROG}: no scan had a valid reading: no map written", file=sys.stderr)
    else:
        nlocsm.save_map(grid, os.path.join(out, "map.yaml"))


def run(args):
    t0 = time.perf_counter()
    given = nlocsm.SlamConfig.load(args.config) if args.config else None
    rules = nlocsm.carmen_log_rules(args.log)  # the first pass
    if rules.scans == 0:
        raise ValueError(f"{args.log}: no FLASER or ROBOTLASER1 scan")
    slam = start_session(args, given, rules)
    config = slam.config
    os.makedirs(args.out, exist_ok=True)  # now, so that an unwritable DIR fails before the run

    # The second pass, as a robot would feed it.
    reader = nlocsm.CarmenLogReader(args.log)
    odometry = nlocsm.CarmenOdometryPoses(not args.no_odometry, rules.odometry_chain)
    stamps, outcomes = [], collections.Counter()
    for scan in reader:
        points = scan.points(config.min_range_m, config.max_range_m, rules.no_return)
        update = slam.add_scan(scan.ipc_timestamp, points, odometry=odometry.pose(scan))
        odometry.after(update.local_pose)
        stamps.append(scan.ipc_timestamp)
        outcomes[update.outcome] += 1
    problems = reader.problems
    for p in problems[:MAX_PROBLEMS_SHOWN]:
        print(f"{PROG}: {p}", file=sys.stderr)
    if len(problems) > MAX_PROBLEMS_SHOWN:
        print(f"{PROG}: ... and {len(problems) - MAX_PROBLEMS_SHOWN} more bad lines",
              file=sys.stderr)

    slam.finish()
    trajectory = slam.trajectory()
    # This log's scans are the trajectory's last rows, as the CLI takes them.
    rows = trajectory[len(trajectory) - len(stamps):]
    write_outputs(args.out, stamps, rows, slam.map())
    if args.save_state:
        slam.save(args.save_state)

    stats = slam.stats()
    back_end = stats["back_end"]
    if back_end["error"]:
        print(f"{PROG}: {back_end['error']}", file=sys.stderr)
    wall = time.perf_counter() - t0
    closures = (f"{back_end['accepted']} accepted, {back_end['rejected']} rejected of "
                f"{back_end['searches']} searches" if config.loop_closure_enabled else "off")
    print(f"{PROG}: {len(stamps)} scans in {wall:.2f} s ({len(stamps) / wall:.0f} scans/s), "
          f"{stats['nodes']} nodes: matched {outcomes['matched']}, degenerate "
          f"{outcomes['degenerate']}, failed {outcomes['failed']}, no points "
          f"{outcomes['no_points']}; stamps backwards {stats['stamps_backwards']}; odometry: "
          f"{'not used' if args.no_odometry else rules.odometry_source}; loop closures: "
          f"{closures}; bad lines {len(problems)}; outputs in {args.out}", file=sys.stderr)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        run(args)
    except (OSError, ValueError) as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
