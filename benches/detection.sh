#!/bin/sh
# How soon the supervisor detects a killed agent (report.json's detected_after_ms),
# for each role of paper example 3, in one sitting: REPEATS deterministic launches
# per target, each with one `--kill ID@T`; the median and the largest per target.
# (tests/faults_deterministic.rs checks that every kill is detected and survived;
# how soon is measured here, not asserted there.)
#
#   benches/detection.sh [BIN] [REPEATS]   -> benches/results/detection.txt
set -eu
cd "$(dirname "$0")/.."
bin=${1:-target/release/formation}
repeats=${2:-5}
out=benches/results
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
{
    echo "# detected_after_ms per --kill target, $repeats launches each (paper-example-3.toml)"
    echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
    printf '%-14s %10s %10s\n' target median_ms max_ms
    for target in reference@1.5 v1@2.0 v3@0.5 v4@4.99 monitor@3.0; do
        : > "$tmp/ms"
        for _ in $(seq "$repeats"); do
            rm -rf "$tmp/run"
            "$bin" launch scenarios/paper-example-3.toml --out "$tmp/run" --kill "$target" > /dev/null 2>&1
            sed -n 's/.*"detected_after_ms": *\([0-9.e+-]*\).*/\1/p' "$tmp/run/report.json" | head -1 >> "$tmp/ms"
        done
        printf '%-14s %10.3f %10.3f\n' "$target" "$(median < "$tmp/ms")" "$(sort -g "$tmp/ms" | tail -1)"
    done
} | tee "$out/detection.txt"
