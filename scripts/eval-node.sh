#!/usr/bin/env bash
# The ROS 1 node's measurements (docs/ros-node.md): nlocsm_node on ../shared's intel bag through
# the real middleware (a rosmaster of its own, rosbag play with /clock), twice:
#   realtime  the first 5 minutes at the recorded rate
#   fast      the whole bag at 10x
# For each: the per-scan latency from entering the scan callback to publishing map -> odom
# (split at the moment the scan's odometry was there), the node's CPU over the play
# (/proc/PID/stat utime + stime), the back end's lag, the scans dropped, and the final
# trajectory against nlocsm slam on the same bag.
#
#   scripts/eval-node.sh [--build DIR] [--out DIR] [--only realtime|fast|summary]
# Needs the release build (nlocsm, nlocsm_node, nlocsm_bag_excerpt) and the ROS 1 tools
# (scripts/install-deps.sh). Writes OUT/summary.md and, per run, OUT/RUN/.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build/release"
out="$root/out/eval-node"
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    *) echo "eval-node: unknown argument $1" >&2; exit 2 ;;
  esac
done
node="$build/ros/nlocsm/nlocsm_node"
excerpt_tool="$build/ros/nlocsm_bag_excerpt"
cli="$build/nlocsm"
for f in "$node" "$excerpt_tool" "$cli"; do
  [ -x "$f" ] || { echo "eval-node: $f not built (cmake --build $build)" >&2; exit 1; }
done
shared="$root/../shared"
[ -f "$shared/datasets/intel-ros1.bag.xz" ] || { echo "eval-node: no intel-ros1.bag.xz" >&2; exit 1; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

# Every process started here is stopped on the way out, also on failure or Ctrl-C.
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# The tests' own preparation: the bag decompressed, its first 5 minutes as a bag of their own (and
# 1 s more of /tf: the last scans' odometry), and nlocsm slam on that excerpt.
data="$out/data"
if [ "$only" != summary ]; then
  "$root/ros/test/prepare_node_data.sh" "$shared" "$data" 300 "$cli" "$excerpt_tool" >&2
fi

# run NAME BAG RATE [REFERENCE]: the node on BAG played at RATE, results in $out/NAME; REFERENCE
# is nlocsm slam's output on BAG (run here when not given).
run() {
  local name=$1 input=$2 rate=$3 reference=${4:-} dir="$out/$1"
  rm -rf "$dir"
  mkdir -p "$dir/ros"
  local port
  port=$(free_port)
  export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOME="$dir/ros" ROS_LOG_DIR="$dir/ros/log"
  export ROS_IP=127.0.0.1
  unset ROS_HOSTNAME
  rosmaster --core -p "$port" > "$dir/rosmaster.log" 2>&1 &
  local master=$!
  pids+=("$master")
  local tries=0
  until rosparam list > /dev/null 2>&1; do
    tries=$((tries + 1))
    [ $tries -lt 150 ] || { echo "eval-node: no master on port $port" >&2; exit 1; }
    sleep 0.2
  done
  rosparam set /use_sim_time true
  "$node" __name:=nlocsm _scan_log_file:="$dir/scans.txt" \
      _trajectory_file:="$dir/trajectory-stamp.txt" > "$dir/node.log" 2>&1 &
  local pid=$!
  pids+=("$pid")
  echo "eval-node: $name: $(basename "$input") at ${rate}x ..." >&2
  local t0 t1 cpu0 cpu1
  # The player waits for the node's subscriptions; the CPU is counted from there.
  until grep -q "scans on" "$dir/node.log" 2>/dev/null; do
    kill -0 "$pid" 2>/dev/null || { echo "eval-node: the node died: $dir/node.log" >&2; exit 1; }
    sleep 0.1
  done
  cpu0=$(awk '{print $14 + $15}' "/proc/$pid/stat")
  t0=$(date +%s.%N)
  rosbag play -q --clock --wait-for-subscribers -r "$rate" "$input" --topics /scan /tf \
      > "$dir/player.log" 2>&1
  sleep 2  # the last scans' odometry, the last callbacks
  t1=$(date +%s.%N)
  cpu1=$(awk '{print $14 + $15}' "/proc/$pid/stat")
  echo "$t0 $t1 $cpu0 $cpu1 $(getconf CLK_TCK)" > "$dir/cpu.txt"
  kill -INT "$pid"
  wait "$pid" || echo "eval-node: $name: the node exited with $?" >&2
  kill -TERM "$master"  # (a background job of a script ignores SIGINT: python keeps it so)
  wait "$master" 2>/dev/null || true
  pids=()  # both reaped: their ids are no longer ours to signal
  # nlocsm slam on the same bag: the trajectory the node's should equal.
  if [ -n "$reference" ]; then
    cp -r "$reference" "$dir/cli"
  else
    "$cli" slam "$input" --out "$dir/cli" -q
  fi
}

if [ "$only" = "" ] || [ "$only" = realtime ]; then
  run realtime "$data/excerpt.bag" 1 "$data/reference"
fi
if [ "$only" = "" ] || [ "$only" = fast ]; then
  run fast "$data/intel-ros1.bag" 10
fi

# The numbers, into summary.md.
python3 - "$out" <<'EOF'
import os, re, sys
out = sys.argv[1]

def pct(v, q):
    if not v:
        return float('nan')
    v = sorted(v)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]

def trajectory(path):
    with open(path) as f:
        return [l.split() for l in f if l.strip()]

lines = ["| run | scans | dropped | without odometry | wait p50 / p99 ms "
         "| processing p50 / p99 / max ms | total p50 / p99 ms | CPU "
         "| back end lag max (nodes / s) | equal to nlocsm slam |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for name, label in (("realtime", "first 5 min, 1x"), ("fast", "whole bag, 10x")):
    d = os.path.join(out, name)
    if not os.path.isdir(d):
        continue
    rows = [l.split() for l in open(os.path.join(d, "scans.txt")) if not l.startswith("#")]
    wait = [float(r[2]) / 1000 for r in rows]
    proc = [float(r[3]) / 1000 for r in rows]
    total = [float(r[4]) / 1000 for r in rows]
    nodes = max(int(r[5]) for r in rows)
    behind = max(float(r[6]) for r in rows)
    t0, t1, c0, c1, tck = map(float, open(os.path.join(d, "cpu.txt")).read().split())
    cpu = (c1 - c0) / tck / (t1 - t0)
    log = open(os.path.join(d, "node.log"), errors="replace").read()
    m = re.search(r"(\d+) scans received, (\d+) processed \((\d+) without odometry\), "
                  r"(\d+) (?:skipped|rejected), (\d+) dropped", log)
    received, processed, unodometered, rejected, dropped = (
        map(int, m.groups()) if m else (0, 0, -1, 0, -1))
    node = trajectory(os.path.join(d, "trajectory-stamp.txt"))
    cli = trajectory(os.path.join(d, "cli", "trajectory-stamp.txt"))
    same = sum(1 for a, b in zip(node, cli) if a == b)
    first = next((k for k, (a, b) in enumerate(zip(node, cli)) if a != b), None)
    worst = max((max(abs(float(x) - float(y)) for x, y in zip(a[1:3], b[1:3]))
                 for a, b in zip(node, cli)), default=0.0)
    equal = (f"{same}/{len(cli)} poses" + ("" if first is None else
             f" (first difference at scan {first}, largest {worst:.3f} m)"))
    lines.append(f"| {label} | {received} | {dropped} (skipped {rejected}) | {unodometered} | "
                 f"{pct(wait, .5):.1f} / {pct(wait, .99):.1f} | "
                 f"{pct(proc, .5):.2f} / {pct(proc, .99):.2f} / {max(proc):.1f} | "
                 f"{pct(total, .5):.1f} / {pct(total, .99):.1f} | {100 * cpu:.0f} % of a core | "
                 f"{nodes} / {behind:.2f} | {equal} |")
text = "\n".join(lines) + "\n"
open(os.path.join(out, "summary.md"), "w").write(text)
print(text)
EOF
