#!/usr/bin/env bash
# Vehicles with bodies, in one sitting: the cost of a body per vehicle-step in
# simulate and in a deterministic launch against ideal bodies (`formation bench
# plant`, which also measures the noise and record floors; at 2,000 steps, then at
# 20,000), then `formation study` throughput (1,000 runs of Example 1; 1,000 runs of
# the Remark 4 scenario with measurement noise). The load of the machine is printed
# first.
#
#   benches/bodies.sh [FORMATION]
set -euo pipefail
bin=${1:-target/release/formation}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(git rev-parse --short HEAD), load: $(cut -d' ' -f1-3 /proc/loadavg)"
"$bin" bench plant
echo
# A launch of 2,000 steps runs its loop in 50-60 ms, where the start of 66 processes
# on 2 cores moves the time by more than a body costs: the same at 20,000 steps.
echo "# formation bench plant --steps 20000 --repeat 3"
"$bin" bench plant --steps 20000 --repeat 3
echo
echo "# formation study scenarios/paper-example-1.toml --seeds 0..1000"
"$bin" study scenarios/paper-example-1.toml --seeds 0..1000 --out "$dir/a" 2>/dev/null | tail -1
echo "# formation study scenarios/remark-4-disturbance.toml --seeds 0..1000 --vary plant.pose_noise.x=0.001"
"$bin" study scenarios/remark-4-disturbance.toml --seeds 0..1000 --vary plant.pose_noise.x=0.001 --out "$dir/b" 2>/dev/null | tail -1
