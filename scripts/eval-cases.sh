#!/usr/bin/env bash
# Matches every case of ../shared/cases and scores it with ../shared/tools/eval_matches.py.
#   scripts/eval-cases.sh [--build DIR] [--out DIR] [nlocsm match flags...]
# e.g. scripts/eval-cases.sh --profile paper;  scripts/eval-cases.sh --build build/native
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release
out=out/eval
flags=()  # everything else goes to nlocsm match, wherever it stands
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) flags+=("$1"); shift ;;
  esac
done
shared=${NLOCSM_SHARED_DIR:-../shared}
[ -d "$shared/cases" ] || { echo "eval-cases: no $shared/cases" >&2; exit 1; }
mkdir -p "$out"
for dir in "$shared"/cases/*/; do
  name=$(basename "$dir")
  status=0
  "$build/nlocsm" match "$dir" --out "$out/$name.jsonl" -q ${flags[@]+"${flags[@]}"} || status=$?
  [ $status -le 2 ] || { echo "eval-cases: nlocsm failed on $name" >&2; exit $status; }
  /usr/bin/python3 "$shared/tools/eval_matches.py" "$dir" "$out/$name.jsonl" --labels "$name"
  echo
done
