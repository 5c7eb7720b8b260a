#!/bin/sh
# Where a 3.5 MB sample's one way goes, phase by phase, for ddsperf ping/pong and for
# rsoi_dds_bench's DdsCloudOneWay/100000/1 (written inline), traced alike: uprobes on libddsc's
# dds_write / dds_write_ts, dds_take / dds_takecdr and dds_waitset_wait, and the sendmsg /
# recvmsg syscalls, recorded system-wide with `perf record`. Prints, per sample (p50, p10, p90 in
# µs): write to the first sendmsg (serialisation), the datagrams to the last recvmsg, the last
# datagram to the reader's waitset returning, and the read (ddsperf: dds_take; ours: to the echo's
# answer, i.e. takecdr, check, prepared read and the received-value checks); and ddsperf's write
# to write (one round trip) beside what it prints (half of it). Tracing slows both; compare them.
#   tests/bench/dds_trace_phases.sh [BUILD_DIR]     (root: perf probe and tracepoints)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
bench=$(cd "$build/tests/bench" 2>/dev/null && pwd)/rsoi_dds_bench
[ -x "$bench" ] || { echo "build rsoi_dds_bench first (cmake --build $build --target rsoi_dds_bench)" >&2; exit 2; }
command -v perf >/dev/null || { echo "perf not found (Debian package linux-perf)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "ddsperf not found (Debian package cyclonedds-tools)" >&2; exit 2; }
lib=$(ldd "$bench" | awk '/libddsc\.so/ {print $3; exit}')
lib=$(readlink -f "$lib")
[ -n "$lib" ] || { echo "rsoi_dds_bench is not linked with libddsc" >&2; exit 2; }
tmp=$(mktemp -d)
group=rsoitrace
cleanup() {
  perf probe -q -d "$group:*" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 129' HUP INT TERM
for f in dds_write dds_write_ts dds_take dds_takecdr dds_waitset_wait; do
  perf probe -q -x "$lib" -a "$group:$f=$f" || { echo "cannot add a uprobe on $f in $lib (root?)" >&2; exit 2; }
  perf probe -q -x "$lib" -a "$group:${f}_ret=$f%return"  # named ${f}_ret__return
done
events="-e $group:* -e syscalls:sys_enter_sendmsg -e syscalls:sys_exit_recvmsg"
loopback="file://$here/../support/cyclonedds_loopback.xml"
config="$(tr -d '\n' <"$here/../../framework/transport/dds/cyclonedds_rsoi.xml"),$loopback"
cat /proc/loadavg >"$tmp/load"

env CYCLONEDDS_URI="$config" ddsperf -D 6 -i 98 pong waitset >/dev/null 2>&1 &
pong=$!
sleep 0.5
# shellcheck disable=SC2086
perf record -q $events -a -o "$tmp/ddsperf.data" -- \
  env CYCLONEDDS_URI="$config" ddsperf -D 3 -i 98 ping size 3500000 waitset >"$tmp/ping.txt" 2>&1
kill $pong 2>/dev/null || true
wait $pong 2>/dev/null || true
# shellcheck disable=SC2086
CYCLONEDDS_URI=$loopback perf record -q $events -a -o "$tmp/rsoi.data" -- \
  "$bench" --benchmark_filter='DdsCloudOneWay/100000/1' >"$tmp/bench.txt" 2>&1
for w in ddsperf rsoi; do
  perf script -i "$tmp/$w.data" -F comm,pid,tid,time,event --ns >"$tmp/$w.txt" 2>/dev/null
done

python3 - "$tmp" <<'PY'
import re, statistics, sys
tmp = sys.argv[1]
def load(name):
    ev = []
    for line in open(f"{tmp}/{name}.txt"):
        m = re.match(r"\s*(\S+)\s+(\d+)/(\d+)\s+([\d.]+):\s+\S+:(\S+):", line)
        if m:
            ev.append((float(m.group(4)), m.group(1), int(m.group(2)), int(m.group(3)), m.group(5)))
    return ev
def phases(ev, write, done):
    # The writer: the process whose writing thread sends the most datagrams; the reader: the other.
    sends = {}
    for e in ev:
        if e[4] == "sys_enter_sendmsg":
            sends[e[2]] = sends.get(e[2], 0) + 1
    writer = max(sends, key=sends.get)
    starts = [i for i, e in enumerate(ev) if e[2] == writer and e[4] == write]
    out = []
    for i0 in starts:
        t0, tid = ev[i0][0], ev[i0][3]
        first = last = woken = end = None
        received = 0
        for e in ev[i0 + 1:]:
            if e[0] - t0 > 0.05:
                break
            if e[3] == tid and e[4] == "sys_enter_sendmsg" and first is None:
                first = e[0]
            if e[2] != writer and e[1] == "recvUC" and e[4] == "sys_exit_recvmsg" and received < 57:
                received += 1
                last = e[0]
            if e[2] != writer and e[4] == "dds_waitset_wait_ret__return" and received >= 57 and woken is None:
                woken = e[0]
            if e[2] != writer and e[4] == done and woken is not None:
                end = e[0]
                break
        if None not in (first, last, woken, end):
            out.append(((first - t0) * 1e6, (last - first) * 1e6, (woken - last) * 1e6, (end - woken) * 1e6,
                        (end - t0) * 1e6))
    return out
rows = {"ddsperf": phases(load("ddsperf"), "dds_write_ts", "dds_take_ret__return"),
        "rsoi": phases(load("rsoi"), "dds_write", "dds_write")}
print("load average at the start:", " ".join(open(f"{tmp}/load").read().split()[:3]))
names = ["write -> first sendmsg", "datagrams -> last recvmsg", "last recvmsg -> reader awake",
         "the read", "one way"]
print(f"{'per 3.5 MB sample, traced (us)':32s} {'ddsperf p50 (p10-p90)':>24s} {'rsoi p50 (p10-p90)':>24s}")
def q(c, f):
    s = sorted(c)
    return s[int(f * (len(s) - 1))]
cols = {k: list(zip(*v)) for k, v in rows.items() if v}
for n, name in enumerate(names):
    cells = []
    for k in ("ddsperf", "rsoi"):
        c = cols.get(k)
        cells.append(f"{statistics.median(c[n]):7.0f} ({q(c[n], .1):5.0f}-{q(c[n], .9):5.0f})" if c else "-")
    print(f"  {name:30s} {cells[0]:>24s} {cells[1]:>24s}")
print(f"  samples: ddsperf {len(rows['ddsperf'])}, rsoi {len(rows['rsoi'])}")
ev = load("ddsperf")
ts = [e[0] for e in ev if e[1] == "ping" and e[4] == "dds_write_ts"]
rt = statistics.median([(b - a) * 1e6 for a, b in zip(ts, ts[1:])]) if len(ts) > 2 else float("nan")
printed = [float(m.group(1)) for m in re.finditer(r" 50% ([0-9.]+)us", open(f"{tmp}/ping.txt").read())]
print(f"ddsperf: write to write (one round trip) p50 {rt:.0f} us; it prints p50 "
      + ", ".join(f"{p:.0f}" for p in printed) + " us (half the round trip)")
PY
