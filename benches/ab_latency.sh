#!/bin/sh
# One binary's per-hop latency against another's, alternately in one sitting so that
# the shared machine's load weighs on both alike: PAIRS runs of `bench latency
# --samples N` per binary (the order alternating between pairs); the median p50 and
# p99 of the formation rows (SE(2) and SE(3), busy polling and events) per binary,
# and new/old.
#
#   benches/ab_latency.sh OLD_BINARY NEW_BINARY [PAIRS] [SAMPLES]
#     -> benches/results/ab-latency.txt
set -eu
[ $# -ge 2 ] || { echo "usage: $0 OLD_BINARY NEW_BINARY [PAIRS] [SAMPLES]" >&2; exit 2; }
old=$1
new=$2
pairs=${3:-5}
samples=${4:-10000}
cd "$(dirname "$0")/.."
out=benches/results/ab-latency.txt
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rows="formation/busy formation-se3/busy formation/event formation-se3/event"

run() { # which binary
    "$2" bench latency --samples "$samples" 2> "$tmp/log" > /dev/null
    for row in $rows; do
        line=$(grep "\] $row: p50" "$tmp/log")
        p50=$(echo "$line" | sed 's/.*p50 \([0-9]*\) ns.*/\1/')
        p99=$(echo "$line" | sed 's/.*p99 \([0-9]*\) ns.*/\1/')
        echo "$1 $row $p50 $p99" >> "$tmp/all"
    done
}
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

load=$(cut -d' ' -f1-3 /proc/loadavg)
for i in $(seq "$pairs"); do
    if [ $((i % 2)) -eq 1 ]; then run old "$old"; run new "$new"; else run new "$new"; run old "$old"; fi
done
{
    echo "# bench latency --samples $samples, $pairs runs per binary, alternately; load before: $load"
    echo "# old: $old"
    echo "# new: $new"
    printf '%-22s %12s %12s %9s %12s %12s %9s\n' row old_p50_ns new_p50_ns new/old old_p99_ns new_p99_ns new/old
    for row in $rows; do
        o50=$(awk -v r="$row" '$1 == "old" && $2 == r { print $3 }' "$tmp/all" | median)
        n50=$(awk -v r="$row" '$1 == "new" && $2 == r { print $3 }' "$tmp/all" | median)
        o99=$(awk -v r="$row" '$1 == "old" && $2 == r { print $4 }' "$tmp/all" | median)
        n99=$(awk -v r="$row" '$1 == "new" && $2 == r { print $4 }' "$tmp/all" | median)
        printf '%-22s %12s %12s %9.3f %12s %12s %9.3f\n' "$row" "$o50" "$n50" \
            "$(echo "$n50 $o50" | awk '{ print $1 / $2 }')" "$o99" "$n99" \
            "$(echo "$n99 $o99" | awk '{ print $1 / $2 }')"
    done
} | tee "$out"
