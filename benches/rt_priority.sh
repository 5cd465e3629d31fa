#!/bin/sh
# Reproduces BENCHMARKS.md "Realtime priority": `formation bench tree` of the same
# tree as an ordinary run and with `--rt-priority 10` (reference and vehicles under
# SCHED_FIFO, and the floor's processes but its monitor), one after the other, for
# the chain, the binary tree and the star of 64 vehicles, then the same with two
# CPU hogs beside the run (`yes > /dev/null`, what a build beside it does to the
# cores), then the three shapes of 256 vehicles on the quiet machine.
#
#   benches/rt_priority.sh [PRIORITY]   (default 10; needs root or CAP_SYS_NICE)
#
# -> benches/results/rt-priority-<shape>-<N>-<other|fifo>[-hogs].json and .txt, and
#    one line per run in benches/results/rt-priority.txt.
# Run it in a private /dev/shm, as BENCHMARKS.md says, or as is.
set -eu
cd "$(dirname "$0")/.."
prio=${1:-10}
bin=target/release/formation
out=benches/results
summary=$out/rt-priority.txt
mkdir -p "$out"
: > "$summary"
hogs=""
stop_hogs() {
    for p in $hogs; do kill "$p" 2>/dev/null || true; done
    for p in $hogs; do wait "$p" 2>/dev/null || true; done
    hogs=""
}
trap stop_hogs EXIT INT TERM

pair() { # shape agents suffix
    for policy in other fifo; do
        if [ "$policy" = fifo ]; then extra="--rt-priority $prio"; else extra=""; fi
        f=$out/rt-priority-$1-$2-$policy$3
        load=$(cut -d' ' -f1 /proc/loadavg)
        # shellcheck disable=SC2086
        "$bin" bench tree --agents "$2" --shape "$1" --seconds 3 $extra --json "$f.json" > "$f.txt"
        python3 - "$f.json" "$1 $2 $policy$3 (load $load)" >> "$summary" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]}: misses {d['deadline_misses']} of {d['edge_steps']}"
      f" ({100 * d['deadline_miss_rate']:.3f} %), worst edge p99 {d['worst_edge_p99_ns'] / 1e3:.1f} us,"
      f" floor {d['floor_worst_edge_p99_ns'] / 1e3:.1f} us, deepest path p99"
      f" {d['deepest_path_p99_ns'] / 1e3:.1f} us, CPU per process-tick"
      f" {d['cpu_per_process_tick_ns'] / 1e3:.1f} us ({d['cpu_ratio_to_floor']:.2f}x the floor)")
EOF
        tail -n 1 "$summary"
    done
}

for shape in chain binary star; do pair "$shape" 64 ""; done
yes > /dev/null & hogs="$hogs $!"
yes > /dev/null & hogs="$hogs $!"
for shape in chain binary star; do pair "$shape" 64 -hogs; done
stop_hogs
for shape in chain binary star; do pair "$shape" 256 ""; done
