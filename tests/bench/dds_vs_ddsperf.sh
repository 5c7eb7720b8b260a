#!/bin/sh
# Runs Cyclone's ddsperf ping/pong and rsoi_dds_bench on this machine in one go and prints both:
#   - the small-sample round trip (a Wrench on the wire, 72 bytes), p50 and p99;
#   - the one-way latency of a 100 000-point cloud (3.5 MB) and of a 1280x768 rgb8 stereo pair
#     (5.9 MB), against ddsperf's round trip of the same payload size halved.
#   tests/bench/dds_vs_ddsperf.sh [BUILD_DIR]      (default: build)
# Both sides run under the same Cyclone configuration: RSOI's defaults
# (framework/transport/dds/cyclonedds_rsoi.xml, which the transport applies itself) followed by
# CYCLONEDDS_URI (default: the loopback-only test configuration). ddsperf is also run under
# CYCLONEDDS_URI alone (Cyclone's own defaults), for comparison. Our readers block in
# RemoteReader::WaitUnread, the path of an on_input instance fed from another process.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
bench="$build/tests/bench/rsoi_dds_bench"
[ -x "$bench" ] || { echo "build rsoi_dds_bench first (cmake --build $build --target rsoi_dds_bench)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "ddsperf not found (Debian package cyclonedds-tools)" >&2; exit 2; }
: "${CYCLONEDDS_URI:=file://$here/../support/cyclonedds_loopback.xml}"
export CYCLONEDDS_URI
plain_uri=$CYCLONEDDS_URI
rsoi_uri="$(cat "$here/../../framework/transport/dds/cyclonedds_rsoi.xml"),$CYCLONEDDS_URI"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# ddsperf ping/pong (waitset at both ends) of SIZE bytes for 10 s under URI: OUT gets the output.
ddsperf_pingpong() {  # URI SIZE OUT
  CYCLONEDDS_URI=$1 ddsperf -D 12 -i 98 pong waitset >"$tmp/pong.txt" 2>&1 &
  pong=$!
  sleep 0.5
  CYCLONEDDS_URI=$1 ddsperf -D 10 -i 98 ping size "$2" waitset >"$3" 2>&1 || true
  kill $pong 2>/dev/null || true
  wait $pong 2>/dev/null || true
}

# A Wrench in XCDR2: header (int64 stamp, empty string = 4 + 1 + 3 pad, uint64 seq, uint64
# writer_seq) + 6 doubles = 80 bytes of payload; ddsperf's KS topic of "size 80" carries the same.
small=80
cloud=3500000   # 100 000 points x 35 bytes (xyz, normals, rgb, row, col)
stereo=5898240  # two 1280 x 768 rgb8 images
ddsperf_pingpong "$rsoi_uri" $small "$tmp/ping_small.txt"
ddsperf_pingpong "$rsoi_uri" $cloud "$tmp/ping_cloud.txt"
ddsperf_pingpong "$rsoi_uri" $stereo "$tmp/ping_stereo.txt"
ddsperf_pingpong "$plain_uri" $cloud "$tmp/ping_cloud_plain.txt"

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

python3 - "$tmp" <<'PY'
import json, re, sys
tmp = sys.argv[1]
def ddsperf(name):
    text = open(f"{tmp}/{name}").read()
    lines = [l for l in text.splitlines() if " size " in l and "50%" in l]
    if not lines:
        sys.exit(f"ddsperf printed no ping statistics ({name}):\n" + text)
    # ddsperf prints one-second windows; after the first (warm-up) each window's p50 and p99 are
    # combined as the count-weighted median over the windows, and the worst window's p99 is kept
    windows = lines[1:] or lines
    def weighted_median(q):
        vals = sorted((float(re.search(q + r" ([0-9.]+)us", l).group(1)), int(re.search(r"cnt (\d+)", l).group(1)))
                      for l in windows)
        total = sum(c for _, c in vals)
        acc = 0
        for v, c in vals:
            acc += c
            if acc * 2 >= total:
                return v, total
        return vals[-1][0], total
    p50, total = weighted_median("50%")
    p99, _ = weighted_median("99%")
    worst = max(float(re.search(r"99% ([0-9.]+)us", l).group(1)) for l in windows)
    return p50, p99, total, worst
ours = {b["name"]: b for b in json.load(open(f"{tmp}/ours.json"))["benchmarks"]}
def get(name):
    return ours.get(name)
p50, p99, n, worst = ddsperf("ping_small.txt")
intra = ours["IntraWrenchRoundTrip/iterations:1000000"]
print(f"small samples, round trip (us)                   p50       p99")
print(f"  ddsperf ping/pong (waitset), {n} round trips {p50:9.2f} {p99:9.2f}   (worst one-second window's p99 {worst:.1f})")
print(f"  rsoi intra-process channels                    {intra['p50_us']:9.3f} {intra['p99_us']:9.3f}")
for h in ("inline", "thread"):
    dds = get(f"DdsWrenchRoundTrip/{h}/iterations:20000/manual_time")
    ros = get(f"Ros2PoseRoundTrip/{h}/iterations:20000/manual_time")
    if not dds:
        continue
    print(f"  [{h}] rsoi DDS ports (Wrench), on arrival    {dds['p50_us']:9.2f} {dds['p99_us']:9.2f}")
    print(f"  [{h}] ratio rsoi DDS / ddsperf               {dds['p50_us'] / p50:9.2f} {dds['p99_us'] / p99:9.2f}")
    if ros:
        print(f"  [{h}] rsoi ROS 2 (Pose) to the simulated dVRK {ros['p50_us']:9.2f} {ros['p99_us']:9.2f}")
        print(f"  [{h}] ratio ROS 2 / ddsperf                  {ros['p50_us'] / p50:9.2f} {ros['p99_us'] / p99:9.2f}")
th, sec = get("DdsWrenchRoundTrip/thread"), get("DdsWrenchRoundTrip/secured")
if th and sec and "p50_us" in sec:
    print(f"  [secured] rsoi DDS ports, DDS Security        {sec['p50_us']:9.2f} {sec['p99_us']:9.2f}")
    print(f"  security overhead, secured / thread          {sec['p50_us'] / th['p50_us']:9.2f} {sec['p99_us'] / th['p99_us']:9.2f}")
for n in (8000, 100000):
    b, s = get(f"DdsCloudOneWay/{n}/0/iterations:200/manual_time"), get(f"DdsCloudOneWaySecured/{n}/iterations:200/manual_time")
    if b and s and "p50_us" in s:
        print(f"  [secured] {n:>6}-point cloud one way p50 {s['p50_us'] / 1e3:9.2f} ms p99 {s['p99_us'] / 1e3:9.2f} ms"
              f"   secured / plain {s['p50_us'] / b['p50_us']:.2f} {s['p99_us'] / b['p99_us']:.2f}")
print(f"large samples, one way (ms)                      p50       p99   ratio p50 (target <= 1.5)")
for label, file, bench in (("100 000-point cloud, 3.5 MB", "ping_cloud.txt", "DdsCloudOneWay/100000/0/iterations:200/manual_time"),
                           ("1280x768 rgb8 stereo pair, 5.9 MB", "ping_stereo.txt", "DdsStereoOneWay/iterations:200/manual_time")):
    p50, p99, n, _ = ddsperf(file)
    print(f"  {label}")
    print(f"    ddsperf round trip / 2, {n:4d} round trips   {p50 / 2e3:9.2f} {p99 / 2e3:9.2f}")
    b = get(bench)
    if b:
        print(f"    rsoi DDS ports (publisher thread)          {b['p50_us'] / 1e3:9.2f} {b['p99_us'] / 1e3:9.2f}   {b['p50_us'] / (p50 / 2):5.2f}")
    b = get(bench.replace("/100000/0/", "/100000/1/"))
    if b and "Cloud" in bench:
        print(f"    rsoi DDS ports (written inline)            {b['p50_us'] / 1e3:9.2f} {b['p99_us'] / 1e3:9.2f}   {b['p50_us'] / (p50 / 2):5.2f}")
p50, p99, n, _ = ddsperf("ping_cloud_plain.txt")
print(f"  3.5 MB, ddsperf under Cyclone's defaults (CYCLONEDDS_URI only): {p50 / 2e3:.2f} / {p99 / 2e3:.2f} ms ({n} round trips)")
b = get("DdsCloudOneWay/8000/0/iterations:200/manual_time")
if b:
    print(f"  8 000-point cloud (280 kB), rsoi one way: {b['p50_us'] / 1e3:.2f} / {b['p99_us'] / 1e3:.2f} ms")
PY
