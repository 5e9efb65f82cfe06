#!/usr/bin/env bash
# Runs nlocsm slam on every keyframe log of ../shared/datasets (*-corrected*), with loop closure
# and without (--no-loop-closure), and scores each trajectory with
# ../shared/tools/eval_trajectory.py (relation errors at steps 1 and 10, ATE), then one table.
# The sensor-rate intel-raw log has no corrected poses: scripts/eval-raw.sh scores it on the
# benchmark's relations.
# One run is one draw: a closure more or less at a doorway moves the ATE by centimetres. With
# --starts N, each log is also run N times with loop closure, starting at its scans 0 .. N-1 (the
# scans before dropped, the rest scored), and the spread is printed.
#   scripts/eval-slam.sh [--build DIR] [--out DIR] [--starts N] [--nlocsm BIN] [nlocsm slam flags...]
# e.g. scripts/eval-slam.sh --no-odometry;  scripts/eval-slam.sh --config my.yaml
#      scripts/eval-slam.sh --starts 10 --nlocsm /other/build/nlocsm   (another version)
set -euo pipefail
here=$PWD
cd "$(dirname "$0")/.."
build=build/release
out=out/slam
starts=0
nlocsm=
flags=()  # everything else goes to nlocsm slam, wherever it stands
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --starts) starts=$2; shift 2 ;;
    --nlocsm) nlocsm=$2; shift 2 ;;
    *) flags+=("$1"); shift ;;
  esac
done
# --nlocsm is the caller's path; --build and --out are the repository's.
if [ -z "$nlocsm" ]; then nlocsm=$build/nlocsm; elif [[ "$nlocsm" != /* ]]; then nlocsm=$here/$nlocsm; fi
[[ "$starts" =~ ^(0|[1-9][0-9]*)$ ]] || { echo "eval-slam: --starts takes a count" >&2; exit 2; }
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
  "$nlocsm" slam "$log" --out "$out/$run" -q ${mode_flags[@]+"${mode_flags[@]}"} ${flags[@]+"${flags[@]}"}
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

[ "$starts" -gt 0 ] || exit 0
# The spread over start scans, loop closure on.
echo
echo "log                      starts  step1 m (mean)  deg (mean)  ATE m: mean    min    max"
for log in "$shared"/datasets/*-corrected.log*; do
  name=$(basename "$log"); name=${name%%.*}
  rows=$out/$name-starts.txt
  : > "$rows"
  for ((k = 0; k < starts; ++k)); do
    run=$out/$name-start$k
    mkdir -p "$run"
    # The log from its k-th scan on: the scans before and the odometry before them dropped.
    /usr/bin/python3 - "$log" "$k" "$run/log.gz" <<'PY'
import gzip, sys
src, k, dst = sys.argv[1], int(sys.argv[2]), sys.argv[3]
opener = gzip.open if src.endswith('.gz') else open
seen = 0
with opener(src, 'rt') as f, gzip.open(dst, 'wt') as g:
    for line in f:
        fields = line.split(None, 1)
        kind = fields[0] if fields else ''
        if kind in ('FLASER', 'ROBOTLASER1'):
            seen += 1
            if seen <= k:
                continue
        elif kind != 'PARAM' and not line.startswith('#') and seen < k:
            continue
        g.write(line)
PY
    "$nlocsm" slam "$run/log.gz" --out "$run" -q ${flags[@]+"${flags[@]}"}
    /usr/bin/python3 "$shared/tools/eval_trajectory.py" "$run/log.gz" "$run/trajectory.txt" --steps 1 --json \
      > "$run/eval.json"
    /usr/bin/python3 -c "
import json, sys
ev = json.load(open(sys.argv[1]))
r = next(x for x in ev['relations'] if x['step'] == 1)
ate = ev['ate']['rmse_trans_m'] if ev.get('ate') else float('nan')
print(r['abs_trans_m']['mean'], r['abs_rot_deg']['mean'], ate)" "$run/eval.json" >> "$rows"
    rm -f "$run/log.gz" "$run/map.pgm" "$run/map.png" "$run/map.yaml"
  done
  /usr/bin/python3 - "$name" "$rows" <<'PY'
import sys
rows = [list(map(float, l.split())) for l in open(sys.argv[2]) if l.strip()]
mean = lambda i: sum(r[i] for r in rows) / len(rows)
ate = [r[2] for r in rows]
print('%-24s %6d  %14.4f  %10.3f  %12.3f  %5.3f  %5.3f' % (sys.argv[1], len(rows), mean(0), mean(1),
      mean(2), min(ate), max(ate)))
print('  ATE by start: ' + ' '.join('%.3f' % a for a in ate))
PY
done
