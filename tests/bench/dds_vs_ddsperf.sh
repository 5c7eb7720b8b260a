#!/bin/sh
# Runs Cyclone's ddsperf ping/pong and rsoi_dds_bench on this machine in one go and prints both:
#   - the small-sample round trip (a Wrench on the wire, 80 bytes), p50 and p99;
#   - the one-way latency of a 100 000-point cloud (3.5 MB) (and, on loopback, of a 1280x768 rgb8
#     stereo pair, 5.9 MB), against ddsperf's round trip of the same payload size halved;
#   ddsperf prints half its round trip (ping/pong: the ping records (now - the source timestamp
#   the pong wrote back) / 2): taken as printed against our one ways, doubled against our round
#   trips;
#   - each plain and secured (DDS Security: ddsperf with the same identities and governance as
#     the bench, given in its Cyclone configuration), and the security overhead as a ratio.
#   tests/bench/dds_vs_ddsperf.sh [--netns | --both] [BUILD_DIR]      (default: build)
# Where the two ends run:
#   (default)  both on this host's loopback, under CYCLONEDDS_URI (default: the loopback-only test
#              configuration);
#   --netns    each end in a network namespace of its own (rsoi-bp<pid>, rsoi-bq<pid>, made and
#              removed here) joined by a veth pair (10.214.0.1 and .2/24, MTU 1500 as on
#              Ethernet), Cyclone bound to its end of the link with multicast discovery, as the
#              TwoHosts tests do; the bench's peer is started over there through
#              RSOI_BENCH_PEER_PREFIX ("ip netns exec NS env CYCLONEDDS_URI=..."). Needs root
#              (CAP_NET_ADMIN). One-way times still compare steady-clock stamps of two processes:
#              network namespaces share the host's clock;
#   --both     loopback, then the namespaces, in the same run, and their ratio.
# After the full bench each site also runs $RSOI_CLOUD_ROUNDS (5) rounds that alternate ddsperf
# and the bench's cloud one way, and prints each round's ratio and their median: the cloud figure
# to quote on a loaded machine.
# Both sides run under the same Cyclone configuration: RSOI's defaults
# (framework/transport/dds/cyclonedds_rsoi.xml, which the transport applies itself) followed by
# the site's configuration. On loopback ddsperf is also run under CYCLONEDDS_URI alone (Cyclone's
# own defaults), for comparison. Our readers block in RemoteReader::WaitUnread, the path of an
# on_input instance fed from another process. The load average is printed at the start and the
# end: on a shared machine only ratios of one run mean anything.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
sites=loopback
case ${1:-} in
  --netns) sites=netns; shift ;;
  --both) sites="loopback netns"; shift ;;
  -*) echo "usage: $0 [--netns | --both] [BUILD_DIR]" >&2; exit 2 ;;
esac
build=${1:-build}
# Alternating cloud rounds per site (below): RSOI_CLOUD_ROUNDS (default 5).
rounds=${RSOI_CLOUD_ROUNDS:-5}
bench="$build/tests/bench/rsoi_dds_bench"
[ -x "$bench" ] || { echo "build rsoi_dds_bench first (cmake --build $build --target rsoi_dds_bench)" >&2; exit 2; }
bench=$(cd "$(dirname "$bench")" && pwd)/rsoi_dds_bench
command -v ddsperf >/dev/null || { echo "ddsperf not found (Debian package cyclonedds-tools)" >&2; exit 2; }
: "${CYCLONEDDS_URI:=file://$here/../support/cyclonedds_loopback.xml}"
export CYCLONEDDS_URI
loopback_uri=$CYCLONEDDS_URI
rsoi_xml=$(cat "$here/../../framework/transport/dds/cyclonedds_rsoi.xml")
tmp=$(mktemp -d)
ns_ping=
ns_pong=
cleanup() {
  if [ -n "$ns_ping" ]; then ip netns del "$ns_ping" 2>/dev/null || true; fi  # takes the veth pair with it
  if [ -n "$ns_pong" ]; then ip netns del "$ns_pong" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 129' HUP INT TERM
cat /proc/loadavg >"$tmp/load_start"

# The two network namespaces and the veth pair between them, and each side's Cyclone configuration
# bound to its end (tests/integration/multiprocess/two_computers_test.cpp, TwoHosts).
make_namespaces() {
  id=$$
  ns_ping=rsoi-bp$id
  if ! ip netns add "$ns_ping" 2>/dev/null; then
    ns_ping=
    echo "cannot create a network namespace (needs CAP_NET_ADMIN: run as root)" >&2
    exit 2
  fi
  ns_pong=rsoi-bq$id
  ip netns add "$ns_pong"
  dev_ping=rsoibp$id
  dev_pong=rsoibq$id
  ip link add "$dev_ping" netns "$ns_ping" type veth peer name "$dev_pong" netns "$ns_pong"
  n=1
  for side in ping pong; do
    eval ns=\$ns_$side dev=\$dev_$side
    ip netns exec "$ns" ip link set lo up
    ip netns exec "$ns" ip addr add "10.214.0.$n/24" dev "$dev"
    ip netns exec "$ns" ip link set "$dev" up
    cat >"$tmp/${side}_veth.xml" <<EOF
<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General><Interfaces><NetworkInterface name="$dev"/></Interfaces><AllowMulticast>true</AllowMulticast></General></Domain></CycloneDDS>
EOF
    n=2
  done
}

# Runs COMMAND on the ping or the pong side under the site's Cyclone configuration followed by EXTRA.
on() {  # SIDE EXTRA COMMAND...
  side=$1
  extra=$2
  shift 2
  if [ "$site" = netns ]; then
    eval ns=\$ns_$side
    ip netns exec "$ns" env CYCLONEDDS_URI="file://$tmp/${side}_veth.xml$extra" "$@"
  else
    env CYCLONEDDS_URI="$loopback_uri$extra" "$@"
  fi
}

# ddsperf ping/pong (waitset at both ends) of SIZE bytes for $ping_secs s (10) on DOMAIN, under PREFIX (RSOI's
# defaults or nothing) + the site's configuration + the side's security configuration SEC
# ("" or a file name with %s for the side): OUT gets the ping's output.
ping_secs=10
ddsperf_pingpong() {  # PREFIX SIZE DOMAIN SEC OUT
  sec_ping= sec_pong=
  if [ -n "$4" ]; then
    sec_ping=,file://$(printf "$4" ping)
    sec_pong=,file://$(printf "$4" pong)
  fi
  # The configuration starts with PREFIX: on ddsperf's command line through env, not a URI list.
  prefix_uri() { if [ -n "$1" ]; then printf '%s,' "$1"; fi; }
  if [ "$site" = netns ]; then
    ip netns exec "$ns_pong" env CYCLONEDDS_URI="$(prefix_uri "$1")file://$tmp/pong_veth.xml$sec_pong" \
      ddsperf -D $((ping_secs + 2)) -i "$3" pong waitset >"$tmp/pong.txt" 2>&1 &
  else
    env CYCLONEDDS_URI="$(prefix_uri "$1")$loopback_uri$sec_pong" ddsperf -D $((ping_secs + 2)) -i "$3" pong waitset \
      >"$tmp/pong.txt" 2>&1 &
  fi
  pong=$!
  sleep 0.5
  if [ "$site" = netns ]; then
    ip netns exec "$ns_ping" env CYCLONEDDS_URI="$(prefix_uri "$1")file://$tmp/ping_veth.xml$sec_ping" \
      ddsperf -D "$ping_secs" -i "$3" ping size "$2" waitset >"$5" 2>&1 || true
  else
    env CYCLONEDDS_URI="$(prefix_uri "$1")$loopback_uri$sec_ping" ddsperf -D "$ping_secs" -i "$3" ping size "$2" waitset \
      >"$5" 2>&1 || true
  fi
  kill $pong 2>/dev/null || true
  wait $pong 2>/dev/null || true
}

# The secured runs: a CA, the identities ping and pong and their permissions, made for the bench's
# two topics by rsoi itself (skipped without the rsoi binary and test plugins).
secured=no
if [ -x "$build/bin/rsoi" ] && [ -d "$build/test_plugins" ]; then
  "$build/bin/rsoi" security init "$here/dds_bench_secure.json" --out "$tmp/security" \
    --plugin-path "$build/test_plugins" >/dev/null
  # ddsperf's copy (made before the bench's edit): the same CA, identities and governance
  # (domain 97), the permissions granting every topic in every partition (ddsperf's topics
  # DDSPerfR*, partition DDSPerf), re-signed.
  cp -r "$tmp/security" "$tmp/security_ddsperf"
  # The cloud bench's two topics are no manifest connection: grant them by editing the
  # permissions and re-signing them, as a deployment would after a hand edit.
  # bench/cloud goes the way of bench/ping (ping -> pong), bench/cloud_latency that of bench/pong.
  for p in ping pong; do
    sed -i -e 's|<topic>bench/ping</topic>|&<topic>bench/cloud</topic>|' \
      -e 's|<topic>bench/pong</topic>|&<topic>bench/cloud_latency</topic>|' "$tmp/security/$p/permissions.xml"
    sed -i -e 's|<topic>[^<]*</topic>|<topic>*</topic>|' -e 's|<partition>[^<]*</partition>|<partition>*</partition>|' \
      "$tmp/security_ddsperf/$p/permissions.xml"
  done
  "$build/bin/rsoi" security sign "$tmp/security" >/dev/null
  "$build/bin/rsoi" security sign "$tmp/security_ddsperf" >/dev/null
  export RSOI_BENCH_SECURITY="$tmp/security"
  # Cyclone's XML security section (research: the element names of ddsi_cfgelems.h), per side.
  d=$tmp/security_ddsperf
  for p in ping pong; do
    cat >"$tmp/ddsperf_security_$p.xml" <<EOF
<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><Security>
<Authentication><Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
<IdentityCertificate>file:$d/$p/cert.pem</IdentityCertificate><IdentityCA>file:$d/identity_ca.cert.pem</IdentityCA><PrivateKey>file:$d/$p/key.pem</PrivateKey></Authentication>
<AccessControl><Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
<PermissionsCA>file:$d/permissions_ca.cert.pem</PermissionsCA><Governance>file:$d/governance.p7s</Governance><Permissions>file:$d/$p/permissions.p7s</Permissions></AccessControl>
<Cryptographic><Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto"/></Cryptographic>
</Security></Domain></CycloneDDS>
EOF
  done
  secured=yes
fi

# A Wrench in XCDR2: header (int64 stamp, empty string = 4 + 1 + 3 pad, uint64 seq, uint64
# writer_seq) + 6 doubles = 80 bytes of payload; ddsperf's KS topic of "size 80" carries the same.
small=80
cloud=3500000   # 100 000 points x 35 bytes (xyz, normals, rgb, row, col)
stereo=5898240  # two 1280 x 768 rgb8 images
# The namespaces first, so that --both without root fails before it measures anything.
case $sites in *netns*) make_namespaces ;; esac
for site in $sites; do
  mkdir -p "$tmp/$site"
  out=$tmp/$site
  peer_prefix=
  filter=.
  if [ "$site" = netns ]; then
    peer_prefix="ip netns exec $ns_pong env CYCLONEDDS_URI=file://$tmp/pong_veth.xml"
    filter='^Dds(WrenchRoundTrip|CloudOneWay)'  # no ROS 2 peer, intra-process or stereo pair here
  fi
  ddsperf_pingpong "$rsoi_xml" $small 98 "" "$out/ping_small.txt"
  ddsperf_pingpong "$rsoi_xml" $cloud 98 "" "$out/ping_cloud.txt"
  if [ $secured = yes ]; then
    ddsperf_pingpong "$rsoi_xml" $small 97 "$tmp/ddsperf_security_%s.xml" "$out/ping_small_secured.txt"
    ddsperf_pingpong "$rsoi_xml" $cloud 97 "$tmp/ddsperf_security_%s.xml" "$out/ping_cloud_secured.txt"
  fi
  if [ "$site" = loopback ]; then
    ddsperf_pingpong "$rsoi_xml" $stereo 98 "" "$out/ping_stereo.txt"
    ddsperf_pingpong "" $cloud 98 "" "$out/ping_cloud_plain.txt"
  fi
  # Cyclone's log lines (e.g. the handshake's) go to bench.log, shown when the bench fails.
  if ! on ping "" env RSOI_BENCH_PEER_PREFIX="$peer_prefix" "$bench" --benchmark_filter="$filter" \
    --benchmark_format=json --benchmark_out="$out/ours.json" --benchmark_out_format=json >"$out/bench.log" 2>&1; then
    cat "$out/bench.log" >&2
    echo "$0: rsoi_dds_bench failed ($site)" >&2
    exit 1
  fi
  # The cloud once more, in rounds that alternate ddsperf (4 s) and the bench's two cloud one ways
  # (200 clouds each): the load of a shared machine moves within a minute, so the ratio of each
  # round (neighbours in time) is the figure, and the median over the rounds the one to quote.
  ping_secs=4
  i=1
  while [ $i -le "$rounds" ]; do
    ddsperf_pingpong "$rsoi_xml" $cloud 98 "" "$out/round_$i.txt"
    on ping "" env RSOI_BENCH_PEER_PREFIX="$peer_prefix" "$bench" --benchmark_filter='^DdsCloudOneWay/100000/' \
      --benchmark_format=json --benchmark_out="$out/round_$i.json" --benchmark_out_format=json >"$out/round.log" 2>&1 ||
      { cat "$out/round.log" >&2; exit 1; }
    i=$((i + 1))
  done
  ping_secs=10
done
cat /proc/loadavg >"$tmp/load_end"

python3 - "$tmp" $sites <<'PY'
import json, os, re, sys
tmp, sites = sys.argv[1], sys.argv[2:]
def ddsperf(site, name):
    path = f"{tmp}/{site}/{name}"
    if not os.path.exists(path):
        return None
    text = open(path).read()
    lines = [l for l in text.splitlines() if " size " in l and "50%" in l]
    if not lines:
        sys.exit(f"ddsperf printed no ping statistics ({site}/{name}):\n" + text)
    # ddsperf prints one-second windows; after the first (warm-up) each window's p50 and p99 are
    # combined as the count-weighted median over the windows, and the worst window's p99 is kept.
    # Its figures are already half the round trip: the ping records (now - the ping's source
    # timestamp, which the pong writes back) / 2 (ddsperf.c, process_pong -> update_roundtrip).
    # Returned as printed: one-way estimates (us).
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

def ours(site):
    return {b["name"]: b for b in json.load(open(f"{tmp}/{site}/ours.json"))["benchmarks"] if "p50_us" in b}

def ratio(a, b):
    return f"{a[0] / b[0]:5.2f} {a[1] / b[1]:5.2f}"

print("load average (1, 5, 15 min) at the start:", " ".join(open(f"{tmp}/load_start").read().split()[:3]),
      " at the end:", " ".join(open(f"{tmp}/load_end").read().split()[:3]))
summary = {}  # site -> {row: (p50, p99)}
for site in sites:
    o = ours(site)
    got = lambda name: (o[name]["p50_us"], o[name]["p99_us"]) if name in o else None
    rows = summary.setdefault(site, {})
    print()
    print("== " + ("loopback" if site == "loopback" else
                   "across two network namespaces (veth, MTU 1500, Cyclone bound to it, multicast discovery)") + " ==")
    print(f"small samples (80 bytes), round trip (us)              p50       p99   / ddsperf p50   p99")
    # ddsperf's round trip: twice what it prints
    twice = lambda d: (2 * d[0], 2 * d[1], d[2], 2 * d[3]) if d else None
    plain = twice(ddsperf(site, "ping_small.txt"))
    sec = twice(ddsperf(site, "ping_small_secured.txt"))
    print(f"  ddsperf ping/pong (waitset), {plain[2]:6d} round trips {plain[0]:9.2f} {plain[1]:9.2f}"
          f"   (worst one-second window's p99 {plain[3]:.1f})")
    rows["ddsperf small"] = plain[:2]
    if sec:
        print(f"  ddsperf secured, {sec[2]:6d} round trips             {sec[0]:9.2f} {sec[1]:9.2f}"
              f"   (worst one-second window's p99 {sec[3]:.1f})")
        print(f"  ddsperf secured / plain                              {ratio(sec, plain)}")
        rows["ddsperf small secured"] = sec[:2]
    if "IntraWrenchRoundTrip/iterations:1000000" in o:
        intra = o["IntraWrenchRoundTrip/iterations:1000000"]
        print(f"  rsoi intra-process channels                         {intra['p50_us']:9.3f} {intra['p99_us']:9.3f}")
    for h in ("inline", "thread"):
        dds = got(f"DdsWrenchRoundTrip/{h}/iterations:20000/manual_time")
        if dds:
            rows[f"rsoi small {h}"] = dds
            print(f"  [{h}] rsoi DDS ports (Wrench), on arrival        {dds[0]:9.2f} {dds[1]:9.2f}      {ratio(dds, plain)}")
        ros = got(f"Ros2PoseRoundTrip/{h}/iterations:20000/manual_time")
        if ros:
            print(f"  [{h}] rsoi ROS 2 (Pose) to the simulated dVRK     {ros[0]:9.2f} {ros[1]:9.2f}      {ratio(ros, plain)}")
    th = got("DdsWrenchRoundTrip/thread/iterations:20000/manual_time")
    s = got("DdsWrenchRoundTrip/secured/iterations:20000/manual_time")
    if s:
        rows["rsoi small secured"] = s
        print(f"  [secured] rsoi DDS ports, DDS Security             {s[0]:9.2f} {s[1]:9.2f}      "
              f"{ratio(s, sec) if sec else ''}   (to ddsperf secured)")
        if th:
            print(f"  rsoi security overhead, secured / thread             {ratio(s, th)}")
    print(f"large samples, one way (ms)                            p50       p99   / ddsperf p50   p99")
    for label, key, file, name in (
            ("100 000-point cloud, 3.5 MB", "cloud", "ping_cloud", "DdsCloudOneWay/100000/0/iterations:200/manual_time"),
            ("1280x768 rgb8 stereo pair, 5.9 MB", "stereo", "ping_stereo", "DdsStereoOneWay/iterations:200/manual_time")):
        d = ddsperf(site, file + ".txt")
        if not d:
            continue
        d = (d[0] / 1e3, d[1] / 1e3, d[2])
        ds = ddsperf(site, file + "_secured.txt")
        print(f"  {label}")
        print(f"    ddsperf one way (its round trip / 2), {d[2]:4d} trips {d[0]:9.2f} {d[1]:9.2f}")
        rows[f"ddsperf {key}"] = d[:2]
        if ds:
            ds = (ds[0] / 1e3, ds[1] / 1e3, ds[2])
            rows[f"ddsperf {key} secured"] = ds[:2]
            print(f"    ddsperf secured, {ds[2]:4d} round trips                {ds[0]:9.2f} {ds[1]:9.2f}")
            print(f"    ddsperf secured / plain                            {ratio(ds, d)}")
        b = got(name)
        if b:
            b = (b[0] / 1e3, b[1] / 1e3)
            rows[f"rsoi {key} thread"] = b
            print(f"    rsoi DDS ports (publisher thread)                {b[0]:9.2f} {b[1]:9.2f}      {ratio(b, d)}")
        if key != "cloud":
            continue
        b = got(name.replace("/100000/0/", "/100000/1/"))
        if b:
            b = (b[0] / 1e3, b[1] / 1e3)
            rows["rsoi cloud inline"] = b
            print(f"    rsoi DDS ports (written inline)                  {b[0]:9.2f} {b[1]:9.2f}      {ratio(b, d)}")
        s = got("DdsCloudOneWaySecured/100000/iterations:200/manual_time")
        if s:
            s = (s[0] / 1e3, s[1] / 1e3)
            rows["rsoi cloud secured"] = s
            print(f"    rsoi DDS ports, DDS Security                     {s[0]:9.2f} {s[1]:9.2f}      "
                  f"{ratio(s, ds) if ds else ''}   (to ddsperf secured)")
            if "rsoi cloud thread" in rows:
                print(f"    rsoi security overhead, secured / thread           {ratio(s, rows['rsoi cloud thread'])}")
    d = ddsperf(site, "ping_cloud_plain.txt")
    if d:
        print(f"  3.5 MB, ddsperf under Cyclone's defaults (CYCLONEDDS_URI only): {d[0] / 1e3:.2f} / {d[1] / 1e3:.2f} ms one way ({d[2]} round trips)")
    b, s = got("DdsCloudOneWay/8000/0/iterations:200/manual_time"), got("DdsCloudOneWaySecured/8000/iterations:200/manual_time")
    if b:
        print(f"  8 000-point cloud (280 kB), rsoi one way: {b[0] / 1e3:.2f} / {b[1] / 1e3:.2f} ms" +
              (f", secured {s[0] / 1e3:.2f} / {s[1] / 1e3:.2f} ms" if s else ""))
    # The alternating rounds: each round's ddsperf half round trip and our two one ways, p50.
    per = []
    i = 1
    while os.path.exists(f"{tmp}/{site}/round_{i}.json"):
        d = ddsperf(site, f"round_{i}.txt")
        r = {b["name"]: b["p50_us"] for b in json.load(open(f"{tmp}/{site}/round_{i}.json"))["benchmarks"]
             if "p50_us" in b}
        th = r.get("DdsCloudOneWay/100000/0/iterations:200/manual_time")
        il = r.get("DdsCloudOneWay/100000/1/iterations:200/manual_time")
        if d and th and il:
            per.append((d[0] / 1e3, th / 1e3, il / 1e3))
        i += 1
    if per:
        print(f"  100 000-point cloud in {len(per)} alternating rounds, p50 (ms): ddsperf one way (round trip / 2),"
              f" rsoi publisher thread, rsoi inline, and their ratios")
        for n, (d, th, il) in enumerate(per, 1):
            print(f"    round {n}: {d:6.2f} {th:6.2f} {il:6.2f}    {th / d:5.2f} {il / d:5.2f}")
        med = lambda xs: sorted(xs)[len(xs) // 2]
        print(f"    median of the rounds' ratios: publisher thread {med([t / d for d, t, _ in per]):.2f},"
              f" inline {med([i / d for d, _, i in per]):.2f}")
if len(sites) == 2:
    print()
    print("== across the namespaces / on loopback, p50 p99 (the same run) ==")
    a, b = summary["netns"], summary["loopback"]
    for k in a:
        if k in b:
            print(f"  {k:28s} {ratio(a[k], b[k])}")
PY
