#!/bin/sh
# Reproduces BENCHMARKS.md: the maths micro-benchmarks (criterion; their time lines
# saved to benches/results/maths.txt), then `formation bench sweep`, which runs
# `bench throughput`, `bench tree` and `bench latency` and writes CSV, SVG,
# summary.txt and sweep.json to benches/results/.
#
#   benches/sweep.sh            fleet sizes 1..1024 (about 10 minutes on 2 cores)
#   benches/sweep.sh --quick    short runs, sizes 1..256 (about a minute)
#
# Extra arguments go to `formation bench sweep` (e.g. --max 64).
set -eu
cd "$(dirname "$0")/.."
cargo build --release
mkdir -p benches/results
cargo bench --bench maths | tee /dev/stderr | awk '
    BEGIN { print "# cargo bench --bench maths: [lower bound, estimate, upper bound] of the time per call" }
    /^[a-z0-9_]+\/[a-z0-9_.-]+/ { name = $1 }
    /time:/ { sub(/.*time: */, ""); print name " time: " $0 }' > benches/results/maths.txt
exec target/release/formation bench sweep --out benches/results "$@"
