#!/bin/sh
# Reproduces BENCHMARKS.md "Realtime CPU per tick (issue 10, before)":
#
# 1. `formation bench tree` of chain, binary and star trees of N vehicles (default 64),
#    3 s at 100 Hz: message age, deadline misses, CPU and wake-ups per process-tick by
#    role against the floor -> benches/results/cpu-<shape>-<N>.txt and .json
# 2. with strace installed: the system calls per tick of one vehicle (the middle one),
#    the monitor, the reference and the launcher: `strace -c -f` attached for 1.5 s in
#    the middle of a 4 s run of each shape, divided by the ticks of that window (the
#    reference's journal writes, one per tick) -> benches/results/cpu-strace-<N>.txt
#    (strace slows the traced processes: the counts are exact, their timing is not).
# 3. with perf installed: `perf record -a` for 1.5 s in the middle of a 4 s chain run,
#    the formation processes' samples by kernel / user, the top symbols, and the
#    inclusive share of a few (call graphs from frame pointers: approximate)
#    -> benches/results/cpu-perf-<N>.txt
#
# Run it in a private /dev/shm:
#   unshare --mount --propagation private -- sh -c \
#     'mount -t tmpfs -o mode=1777 tmpfs /dev/shm && exec benches/rt_cpu.sh [N]'
set -eu
cd "$(dirname "$0")/.."
n=${1:-64}
bin=target/release/formation
out=benches/results
mkdir -p "$out"
for shape in chain binary star; do
    "$bin" bench tree --shape "$shape" --agents "$n" --seconds 3 \
        --json "$out/cpu-$shape-$n.json" > "$out/cpu-$shape-$n.txt"
done
if command -v perf > /dev/null; then
    tmp=$(mktemp -d)
    "$bin" bench tree --shape chain --agents "$n" --seconds 4 > /dev/null 2>&1 &
    sleep 2.3
    perf record -a -g -o "$tmp/perf.data" -- sleep 1.5 > /dev/null 2>&1
    wait
    {
        echo "# perf record -a, 1.5 s in the middle of bench tree --shape chain --agents $n --seconds 4"
        echo "# samples of the formation processes (comm formation), as % of all the machine's samples"
        perf report -i "$tmp/perf.data" --comm formation --no-children --sort dso --stdio -g none 2> /dev/null | grep -v '^#' | grep -v '^$'
        perf report -i "$tmp/perf.data" --comm formation --no-children --sort dso,sym --stdio -g none 2> /dev/null | grep -v '^#' | grep -v '^$' | head -40
        echo "# inclusive (children), selected"
        perf report -i "$tmp/perf.data" --comm formation --children --sort sym --stdio -g none 2> /dev/null |
            grep -E 'JournalWriter::append|Waiter::wait_impl|StatePublisher::publish|__x64_sys_(sendto|epoll_pwait|recvfrom|timerfd_settime|write|clock_nanosleep|futex)$|\] schedule$'
    } > "$out/cpu-perf-$n.txt"
    rm -rf "$tmp"
fi
command -v strace > /dev/null || exit 0
middle=v$((n / 2 + 1))
report=$out/cpu-strace-$n.txt
echo "# system calls per tick (strace -c -f, 1.5 s in the middle of bench tree --agents $n --seconds 4)" > "$report"
for shape in chain binary star; do
    "$bin" bench tree --shape "$shape" --agents "$n" --seconds 4 > /dev/null 2>&1 &
    bench=$!
    sleep 2.3
    # Only this bench's own processes: its launch, and the launch's agents.
    launch=$(pgrep -P "$bench" | head -1)
    tmp=$(mktemp -d)
    for id in "$middle" monitor reference; do
        pid=$(pgrep -P "$launch" -f -- "--id $id " | head -1)
        timeout -s INT 1.5 strace -c -f -p "$pid" -o "$tmp/$id.txt" 2> /dev/null &
    done
    timeout -s INT 1.5 strace -c -f -p "$launch" -o "$tmp/launcher.txt" 2> /dev/null &
    wait
    ticks=$(awk '$NF == "write" { print $4 }' "$tmp/reference.txt")
    for id in "$middle" monitor reference launcher; do
        awk -v shape="$shape" -v id="$id" -v ticks="$ticks" '
            $1 ~ /^[0-9.]+$/ && NF >= 5 && $NF != "total" { line = line sprintf(" %s %.2f", $NF, $4 / ticks) }
            END { printf "%-6s %-9s (%d ticks):%s\n", shape, id, ticks, line }' "$tmp/$id.txt" >> "$report"
    done
    rm -rf "$tmp"
done
cat "$report"
