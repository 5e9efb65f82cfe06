#!/usr/bin/env bash
# The saved state measured: ../shared/datasets/intel-raw.log.gz mapped in two sessions (its first
# half, saved with --save-state; its second half with --resume) against one session over the
# whole, scored on the Freiburg relations whose two scans both lie in the second half, and on all.
# --split N: the first session takes the first N scans instead of half.
#   scripts/eval-resume.sh [--build DIR] [--out DIR] [--split N] [slam flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release out=out/resume split= flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --split) split=$2; shift 2 ;;
    *) flags+=("$1"); shift ;;
  esac
done
data=${NLOCSM_SHARED_DIR:-../shared}/datasets
tools=${NLOCSM_SHARED_DIR:-../shared}/tools
log=$data/intel-raw.log.gz
[ -f "$log" ] || { echo "eval-resume: no $log" >&2; exit 1; }
mkdir -p "$out"
scans=$(zcat "$log" | grep -c '^FLASER')
half=$((scans / 2))
if [ -n "$split" ]; then
  [[ "$split" =~ ^[0-9]+$ ]] && [ "$split" -gt 0 ] && [ "$split" -lt "$scans" ] ||
    { echo "eval-resume: --split takes a scan count between 1 and $((scans - 1))" >&2; exit 2; }
  half=$split
fi
zcat "$log" | awk -v h="$half" '/^FLASER/{n++} n <= h' > "$out/first.log"
zcat "$log" | awk -v h="$half" '/^FLASER/{n++} n > h || /^(#|PARAM)/' > "$out/second.log"
"$build/nlocsm" slam "$log" --out "$out/whole" -q "${flags[@]}"
"$build/nlocsm" slam "$out/first.log" --out "$out/first" --save-state "$out/first.state" -q "${flags[@]}"
"$build/nlocsm" slam "$out/second.log" --out "$out/second" --resume "$out/first.state" -q "${flags[@]}"
cat "$out/first/trajectory-stamp.txt" "$out/second/trajectory-stamp.txt" > "$out/sessions-stamp.txt"
# The relations of the second session's part: both stamps among its scans'.
/usr/bin/python3 - "$out/second/trajectory-stamp.txt" "$data/intel.relations" "$out/second.relations" <<'PY'
import sys
stamps = sorted(float(l.split()[0]) for l in open(sys.argv[1]))
import bisect
def has(t):
    k = bisect.bisect_left(stamps, t - 1e-4)
    return k < len(stamps) and abs(stamps[k] - t) <= 1e-4
kept = [l for l in open(sys.argv[2]) if l.split() and has(float(l.split()[0])) and has(float(l.split()[1]))]
open(sys.argv[3], 'w').writelines(kept)
print('eval-resume: %d relations in the second session\'s part' % len(kept))
PY
for run in whole sessions; do
  traj=$out/whole/trajectory-stamp.txt
  [ $run = sessions ] && traj=$out/sessions-stamp.txt
  for rel in second all; do
    relations=$out/second.relations
    [ $rel = all ] && relations=$data/intel.relations
    echo "== $run, $rel relations"
    /usr/bin/python3 "$tools/eval_relations.py" "$log" "$traj" "$relations" --key stamp
  done
done
