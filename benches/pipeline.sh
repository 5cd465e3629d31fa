#!/bin/sh
# Reproduces BENCHMARKS.md "The deterministic pipeline against its floor": a
# 64-vehicle binary tree at 600 and 100,000 steps, `bench throughput --floor` (the
# launch, simulate, and the pipeline's floor on the same tree, without and with the
# journal, each run), optionally alternating with a binary from before a change.
#
#   benches/pipeline.sh [RUNS] [BEFORE_BINARY]
#
# RUNS runs per size (default 5 at 600 steps; at 100,000 steps, RUNS - 2, at least 1).
# With BEFORE_BINARY (built from the revision before, in a worktree of its own:
#   git worktree add /tmp/before REV && (cd /tmp/before && cargo build --release)
# ) each run of target/release/formation is paired with one of BEFORE_BINARY, the
# order alternating, and the medians of both and their ratio are printed.
# Writes benches/results/pipeline/<UTC date and time>.txt: the load before each run,
# one line per run, then the medians.
set -eu
runs=${1:-5}
before=${2:-}
cd "$(dirname "$0")/.."
new=target/release/formation
[ -x "$new" ] || { echo "build first: cargo build --release" >&2; exit 2; }
[ -z "$before" ] || [ -x "$before" ] || { echo "$before: not an executable" >&2; exit 2; }
out=benches/results/pipeline/$(date -u +%Y-%m-%dT%H%M).txt
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$out"
echo "# $(date -u +%FT%TZ), $(git describe --always --dirty), $(nproc) cores" >> "$out"
echo "# which steps run launch/simulate floor/simulate bound launch_wall_s floor_wall_s vehicle_ns_per_tick floor_vehicle_ns_per_tick monitor_ns_per_tick vehicle_faults load journaled_floor/simulate journaled_bound journaled_floor_vehicle_ns_per_tick vehicle_startup_ms vehicle_startup_faults" >> "$out"
one() { # which binary steps run
    load=$(cut -d' ' -f1-3 /proc/loadavg | tr ' ' /)
    "$2" bench throughput --agents 64 --steps "$3" --floor --json "$tmp/r.json" > /dev/null 2> "$tmp/err" \
        || { cat "$tmp/err" >&2; exit 3; }
    python3 - "$tmp/r.json" "$1" "$3" "$4" "$load" >> "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
f = d.get("floor") or {}
v = d["cpu"]["by_role"]["vehicle"]
fv = (f.get("cpu") or {}).get("by_role", {}).get("vehicle", {})
m = d["cpu"]["by_role"]["monitor"]
j = d.get("floor_with_journal") or {}
su = d.get("startup_cpu", {}).get("vehicle", {})
jv = (j.get("cpu") or {}).get("by_role", {}).get("vehicle", {})
print(sys.argv[2], sys.argv[3], sys.argv[4],
      "%.4f" % d["ratio_to_simulate"], "%.4f" % f.get("ratio_to_simulate", 0),
      "%.4f" % f.get("bound_ratio_to_simulate", 0), "%.6f" % d["wall_s"],
      "%.6f" % f.get("wall_s", 0), "%.0f" % v["cpu_per_process_tick_ns"],
      "%.0f" % fv.get("cpu_per_process_tick_ns", 0), "%.0f" % m["cpu_per_process_tick_ns"],
      "%.0f" % v.get("minor_faults_per_process", 0), sys.argv[5],
      "%.4f" % j.get("ratio_to_simulate", 0), "%.4f" % j.get("bound_ratio_to_simulate", 0),
      "%.0f" % jv.get("cpu_per_process_tick_ns", 0),
      "%.3f" % su.get("cpu_per_process_ms", 0), "%.0f" % su.get("minor_faults_per_process", 0))
PY
}
for steps in 600 100000; do
    n=$runs
    [ "$steps" -eq 600 ] || n=$((runs > 3 ? runs - 2 : 1))
    i=1
    while [ "$i" -le "$n" ]; do
        echo "pipeline: $steps steps, run $i of $n ..." >&2
        if [ -n "$before" ] && [ $((i % 2)) -eq 0 ]; then
            one before "$before" "$steps" "$i"; one new "$new" "$steps" "$i"
        elif [ -n "$before" ]; then
            one new "$new" "$steps" "$i"; one before "$before" "$steps" "$i"
        else
            one new "$new" "$steps" "$i"
        fi
        i=$((i + 1))
    done
done
python3 - "$out" >> "$out" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l[0] != "#"]
print("# medians: which steps launch/simulate floor/simulate bound vehicle_ns_per_tick monitor_ns_per_tick journaled_floor/simulate journaled_bound floor_vehicle_ns journaled_floor_vehicle_ns vehicle_startup_ms vehicle_startup_faults")
for which in ("before", "new"):
    for steps in ("600", "100000"):
        r = [x for x in rows if x[0] == which and x[1] == steps]
        if not r:
            continue
        med = lambda k: statistics.median(float(x[k]) for x in r)
        print("#", which, steps, "%.3f" % med(3), "%.3f" % med(4), "%.3f" % med(5),
              "%.0f" % med(8), "%.0f" % med(10), "%.3f" % med(13), "%.3f" % med(14),
              "%.0f" % med(9), "%.0f" % med(15), "%.2f" % med(16), "%.0f" % med(17),
              "(%d runs)" % len(r))
for steps in ("600", "100000"):
    b = [float(x[3]) for x in rows if x[0] == "before" and x[1] == steps]
    n = [float(x[3]) for x in rows if x[0] == "new" and x[1] == steps]
    if b and n:
        print("# %s steps: new/before launch rate %.3f (medians)" % (steps, statistics.median(n) / statistics.median(b)))
PY
cat "$out"
