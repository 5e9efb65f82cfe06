#!/usr/bin/env bash
# Runs nlocsm slam on every keyframe log of ../shared/datasets (*-corrected*), with loop closure
# and without (--no-loop-closure), and scores each trajectory with
# ../shared/tools/eval_trajectory.py (relation errors at steps 1 and 10, ATE), then one table.
# The sensor-rate intel-raw log has no corrected poses: scripts/eval-raw.sh scores it on the
# benchmark's relations.
#   scripts/eval-slam.sh [--build DIR] [--out DIR] [nlocsm slam flags...]
# e.g. scripts/eval-slam.sh --no-odometry;  scripts/eval-slam.sh --config my.yaml
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release
out=out/slam
flags=()  # everything else goes to nlocsm slam, wherever it stands
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) flags+=("$1"); shift ;;
  esac
done
shared=${NLOCSM_SHARED_DIR:-../shared}
compgen -G "$shared/datasets/*-corrected.log*" > /dev/null || { echo "eval-slam: no logs in $shared/datasets" >&2; exit 1; }
mkdir -p "$out"
table=$(mktemp)
trap 'rm -f "$table"' EXIT
for log in "$shared"/datasets/*-corrected.log*; do
  for mode in loops front-end; do
  name=$(basename "$log"); name=${name%%.*}
  run=$name-$mode
  mode_flags=()
  [ "$mode" = front-end ] && mode_flags=(--no-loop-closure)
  "$build/nlocsm" slam "$log" --out "$out/$run" -q ${mode_flags[@]+"${mode_flags[@]}"} ${flags[@]+"${flags[@]}"}
  echo "== $run"
  /usr/bin/python3 "$shared/tools/eval_trajectory.py" "$log" "$out/$run/trajectory.txt" --steps 1,10 \
    | tee "$out/$run/eval.txt"
  /usr/bin/python3 "$shared/tools/eval_trajectory.py" "$log" "$out/$run/trajectory.txt" --steps 1,10 --json \
    > "$out/$run/eval.json"
  /usr/bin/python3 - "$run" "$out/$run/eval.json" "$out/$run/summary.json" >> "$table" <<'PY'
import json, sys
name, ev, su = sys.argv[1], json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
def rel(step):
    r = next(x for x in ev['relations'] if x['step'] == step)
    return r['abs_trans_m']['mean'], r['abs_rot_deg']['mean']
t1, r1 = rel(1); t10, r10 = rel(10)
ate = ev['ate']['rmse_trans_m']
lc = su.get('loop_closure', {})
closures = str(lc['accepted']) if lc.get('enabled') else '-'
print('%-24s %6d %9.0f %8.0fx %8.4f %7.3f %8.4f %7.3f %7.3f %8s' % (
    name, su['scans'], su['scans_per_second'], su['real_time_factor'], t1, r1, t10, r10, ate,
    closures))
PY
  echo
  done
done
echo "run                       scans  scans/s  realtime  step1 m  deg     step10 m  deg     ATE m  closures"
cat "$table"
