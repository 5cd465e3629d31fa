#!/bin/sh
# Reproduces BENCHMARKS.md "Start-up at scale": the start-up (first spawn to every
# agent connected) of `formation bench throughput --quick` for binary trees of
# N = 64, 128, 256, 512 and 1024 vehicles, twice each, in one sitting
#   -> benches/results/startup-<N>-<run>.txt and .json, and the load average before
#      each in benches/results/startup-load.txt (the machine is shared).
# Run it in a private /dev/shm, as BENCHMARKS.md says, or as is.
set -eu
cd "$(dirname "$0")/.."
bin=target/release/formation
out=benches/results
mkdir -p "$out"
load=$out/startup-load.txt
: > "$load"
for run in 1 2; do
    for n in 64 128 256 512 1024; do
        echo "before startup-$n-$run: $(cat /proc/loadavg)" >> "$load"
        "$bin" bench throughput --agents "$n" --quick \
            --json "$out/startup-$n-$run.json" > "$out/startup-$n-$run.txt"
    done
done
echo "after: $(cat /proc/loadavg)" >> "$load"
for n in 64 128 256 512 1024; do
    printf '%5d agents:' "$n"
    for run in 1 2; do
        printf ' %s' "$(grep -o 'start-up ([^)]*): [0-9.]* s' "$out/startup-$n-$run.txt" | sed 's/.*: //')"
    done
    echo
done
