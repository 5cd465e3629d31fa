#!/bin/sh
# Reproduces BENCHMARKS.md "Across hosts": every host on this machine, one launcher
# per host, joined over loopback Zenoh.
#
# 1. `formation bench latency` (20,000 round trips per row), three runs: the
#    formation-zenoh row beside zenoh-raw, gateway-floor and the local rows of the
#    same run
#    -> benches/results/latency-hosts-{1,2,3}.txt and .json
# 2. `formation bench throughput --agents 64 --hosts 2 --repeat 5`: the binary tree of
#    64 split over two hosts against its single-host launch, five pairs
#    -> benches/results/throughput-hosts-64.txt and .json
# 3. `formation bench tree --agents 32 --hosts 2` (2 x 16 vehicles at 100 Hz), for the
#    binary tree, the chain and the star, each after its single-host launch, 3 s and
#    10 s of scenario time
#    -> benches/results/tree-hosts-{binary,chain,star}-32.txt and .json (3 s),
#       tree-hosts-{binary,chain,star}-32-10s.txt and .json (10 s)
# The load average before and after each goes to benches/results/hosts-load.txt (the
# machine is shared). The thread-by-thread breakdown is benches/gateway_threads.sh.
# `benches/hosts.sh latency` runs step 1 only (its load record: hosts-latency-load.txt).
set -eu
part=${1:-all}
cd "$(dirname "$0")/.."
bin=target/release/formation
out=benches/results
mkdir -p "$out"
load=$out/hosts-load.txt
# step 1 alone keeps its own load record
[ "$part" = latency ] && load=$out/hosts-latency-load.txt
: > "$load"
note() { echo "$1: $(cat /proc/loadavg)" >> "$load"; }
for i in 1 2 3; do
    note "before latency-hosts-$i"
    "$bin" bench latency --json "$out/latency-hosts-$i.json" > "$out/latency-hosts-$i.txt"
done
if [ "$part" = latency ]; then
    note "after"
    cat "$load"
    exit 0
fi
note "before throughput-hosts-64"
"$bin" bench throughput --agents 64 --hosts 2 --repeat 5 \
    --json "$out/throughput-hosts-64.json" > "$out/throughput-hosts-64.txt"
for shape in binary chain star; do
    note "before tree-hosts-$shape-32"
    "$bin" bench tree --shape "$shape" --agents 32 --hosts 2 \
        --json "$out/tree-hosts-$shape-32.json" > "$out/tree-hosts-$shape-32.txt"
done
for shape in binary chain star; do
    note "before tree-hosts-$shape-32-10s"
    "$bin" bench tree --shape "$shape" --agents 32 --hosts 2 --seconds 10 \
        --json "$out/tree-hosts-$shape-32-10s.json" > "$out/tree-hosts-$shape-32-10s.txt"
done
note "after"
cat "$load"
