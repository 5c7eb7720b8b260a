#!/bin/sh
# Runs Cyclone's ddsperf ping/pong and rsoi_dds_bench on this machine in one go, at the payload
# size of a Wrench on the wire, and prints both round trips and their ratio.
#   tests/bench/dds_vs_ddsperf.sh [BUILD_DIR]      (default: build)
# Both use the same CYCLONEDDS_URI (default: the loopback-only test configuration).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
bench="$build/tests/bench/rsoi_dds_bench"
[ -x "$bench" ] || { echo "build rsoi_dds_bench first (cmake --build $build --target rsoi_dds_bench)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "ddsperf not found (Debian package cyclonedds-tools)" >&2; exit 2; }
: "${CYCLONEDDS_URI:=file://$here/../support/cyclonedds_loopback.xml}"
export CYCLONEDDS_URI
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# A Wrench in XCDR2: header (int64 stamp, empty string = 4 + 1 + 3 pad, uint64 seq) + 6 doubles
# = 72 bytes of payload; ddsperf's KS topic of "size 72" carries the same number.
size=72
domain=98
ddsperf -D 12 -i $domain pong waitset >"$tmp/pong.txt" 2>&1 &
pong=$!
sleep 0.5
ddsperf -D 10 -i $domain ping size $size waitset >"$tmp/ping.txt" 2>&1 || true
kill $pong 2>/dev/null || true
wait $pong 2>/dev/null || true

# The secured round trip: a CA, the identities ping and pong and their permissions, made for the
# bench's two topics by rsoi itself (skipped without the rsoi binary and test plugins).
if [ -x "$build/bin/rsoi" ] && [ -d "$build/test_plugins" ]; then
  "$build/bin/rsoi" security init "$here/dds_bench_secure.json" --out "$tmp/security" \
    --plugin-path "$build/test_plugins" >/dev/null
  # The cloud bench's two topics are no manifest connection: grant them by editing the
  # permissions and re-signing them, as a deployment would after a hand edit.
  # bench/cloud goes the way of bench/ping (ping -> pong), bench/cloud_latency that of bench/pong.
  for p in ping pong; do
    sed -i -e 's|<topic>bench/ping</topic>|&<topic>bench/cloud</topic>|' \
      -e 's|<topic>bench/pong</topic>|&<topic>bench/cloud_latency</topic>|' "$tmp/security/$p/permissions.xml"
  done
  "$build/bin/rsoi" security sign "$tmp/security" >/dev/null
  export RSOI_BENCH_SECURITY="$tmp/security"
fi

"$bench" --benchmark_format=json --benchmark_out="$tmp/ours.json" --benchmark_out_format=json >/dev/null

python3 - "$tmp/ping.txt" "$tmp/ours.json" $size <<'PY'
import json, re, sys
lines = [l for l in open(sys.argv[1]) if " size " in l and "50%" in l]
if not lines:
    sys.exit("ddsperf printed no ping statistics:\n" + open(sys.argv[1]).read())
last = lines[-1]  # a one-second window after warm-up
p50 = float(re.search(r"50% ([0-9.]+)us", last).group(1))
p99 = float(re.search(r"99% ([0-9.]+)us", last).group(1))
ours = {b["name"]: b for b in json.load(open(sys.argv[2]))["benchmarks"]}
def get(name):
    return ours.get(f"{name}/iterations:20000/manual_time")
intra = ours["IntraWrenchRoundTrip/iterations:1000000"]
print(f"payload {sys.argv[3]} bytes, round trip (us)                      p50       p99")
print(f"  ddsperf ping/pong (waitset)                    {p50:9.2f} {p99:9.2f}")
print(f"  rsoi intra-process channels                    {intra['p50_us']:9.3f} {intra['p99_us']:9.3f}")
# inline: written by the calling thread (sim clock); thread: through the publisher threads (real clock)
for h in ("inline", "thread"):
    dds = get(f"DdsWrenchRoundTrip/{h}")
    ros = get(f"Ros2PoseRoundTrip/{h}")
    if not dds:
        continue
    print(f"  [{h}] rsoi DDS ports (Wrench)                {dds['p50_us']:9.2f} {dds['p99_us']:9.2f}")
    print(f"  [{h}] ratio rsoi DDS / ddsperf               {dds['p50_us'] / p50:9.2f} {dds['p99_us'] / p99:9.2f}   (target p50 <= 1.2)")
    if ros:
        print(f"  [{h}] rsoi ROS 2 (Pose) to the simulated dVRK {ros['p50_us']:9.2f} {ros['p99_us']:9.2f}")
        print(f"  [{h}] ratio ROS 2 / rsoi DDS                 {ros['p50_us'] / dds['p50_us']:9.2f} {ros['p99_us'] / dds['p99_us']:9.2f}   (target p50 <= 1.2)")
        print(f"  [{h}] ratio ROS 2 / ddsperf                  {ros['p50_us'] / p50:9.2f} {ros['p99_us'] / p99:9.2f}")
th, sec = get("DdsWrenchRoundTrip/thread"), get("DdsWrenchRoundTrip/secured")
if th and sec and "p50_us" in sec:
    print(f"  [secured] rsoi DDS ports, DDS Security        {sec['p50_us']:9.2f} {sec['p99_us']:9.2f}")
    print(f"  security overhead, secured / thread          {sec['p50_us'] / th['p50_us']:9.2f} {sec['p99_us'] / th['p99_us']:9.2f}")
th, il = get("DdsWrenchRoundTrip/thread"), get("DdsWrenchRoundTrip/inline")
if th and il:
    print(f"  publisher thread / inline, DDS                 {th['p50_us'] / il['p50_us']:9.2f} {th['p99_us'] / il['p99_us']:9.2f}")
th, il = get("Ros2PoseRoundTrip/thread"), get("Ros2PoseRoundTrip/inline")
if th and il:
    print(f"  publisher thread / inline, ROS 2               {th['p50_us'] / il['p50_us']:9.2f} {th['p99_us'] / il['p99_us']:9.2f}")
for n in (8000, 100000):
    b = ours.get(f"DdsCloudOneWay/{n}/iterations:200/manual_time")
    if b:
        print(f"  point cloud {n:>6} points, one way  p50 {b['p50_us']:9.1f}  p99 {b['p99_us']:9.1f}")
    s = ours.get(f"DdsCloudOneWaySecured/{n}/iterations:200/manual_time")
    if b and s and "p50_us" in s:
        print(f"  [secured]   {n:>6} points, one way  p50 {s['p50_us']:9.1f}  p99 {s['p99_us']:9.1f}"
              f"   secured / plain {s['p50_us'] / b['p50_us']:.2f} {s['p99_us'] / b['p99_us']:.2f}")
PY
