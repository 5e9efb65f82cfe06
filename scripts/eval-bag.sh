#!/usr/bin/env bash
# ROS 1 bag input, measured (docs/ros-bags.md): nlocsm slam on the shared intel bag
# (intel-ros1.bag.xz, unpacked into OUT) and on the Carmen recording it was made from
# (intel-raw.log.gz), both scored on the Freiburg benchmark's relations by stamp, with the speed
# of each and the bag reading's own rate (summary.json's rules and read stages: the two passes);
# then nlocsm localize on the bag and on the log (global localisation on the intel-odom case's
# map), for information.
# --diagnose: also the log rewritten with each of the bag's differences from it (readings over
# 20 m dropped, the ODOM lines interpolated at the scan stamps as odometry instead of the
# FLASER's odometry fields, the scans sorted by stamp) and with all three.
#   scripts/eval-bag.sh [--build DIR] [--out DIR] [--diagnose] [nlocsm slam flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release out=out/bag diagnose=0 flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --diagnose) diagnose=1; shift ;;
    *) flags+=("$1"); shift ;;
  esac
done
shared=${NLOCSM_SHARED_DIR:-../shared}
xz=$shared/datasets/intel-ros1.bag.xz
log=$shared/datasets/intel-raw.log.gz
relations=$shared/datasets/intel.relations
for f in "$xz" "$log" "$relations"; do [ -f "$f" ] || { echo "eval-bag: no $f" >&2; exit 1; }; done
mkdir -p "$out"
bag=$out/intel-ros1.bag
[ -f "$bag" ] || xz -dc "$xz" > "$bag"

summary() {
  /usr/bin/python3 - "$1/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
st = s['seconds_by_stage']
line = '%d scans in %.2f s (%.0f scans/s)' % (s['scans'], s['seconds'], s['scans_per_second'])
if s.get('input') == 'ros1_bag':
    b = s['bag']
    read = st['rules'] + st['read']
    line += ('; bag read: first pass %.3f s, second %.3f s: %.0f scans/s; odometry %s; mount %s; '
             'bad messages %d; scans without odometry %s; stamps backwards %d'
             % (st['rules'], st['read'], s['scans'] / read, s['odometry'], b['mount_source'],
                s['bad_messages'], {k: v for k, v in b['scans_without_odometry'].items() if v},
                s['stamps_backwards']))
else:
    line += '; odometry %s; stamps backwards %d' % (s['odometry'], s['stamps_backwards'])
if 'states' in s:
    line += '; states %s' % {k: v for k, v in s['states'].items() if v}
print(line)
PY
}

# run NAME nlocsm-arguments...: runs, scores on the relations by stamp, summarises.
run() {
  local name=$1
  shift
  "$build/nlocsm" "$@" --out "$out/$name" -q
  echo "== $name: nlocsm $*"
  /usr/bin/python3 "$shared/tools/eval_relations.py" "$log" "$out/$name/trajectory-stamp.txt" \
    "$relations" --key stamp | tail -4
  summary "$out/$name"
}

run slam-log slam "$log" ${flags[@]+"${flags[@]}"}
run slam-bag slam "$bag" ${flags[@]+"${flags[@]}"}
run localize-bag localize "$shared/cases/intel-odom/map.yaml" "$bag"
run localize-log localize "$shared/cases/intel-odom/map.yaml" "$log"

if [ "$diagnose" = 1 ]; then
  printf 'range:\n  max_range_m: 20.0\n' > "$out/range-20.yaml"
  /usr/bin/python3 - "$log" "$out" <<'PY'
import bisect, gzip, math, sys
lines = gzip.open(sys.argv[1], 'rt').read().splitlines()
odom = sorted((float(t[7]), float(t[1]), float(t[2]), float(t[3]))
              for t in (l.split() for l in lines) if t and t[0] == 'ODOM')
stamps = [o[0] for o in odom]

def interpolated(s):  # as tf2: linear in position, the shorter way round in heading
    k = min(max(bisect.bisect_right(stamps, s), 1), len(odom) - 1)
    a, b = odom[k - 1], odom[k]
    u = min(max((s - a[0]) / (b[0] - a[0]), 0.0), 1.0)
    d = math.atan2(math.sin(b[3] - a[3]), math.cos(b[3] - a[3]))
    return a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2]), a[3] + u * d

def with_interpolated_odometry(lines):
    out = []
    for l in lines:
        t = l.split()
        if t and t[0] == 'FLASER':
            n = int(t[1])
            t[n + 5:n + 8] = ['%.6f' % v for v in interpolated(float(t[n + 8]))]
            l = ' '.join(t)
        out.append(l)
    return out

def sorted_by_stamp(lines):
    at = [i for i, l in enumerate(lines) if l.startswith('FLASER')]
    stamp = lambda i: float(lines[i].split()[int(lines[i].split()[1]) + 8])
    out = list(lines)
    for i, j in zip(at, sorted(at, key=stamp)):
        out[i] = lines[j]
    return out

for name, text in [('odometry', with_interpolated_odometry(lines)), ('sorted', sorted_by_stamp(lines)),
                   ('all', with_interpolated_odometry(sorted_by_stamp(lines)))]:
    open('%s/log-%s.txt' % (sys.argv[2], name), 'w').write('\n'.join(text) + '\n')
PY
  run log-range-20 slam "$log" --config "$out/range-20.yaml"
  run log-interpolated-odometry slam "$out/log-odometry.txt"
  run log-sorted slam "$out/log-sorted.txt"
  run log-all-three slam "$out/log-all.txt" --config "$out/range-20.yaml"
fi
