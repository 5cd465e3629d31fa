#!/bin/sh
# Reproduces BENCHMARKS.md "The start, the last line, the first samples and the
# journal's time": where the CPU of a deterministic launch's run goes, by role and by
# thread, and how much of the two cores stays idle. A scheduler trace (`perf record
# -a -k mono -e sched:sched_switch`) of RUNS launches (default 3) of the 64-vehicle
# binary tree over STEPS steps (default 600); each thread's run time is summed inside
# the run's window, from the monitor's start to its loop's end (`cpu/monitor.json`'s
# `start_at_ns` and `loop_end_at_ns`, on perf's clock by `-k mono`), and split for a
# vehicle into its loop and after it (its own `loop_end_at_ns`).
#
#   benches/pipeline_sched.sh [STEPS] [RUNS] [BINARY [LABEL]]
#
# BINARY: the `formation` to launch (default target/release/formation), LABEL what
# the file name says it is (default: this checkout's `git describe`). Needs perf
# (linux-perf) and root. Writes benches/results/pipeline/sched-<STEPS>-<LABEL>-<UTC
# date and time>.txt: per run, each role's CPU in the window as a share of the cores.
set -eu
steps=${1:-600}
runs=${2:-3}
cd "$(dirname "$0")/.."
bin=${3:-$PWD/target/release/formation}
label=${4:-$(git describe --always --dirty)}
[ -x "$bin" ] || { echo "$bin: not an executable (build first: cargo build --release)" >&2; exit 2; }
command -v perf > /dev/null || { echo "perf is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sh benches/pipeline_tree.sh "$bin" "$steps" "$tmp/tree.toml"
mkdir -p benches/results/pipeline
out=benches/results/pipeline/sched-$steps-$label-$(date -u +%Y-%m-%dT%H%M).txt
echo "# $(date -u +%FT%TZ), $label ($bin), $(nproc) cores" > "$out"
i=0
while [ "$i" -lt "$runs" ]; do
    i=$((i + 1))
    load=$(cut -d' ' -f1-3 /proc/loadavg)
    perf record -q -a -k mono -e sched:sched_switch -o "$tmp/sched.data" -- \
        "$bin" launch "$tmp/tree.toml" --mode deterministic --out "$tmp/out$i" > /dev/null 2>&1
    perf script -i "$tmp/sched.data" -F pid,tid,cpu,time,trace --ns > "$tmp/switches$i.txt" 2> /dev/null
    rm -f "$tmp/sched.data"
    python3 - "$tmp/out$i" "$tmp/switches$i.txt" "$i" "$load" "$(nproc)" >> "$out" <<'PY'
import collections, glob, json, os, re, sys
run, switches, index, load, cores = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
procs = {}
for f in glob.glob(os.path.join(run, "cpu", "*.json")):
    d = json.load(open(f))
    procs[d["pid"]] = d
monitor = next(d for d in procs.values() if d["role"] == "monitor")
a, b = monitor["start_at_ns"], monitor["loop_end_at_ns"]
line = re.compile(r"\s*(\d+)/(\d+)\s+\[(\d+)\]\s+([\d.]+):.*next_pid=(\d+)")
running, pid_of, busy = {}, {}, collections.Counter()
def account(tid, since, until):
    lo, hi = max(since, a), min(until, b)
    if hi <= lo:
        return
    pid = pid_of.get(tid, tid)
    d = procs.get(pid)
    if tid == 0:
        busy["idle"] += hi - lo
        return
    if d is None:
        busy["other processes"] += hi - lo
        return
    role = d["role"]
    if tid != pid:
        busy[role + ", other threads"] += hi - lo
    elif role == "vehicle":
        end = d.get("loop_end_at_ns") or b
        if lo < end:
            busy["vehicle, in its loop"] += min(hi, end) - lo
        if hi > end:
            busy["vehicle, after its loop"] += hi - max(lo, end)
    else:
        busy[role] += hi - lo
for text in open(switches):
    m = line.match(text)
    if not m:
        continue
    pid, tid, cpu, t, nxt = int(m.group(1)), int(m.group(2)), int(m.group(3)), round(float(m.group(4)) * 1e9), int(m.group(5))
    pid_of[tid] = pid
    if cpu in running:
        account(running[cpu][0], running[cpu][1], t)
    running[cpu] = (nxt, t)
total = cores * (b - a)
print("run %s: window %.2f ms (load before %s), CPU of %d cores in it:" % (index, (b - a) / 1e6, load, cores))
for name, ns in busy.most_common():
    print("  %-28s %7.2f ms  %5.1f %%" % (name, ns / 1e6, 100 * ns / total))
PY
done
cat "$out"
echo "wrote $out" >&2
