#!/usr/bin/env bash
# The live view's load on a 1 kHz real-clock deployment (tests/integration/live_view/live_teleop.json):
# p99 step time and deadline misses with 0, 1 and 10 Foxglove clients subscribed to every channel
# (the two camera images included), and the frames/s a page's image stream receives, one run each,
# one after the other on the same machine. Numbers only mean something beside each other.
# Usage: tests/bench/live_view_load.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
seconds=${2:-15}
for n in 0 1 10; do
  RSOI_NODE_MODULES=$PWD/build/node/node_modules node tests/interop/node/live_view.mjs load --clients "$n" \
    --seconds "$seconds" --rsoi "$build/bin/rsoi" --manifest tests/integration/live_view/live_teleop.json \
    --out "$build/live_view_load/$n"
done
