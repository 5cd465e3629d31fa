#!/bin/sh
# Reproduces BENCHMARKS.md: the maths micro-benchmarks, then the sweep of
# `formation bench throughput`, `formation bench tree` and `formation bench latency`
# into benches/results/ (CSV, SVG, summary.txt, sweep.json).
#
#   benches/sweep.sh            full sweep, fleet sizes 1..1024 (about 20 minutes on 2 cores)
#   benches/sweep.sh --quick    short runs, sizes 1..256 (about a minute)
#
# Extra arguments go to `formation bench sweep` (e.g. --max 64, --out DIR).
set -eu
cd "$(dirname "$0")/.."
cargo build --release
cargo bench --bench maths
exec target/release/formation bench sweep "$@"
