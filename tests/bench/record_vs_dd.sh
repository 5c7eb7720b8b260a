#!/usr/bin/env bash
# The recorder's MCAP write bandwidth (uncompressed images, rsoi_record_bench BM_McapWrite/Image_none)
# beside dd's to the same directory, in the same run. Usage: tests/bench/record_vs_dd.sh [build dir] [dir]
set -euo pipefail
build=${1:-build}
dir=${2:-${TMPDIR:-/tmp}}
out=$dir/rsoi_dd_$$.bin
dd_line=$(dd if=/dev/zero of="$out" bs=1M count=2048 conv=fdatasync 2>&1 | tail -1)
rm -f "$out"
echo "dd (2 GiB, fdatasync): $dd_line"
RSOI_BENCH_DIR=$dir "$build/tests/bench/rsoi_record_bench" --benchmark_filter='BM_McapWrite/Image_none' \
  --benchmark_min_time=3 2>/dev/null | grep BM_
