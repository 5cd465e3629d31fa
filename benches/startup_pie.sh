#!/bin/sh
# Start-up at 1024 agents with the binary linked as it ships (PIE) and linked
# position-dependent (FORMATION_NO_PIE=1, launcher/command/build.rs), RUNS times each,
# alternating, in one sitting (BENCHMARKS "Start-up"). Builds both (a relink each),
# then rebuilds the shipped one.
#   sh benches/startup_pie.sh [RUNS]
set -e
runs=${1:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cargo build --release -q
cp target/release/formation "$dir/pie"
FORMATION_NO_PIE=1 cargo build --release -q
cp target/release/formation "$dir/no-pie"
cargo build --release -q
date
for b in pie no-pie; do
    printf '%s: ' "$b"
    readelf -h "$dir/$b" | grep 'Type:' | sed 's/ *Type: *//'
    /usr/bin/time -f "  --version: %e s, %R minor page faults" "$dir/$b" --version > /dev/null
done
i=0
while [ "$i" -lt "$runs" ]; do
    for b in pie no-pie; do
        printf '%s load %s: ' "$b" "$(cut -d' ' -f1 /proc/loadavg)"
        "$dir/$b" bench throughput --agents 1024 --steps 100 2>&1 | grep 'start-up'
    done
    i=$((i + 1))
done
