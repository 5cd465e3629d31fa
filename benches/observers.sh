#!/bin/sh
# What the observers' path (issue 12: every sample also offered on observe/<agent>)
# costs a deterministic run, in one sitting:
#  1. `formation bench throughput` of two binaries (before and after the path),
#     alternately REPEATS times each; the median vehicle-steps/s of each and their
#     ratio (no observer attached: the path then only looks at a subscriber count);
#  2. with the second binary, a deterministic launch of the same tree with no
#     observer, with one observer that reads everything it gets (`formation observe`),
#     and with one that never reads (`formation observe --idle`), REPEATS times each,
#     alternately; the median run time of each (report.json `runtime.wall_s`: first
#     step to the last state recorded, without start-up and output writing). The
#     reference starts 1.5 s late in every variant (`--misbehave
#     reference=slow-start@1500`), so that the observer is attached before any
#     state is sent. Wall time on a shared machine varies with its load; the CPU
#     the publishing agents (reference and vehicles) spent in their loops
#     (cpu/<id>.json, loop_end - start, user + system) varies much less.
#  3. the CPU 258 processes (a binary tree of 256 vehicles, each binary in turn,
#     REPEATS times) spent in start-up, summed: cpu/<id>.json `start` (user + system
#     until the common start instant), what one more service and publisher per
#     agent could lengthen.
#
#   benches/observers.sh BEFORE_BIN AFTER_BIN [REPEATS] [STEPS]
#     -> benches/results/observers.txt
set -eu
cd "$(dirname "$0")/.."
before=$1
after=$2
repeats=${3:-7}
steps=${4:-100000}
agents=16
out=benches/results
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
field() { sed -n "s/.*\"$1\": *\([0-9.e+-]*\).*/\1/p" "$2" | head -1; }

for i in $(seq "$repeats"); do
    for b in before after; do
        eval bin=\$$b
        "$bin" bench throughput --agents "$agents" --steps "$steps" --json "$tmp/t.json" > /dev/null
        field vehicle_steps_per_s "$tmp/t.json" >> "$tmp/$b.rate"
    done
done

# The same tree as a scenario file (bench throughput's sizing: tf at 5/6 of the run).
"$after" generate --shape binary --vehicles "$agents" --out "$tmp/tree.toml"
end=$(awk -v s="$steps" 'BEGIN { printf "%.2f", s * 0.01 }')
tf=$(awk -v s="$steps" 'BEGIN { printf "%.2f", s * 0.01 * 5 / 6 }')
sed -i "s/^t_end = .*/t_end = $end/; s/^tf = .*/tf = $tf/" "$tmp/tree.toml"
launch() {
    rm -rf "$tmp/run"
    "$after" launch "$tmp/tree.toml" --out "$tmp/run" \
        --misbehave reference=slow-start@1500 > /dev/null &
    pid=$!
    if [ "$1" != none ]; then
        while [ ! -f "$tmp/run/run.json" ]; do sleep 0.01; done
        flag=""
        [ "$1" = idle ] && flag=--idle
        "$after" observe "$tmp/run" $flag > /dev/null 2>&1 &
        reader=$!
    fi
    wait "$pid"
    [ "$1" != none ] && wait "$reader"
    field wall_s "$tmp/run/report.json" >> "$tmp/launch-$1.s"
    cat "$tmp"/run/cpu/*.json | grep -v '"role":"monitor"' | sed -n \
        's/.*"start":{"user_ns":\([0-9]*\),"system_ns":\([0-9]*\).*"loop_end":{"user_ns":\([0-9]*\),"system_ns":\([0-9]*\).*/\1 \2 \3 \4/p' |
        awk '{ ns += $3 + $4 - $1 - $2 } END { printf "%.4f\n", ns / 1e9 }' >> "$tmp/cpu-$1.s"
}
for i in $(seq "$repeats"); do
    for v in none reading idle; do
        launch "$v"
    done
done

"$after" generate --shape binary --vehicles 256 --out "$tmp/big.toml"
sed -i "s/^t_end = .*/t_end = 0.5/; s/^tf = .*/tf = 0.4/" "$tmp/big.toml"
for i in $(seq "$repeats"); do
    for b in before after; do
        eval bin=\$$b
        rm -rf "$tmp/big"
        # Exit 1: the tolerance at a tf this early is not met, which is not measured here.
        "$bin" launch "$tmp/big.toml" --out "$tmp/big" > /dev/null || [ $? -eq 1 ]
        cat "$tmp"/big/cpu/*.json |
            sed -n 's/.*"start":{"user_ns":\([0-9]*\),"system_ns":\([0-9]*\).*/\1 \2/p' |
            awk '{ ns += $1 + $2 } END { printf "%.4f\n", ns / 1e9 }' >> "$tmp/startup-$b.s"
    done
done

{
    echo "# benches/observers.sh $before $after $repeats $steps ($(date -u +%F), load $(cut -d' ' -f1-3 /proc/loadavg))"
    echo "# 1. bench throughput --agents $agents --steps $steps, median of $repeats, alternately"
    b=$(median < "$tmp/before.rate")
    a=$(median < "$tmp/after.rate")
    echo "before: $b vehicle-steps/s (runs: $(tr '\n' ' ' < "$tmp/before.rate"))"
    echo "after:  $a vehicle-steps/s (runs: $(tr '\n' ' ' < "$tmp/after.rate"))"
    awk -v a="$a" -v b="$b" 'BEGIN { printf "after / before: %.3f\n", a / b }'
    echo "# 2. launch of the same tree (deterministic), runtime.wall_s, median of $repeats, alternately"
    n=$(median < "$tmp/launch-none.s")
    for v in none reading idle; do
        m=$(median < "$tmp/launch-$v.s")
        awk -v v="$v" -v m="$m" -v n="$n" -v runs="$(tr '\n' ' ' < "$tmp/launch-$v.s")" \
            'BEGIN { printf "%-8s %.4f s  (%.3f x none; runs: %s)\n", v, m, m / n, runs }'
    done
    echo "# CPU of the reference and the vehicles in their loops, summed, median of $repeats"
    n=$(median < "$tmp/cpu-none.s")
    for v in none reading idle; do
        m=$(median < "$tmp/cpu-$v.s")
        awk -v v="$v" -v m="$m" -v n="$n" -v runs="$(tr '\n' ' ' < "$tmp/cpu-$v.s")" \
            'BEGIN { printf "%-8s %.4f s  (%.3f x none; runs: %s)\n", v, m, m / n, runs }'
    done
    echo "# 3. start-up CPU of a launch of 256 vehicles (258 processes), summed, median of $repeats"
    b=$(median < "$tmp/startup-before.s")
    a=$(median < "$tmp/startup-after.s")
    echo "before: $b s (runs: $(tr '\n' ' ' < "$tmp/startup-before.s"))"
    echo "after:  $a s (runs: $(tr '\n' ' ' < "$tmp/startup-after.s"))"
    awk -v a="$a" -v b="$b" 'BEGIN { printf "after / before: %.3f\n", a / b }'
} | tee "$out/observers.txt"
