#!/bin/sh
# Reproduces BENCHMARKS.md "One wake-up for a star": `formation bench tree` of chain,
# binary and star trees of 64 vehicles, 3 s at 100 Hz, `--rt-priority 10`: the
# launch's worst edge p99 age, the floor woken by iceoryx2's events and the floor
# woken by the wake board (both in the same invocation, right after the launch),
# optionally alternating with a binary from before a change.
#
#   benches/wake.sh [RUNS] [BEFORE_BINARY]
#
# RUNS rounds of the three shapes (default 3). With BEFORE_BINARY (built from the
# revision before, in a worktree of its own:
#   git worktree add /tmp/before REV && (cd /tmp/before && cargo build --release)
# ) each run of target/release/formation is paired with one of BEFORE_BINARY, the
# order alternating, and the medians of both are printed.
# Writes benches/results/wake/<UTC date and time>.txt: the load before each run, one
# line per run, then the medians. Run as root (SCHED_FIFO).
set -eu
runs=${1:-3}
before=${2:-}
cd "$(dirname "$0")/.."
new=target/release/formation
[ -x "$new" ] || { echo "build first: cargo build --release" >&2; exit 2; }
[ -z "$before" ] || [ -x "$before" ] || { echo "$before: not an executable" >&2; exit 2; }
mkdir -p benches/results/wake
out=benches/results/wake/$(date -u +%Y-%m-%dT%H%M).txt
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$out"
echo "# $(date -u +%FT%TZ), $(git describe --always --dirty), $(nproc) cores" >> "$out"
echo "# which shape run p99_us events_floor_p99_us board_floor_p99_us misses cpu_us events_floor_cpu_us board_floor_cpu_us vehicle_cpu_us monitor_cpu_us reference_cpu_us load" >> "$out"
one() { # which binary shape run
    load=$(cut -d' ' -f1-3 /proc/loadavg | tr ' ' /)
    "$2" bench tree --shape "$3" --agents 64 --seconds 3 --rt-priority 10 --json "$tmp/r.json" \
        > /dev/null 2> "$tmp/err" || { cat "$tmp/err" >&2; exit 3; }
    python3 - "$tmp/r.json" "$1" "$3" "$4" "$load" >> "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
b = d.get("board_floor") or {}
role = d["cpu_by_role"]
print(sys.argv[2], sys.argv[3], sys.argv[4],
      "%.1f" % (d["worst_edge_p99_ns"] / 1e3), "%.1f" % (d["floor_worst_edge_p99_ns"] / 1e3),
      "%.1f" % ((b.get("worst_edge_p99_ns") or 0) / 1e3), d["deadline_misses"],
      "%.1f" % (d["cpu_per_process_tick_ns"] / 1e3),
      "%.1f" % (d["floor_cpu_per_process_tick_ns"] / 1e3),
      "%.1f" % (b.get("cpu_per_process_tick_ns", 0) / 1e3),
      "%.1f" % (role["vehicle"] / 1e3), "%.1f" % (role["monitor"] / 1e3),
      "%.1f" % (role["reference"] / 1e3), sys.argv[5])
PY
}
i=1
while [ "$i" -le "$runs" ]; do
    for shape in chain binary star; do
        echo "wake: $shape, run $i of $runs ..." >&2
        if [ -n "$before" ] && [ $((i % 2)) -eq 0 ]; then
            one before "$before" "$shape" "$i"; one new "$new" "$shape" "$i"
        elif [ -n "$before" ]; then
            one new "$new" "$shape" "$i"; one before "$before" "$shape" "$i"
        else
            one new "$new" "$shape" "$i"
        fi
    done
    i=$((i + 1))
done
python3 - "$out" >> "$out" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l[0] != "#"]
print("# medians: which shape p99_us events_floor_p99_us board_floor_p99_us misses cpu_us vehicle_cpu_us monitor_cpu_us reference_cpu_us (runs)")
for which in ("before", "new"):
    for shape in ("chain", "binary", "star"):
        r = [x for x in rows if x[0] == which and x[1] == shape]
        if not r:
            continue
        med = lambda k: statistics.median(float(x[k]) for x in r)
        print("#", which, shape, "%.1f" % med(3), "%.1f" % med(4), "%.1f" % med(5),
              "%g" % med(6), "%.1f" % med(7), "%.1f" % med(10), "%.1f" % med(11),
              "%.1f" % med(12), "(%d runs)" % len(r))
PY
cat "$out"
