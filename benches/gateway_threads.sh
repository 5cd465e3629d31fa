#!/bin/sh
# Reproduces BENCHMARKS.md "Across hosts", where the time of the formation-zenoh row
# goes, thread by thread, beside zenoh-raw: `formation bench latency --quick` under
# `perf sched record -k CLOCK_MONOTONIC` (every context switch of the machine), then
# `perf sched timehist --summary` of the processes of each of the two rows (for
# formation-zenoh: ping, both gateways, pong) over its measured round trips only (the
# bench prints their window on CLOCK_MONOTONIC and the pids), each thread's run time
# and sched-ins divided by the round trips.
#   -> benches/results/gateway-threads.txt, and the bench's own table and rows
#      (benches/results/gateway-threads-latency.txt, .json)
# perf's tracing slows every context switch: the per-thread shares are what to read,
# the absolute figures are above the untraced ones.
#
#   benches/gateway_threads.sh         (root, or kernel.perf_event_paranoid <= -1)
set -eu
cd "$(dirname "$0")/.."
bin=target/release/formation
out=benches/results
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
perf sched record -k CLOCK_MONOTONIC -o "$tmp/sched.data" -- \
    "$bin" bench latency --quick --json "$out/gateway-threads-latency.json" \
    > "$out/gateway-threads-latency.txt" 2> "$tmp/stderr"
{
    echo "# perf sched timehist --summary over the measured round trips of zenoh-raw/blocking and"
    echo "# formation-zenoh/event (bench latency --quick under perf sched record); per round trip,"
    echo "# each thread's run time and sched-ins (the process's main thread is 'formation')"
    grep -E '^(zenoh-raw|formation-zenoh|formation +event)' "$out/gateway-threads-latency.txt"
    grep 'measured round trips on CLOCK_MONOTONIC' "$tmp/stderr" | while read -r line; do
        row=$(echo "$line" | sed 's/^bench latency \([^:]*\):.*/\1/')
        trips=$(echo "$line" | sed 's/.*: \([0-9]*\) measured round trips.*/\1/')
        window=$(echo "$line" | sed 's/.*CLOCK_MONOTONIC \([0-9.]*\)\.\.\([0-9.]*\) s.*/\1,\2/')
        roles=$(echo "$line" | sed 's/.*pids: //')
        pids=$(echo "$roles" | sed 's/[a-z0-9-]* \([0-9]*\)/\1/g; s/ //g')
        perf sched timehist -i "$tmp/sched.data" --summary --pid "$pids" --time "$window" \
            > "$tmp/summary" 2> /dev/null
        echo "## $row: $trips round trips"
        awk -v trips="$trips" -v roles="$roles" '
            BEGIN {
                n = split(roles, part, ", ")
                for (i = 1; i <= n; i++) { split(part[i], kv, " "); role[kv[2]] = kv[1]; order[i] = kv[1] }
            }
            # "  tx-0[17408/17396]  17405  4881  59.365 ..." or "  formation[17393]  17367 ...":
            # comm[tid/pid] (the main thread: comm[pid]), parent, sched-ins, run time (ms).
            $1 ~ /\[[0-9]+(\/[0-9]+)?\]$/ && $3 ~ /^[0-9]+$/ {
                name = $1; sub(/\[.*/, "", name)
                ids = $1; sub(/.*\[/, "", ids); sub(/\]$/, "", ids)
                k = split(ids, id, "/"); pid = (k == 2) ? id[2] : id[1]
                r = role[pid]
                if (r == "") next
                us = $4 * 1000 / trips; ins = $3 / trips
                if (us < 0.05) next
                line[r] = line[r] sprintf("  %-12s %-14s %7.1f us %6.2f sched-ins\n", r, name, us, ins)
                total[r] += us; all += us
            }
            END {
                for (i = 1; i <= n; i++) {
                    printf "%s", line[order[i]]
                    printf "  %-12s %-14s %7.1f us\n", order[i], "(all threads)", total[order[i]]
                }
                printf "  together %.1f us per round trip\n", all
            }' "$tmp/summary"
    done
} > "$out/gateway-threads.txt"
cat "$out/gateway-threads.txt"
