#!/bin/sh
# Reproduces BENCHMARKS.md "What a subscriber costs at start-up": one binary against
# another on the same generated 1024-vehicle binary tree (deterministic launch),
# alternately in one sitting: startup_s of launch.json, the wall time, the largest
# process's maximum RSS (the monitor's), minor page faults and CPU of all the run's
# processes (GNU time on the launcher, which waits for all of them).
#
#   benches/ab_startup_memory.sh OLD_BINARY NEW_BINARY [PAIRS]
#
# Build the old binary from its revision in a worktree of its own (see
# ab_throughput.sh). -> benches/results/ab-startup-memory.txt
# Run it in a private /dev/shm, as BENCHMARKS.md says, or as is.
set -eu
[ $# -ge 2 ] || { echo "usage: $0 OLD_BINARY NEW_BINARY [PAIRS]" >&2; exit 2; }
old=$1
new=$2
pairs=${3:-2}
cd "$(dirname "$0")/.."
out=benches/results/ab-startup-memory.txt
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$new" generate --shape binary --vehicles 1024 --out "$tmp/tree.toml" > /dev/null
: > "$out"
i=0
while [ "$i" -lt "$pairs" ]; do
    i=$((i + 1))
    for which in old new; do
        if [ "$which" = old ]; then bin=$old; else bin=$new; fi
        load=$(cut -d' ' -f1 /proc/loadavg)
        rm -rf "$tmp/run"
        # Exit 1 (tolerance not met on this generated tree) is not a failure here.
        /usr/bin/time -o "$tmp/time" -f '%e %M %R %U %S' \
            "$bin" launch "$tmp/tree.toml" --out "$tmp/run" > /dev/null 2>&1 || true
        startup=$(grep -o '"startup_s": *[0-9.]*' "$tmp/run/launch.json" | sed 's/.*: *//')
        read -r wall rss faults user sys <<EOF
$(tail -n 1 "$tmp/time")
EOF
        printf '%s pair %d (load %s): startup_s %.3f, wall %s s, max RSS %d MB, minor faults %d k, user %s s, system %s s\n' \
            "$which" "$i" "$load" "$startup" "$wall" $((rss / 1024)) $((faults / 1000)) "$user" "$sys" |
            tee -a "$out"
    done
done
