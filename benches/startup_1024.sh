#!/bin/sh
# Reproduces BENCHMARKS.md's row "1024 agents ready in <= 5 s" (issue 21, item 4): RUNS
# runs (default 5) of `formation bench throughput --agents 1024 --steps 100` in one
# sitting, the load average before each; with BEFORE (a `formation` binary from before
# a change, or `full` for this one's `formation` alone, without the `formation-agent`
# beside it, so that its agents run as `formation agent`), alternated run for run.
#   sh benches/startup_1024.sh [RUNS] [BEFORE]
# Writes benches/results/startup-1024/<UTC date and time>.txt: each run's output, then
# the start-ups in one line each.
set -eu
runs=${1:-5}
before=${2:-}
cd "$(dirname "$0")/.."
bin=target/release/formation
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ "$before" = full ]; then
    cp "$bin" "$tmp/formation"
    before="$tmp/formation"
fi
mkdir -p benches/results/startup-1024
out=benches/results/startup-1024/$(date -u +%Y-%m-%dT%H%M).txt
echo "# $runs runs of: formation bench throughput --agents 1024 --steps 100 (one sitting, $(git describe --always --dirty)${before:+, alternated with $before}); the load average before each" > "$out"
i=1
while [ "$i" -le "$runs" ]; do
    for b in "$bin" ${before:+"$before"}; do
        echo "## run $i, $b, $(date -u +%T), load before: $(cat /proc/loadavg)" >> "$out"
        "$b" bench throughput --agents 1024 --steps 100 >> "$out" 2>&1
    done
    i=$((i + 1))
done
for b in "$bin" ${before:+"$before"}; do
    echo "# start-ups (s), $b: $(awk -v b="$b" '/^## run/ { on = ($4 == b ",") } on && /start-up \(first spawn/ { sub(/.*: /, ""); sub(/ s$/, ""); printf "%s ", $0 }' "$out")" >> "$out"
done
tail -n "$([ -n "$before" ] && echo 2 || echo 1)" "$out"
