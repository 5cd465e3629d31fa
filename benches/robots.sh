#!/bin/sh
# One sitting of `formation bench robots` (BENCHMARKS "Robots over ROS 2"): 4 and 64
# robots at 100 Hz, each REPEAT times (default 3), with the date and the load first.
# Usage: sh benches/robots.sh [REPEAT] > benches/results/robots/DATE.txt
set -e
repeat=${1:-3}
bin=${FORMATION:-target/release/formation}
date
uptime
for robots in 4 64; do
    i=0
    while [ "$i" -lt "$repeat" ]; do
        "$bin" bench robots --robots "$robots"
        i=$((i + 1))
    done
done
