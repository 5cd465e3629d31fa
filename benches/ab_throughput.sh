#!/bin/sh
# Reproduces BENCHMARKS.md "SE(2) throughput across the SE(3) change": one binary
# against another on the same SE(2) trees, alternately in one sitting, so that the
# shared machine's load weighs on both alike.
#
#   benches/ab_throughput.sh OLD_BINARY NEW_BINARY [PAIRS]
#
# Build the old binary from its revision in a worktree of its own, e.g.
#   git worktree add /tmp/old cb1e893 && (cd /tmp/old && cargo build --release)
# and pass /tmp/old/target/release/formation.
#
# For each pair and each tree (binary 64 and 256, 600 steps), `bench throughput` runs
# once with each binary (the order alternating between pairs) -> the deterministic
# vehicle-steps/s of the launch and of `simulate`; printed per run in
# benches/results/ab-throughput.txt, then the median of each and the ratios new/old
# (also in benches/results/ab-throughput-summary.txt).
# Run it in a private /dev/shm, as BENCHMARKS.md says, or as is.
set -eu
[ $# -ge 2 ] || { echo "usage: $0 OLD_BINARY NEW_BINARY [PAIRS]" >&2; exit 2; }
old=$1
new=$2
pairs=${3:-5}
cd "$(dirname "$0")/.."
out=benches/results/ab-throughput.txt
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$out"
echo "load before: $(cat /proc/loadavg)" >> "$out"
run() { # which binary agents pair
    "$2" bench throughput --agents "$3" --json "$tmp/r.json" > /dev/null
    python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[2], sys.argv[3], sys.argv[4], d["vehicle_steps_per_s"], d["simulate_vehicle_steps_per_s"])' \
        "$tmp/r.json" "$1" "$3" "$4" >> "$out"
}
i=1
while [ "$i" -le "$pairs" ]; do
    for n in 64 256; do
        if [ $((i % 2)) -eq 1 ]; then
            run old "$old" "$n" "$i"; run new "$new" "$n" "$i"
        else
            run new "$new" "$n" "$i"; run old "$old" "$n" "$i"
        fi
    done
    i=$((i + 1))
done
echo "load after: $(cat /proc/loadavg)" >> "$out"
python3 - "$out" <<'EOF' | tee benches/results/ab-throughput-summary.txt
import statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if not l.startswith("load")]
print("binary  agents  median launch vehicle-steps/s (old, new, new/old)  median simulate (old, new, new/old)")
for n in sorted({r[1] for r in rows}, key=int):
    med = {}
    for b in ("old", "new"):
        sel = [r for r in rows if r[0] == b and r[1] == n]
        med[b] = (statistics.median(float(r[3]) for r in sel), statistics.median(float(r[4]) for r in sel))
    (lo, so), (ln, sn) = med["old"], med["new"]
    print(f"        {n:>6}  {lo:.4e} {ln:.4e} {ln / lo:.3f}x               {so:.4e} {sn:.4e} {sn / so:.3f}x")
EOF
