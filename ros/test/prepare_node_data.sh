#!/usr/bin/env bash
# The node tests' data (the ctest fixture ros_node_data), into DATA_DIR:
#   intel-ros1.bag    ../shared/datasets/intel-ros1.bag.xz decompressed
#   excerpt.bag       its first SECONDS (nlocsm_bag_excerpt): what the tests play
#   reference/        nlocsm slam on excerpt.bag: the trajectory and map the node must match
# Exits 77 (skipped) when the dataset is absent.
#   prepare_node_data.sh SHARED_DIR DATA_DIR SECONDS NLOCSM NLOCSM_BAG_EXCERPT
set -euo pipefail
shared=$1 data=$2 seconds=$3 nlocsm=$4 excerpt_tool=$5
xz_bag="$shared/datasets/intel-ros1.bag.xz"
if [ ! -f "$xz_bag" ]; then
  echo "prepare_node_data: $xz_bag absent: the node tests are skipped"
  exit 77
fi
mkdir -p "$data"
# Decompressed once per build folder (36 MB, 0.2 s), through a temporary name: an interrupted
# run leaves no half bag.
if [ ! -f "$data/intel-ros1.bag" ] || [ "$xz_bag" -nt "$data/intel-ros1.bag" ]; then
  xz -dkc "$xz_bag" > "$data/intel-ros1.bag.part"
  mv "$data/intel-ros1.bag.part" "$data/intel-ros1.bag"
fi
"$excerpt_tool" "$data/intel-ros1.bag" "$data/excerpt.bag" "$seconds"
rm -rf "$data/reference"
"$nlocsm" slam "$data/excerpt.bag" --out "$data/reference" -q
test -s "$data/reference/trajectory-stamp.txt"
test -s "$data/reference/map.yaml"
echo "prepare_node_data: $(wc -l < "$data/reference/trajectory-stamp.txt") scans in the first $seconds s"
