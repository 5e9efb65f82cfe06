#!/usr/bin/env bash
# The sensor-rate run: nlocsm slam on ../shared/datasets/intel-raw.log.gz (13,631 scans), timed
# and measured with /usr/bin/time -v (peak resident memory), scored on the Freiburg benchmark's
# relations by index and by stamp, with the back end's lag from summary.json.
# --drop N: the log without its first N scans (another draw of the same run; every relation
# stays in it).
#   scripts/eval-raw.sh [--build DIR] [--out DIR] [--drop N] [nlocsm slam flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release out=out/raw drop=0 flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --drop) drop=$2; shift 2 ;;
    *) flags+=("$1"); shift ;;
  esac
done
shared=${NLOCSM_SHARED_DIR:-../shared}
log=$shared/datasets/intel-raw.log.gz
[ -f "$log" ] || { echo "eval-raw: no $log" >&2; exit 1; }
[[ "$drop" =~ ^(0|[1-9][0-9]*)$ ]] || { echo "eval-raw: --drop takes a scan count" >&2; exit 2; }
mkdir -p "$out"
if [ "$drop" -gt 0 ]; then
  zcat "$log" | awk -v k="$drop" '/^FLASER/ { if (++n <= k) next } { print }' > "$out/log.txt"
  log=$out/log.txt
fi
/usr/bin/time -v "$build/nlocsm" slam "$log" --out "$out" -q ${flags[@]+"${flags[@]}"} 2> "$out/time.txt"
grep -E "Elapsed|Maximum resident" "$out/time.txt"
/usr/bin/python3 "$shared/tools/eval_relations.py" "$log" "$out/trajectory.txt" "$shared/datasets/intel.relations"
/usr/bin/python3 "$shared/tools/eval_relations.py" "$log" "$out/trajectory-stamp.txt" \
  "$shared/datasets/intel.relations" --key stamp | head -1
/usr/bin/python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
b, lc = s['back_end'], s['loop_closure']
print('%d scans in %.2f s (%.0f scans/s, %.0fx real time), %d nodes; front end %.2f s, back end '
      'after the last scan %.2f s; back end at most %d nodes / %.2f s behind; %d searches, %d '
      'closures; %d submaps (%d trimmed); %.0f MB accounted'
      % (s['scans'], s['seconds'], s['scans_per_second'], s['real_time_factor'], s['nodes'],
         s['seconds_by_stage']['front_end'], s['seconds_by_stage']['back_end_wait'],
         b['max_nodes_waiting'], b['max_seconds_behind'], lc['searches'], lc['accepted'],
         b['submaps'], b['trimmed_submaps'], s['memory_bytes'] / 1e6))
PY
