#!/bin/sh
# Reproduces BENCHMARKS.md's row "1024 agents ready in <= 5 s" (issue 21, item 4): RUNS
# runs (default 5) of `formation bench throughput --agents 1024 --steps 100` in one
# sitting, the load average before each.
#   sh benches/startup_1024.sh [RUNS]
# Writes benches/results/startup-1024/<UTC date and time>.txt: each run's output, then
# the start-ups in one line.
set -eu
runs=${1:-5}
cd "$(dirname "$0")/.."
bin=target/release/formation
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
mkdir -p benches/results/startup-1024
out=benches/results/startup-1024/$(date -u +%Y-%m-%dT%H%M).txt
echo "# $runs runs of: formation bench throughput --agents 1024 --steps 100 (one sitting, $(git describe --always --dirty)); the load average before each" > "$out"
i=1
while [ "$i" -le "$runs" ]; do
    echo "## run $i, $(date -u +%T), load before: $(cat /proc/loadavg)" >> "$out"
    "$bin" bench throughput --agents 1024 --steps 100 >> "$out" 2>&1
    i=$((i + 1))
done
echo "# start-ups (s): $(grep 'start-up (first spawn' "$out" | sed 's/.*: \([0-9.]*\) s/\1/' | tr '\n' ' ')" >> "$out"
tail -1 "$out"
