#!/bin/sh
# Reproduces BENCHMARKS.md "Start-up on cold memory": the start-up of 1024 agents
# (`bench throughput --agents 1024 --quick`, startup_s) when the guest's free memory
# has not been touched since the hypervisor last took it back, against the floor of
# the same sitting: the time to first-touch 1 GiB of anonymous memory (dd's buffer),
# cold and then warm.
#
#   benches/startup_cold.sh [FORMATION_BINARY ...]   (default target/release/formation)
#
# Root only, and not gentle on a shared machine: to make the free memory cold it drops
# the page cache and then reads every file over 1 MB on the root file system back
# into it (what a build does to this machine), once before each measurement.
#   -> benches/results/startup-cold.txt
set -eu
cd "$(dirname "$0")/.."
[ "$(id -u)" = 0 ] || { echo "startup_cold.sh: needs root (drop_caches)" >&2; exit 2; }
[ $# -gt 0 ] || set -- target/release/formation
out=benches/results/startup-cold.txt
mkdir -p benches/results
: > "$out"
say() { echo "$*" | tee -a "$out"; }

cold() {
    sync
    echo 3 > /proc/sys/vm/drop_caches
    find / -xdev -type f -size +1M -not -path '/proc/*' -print0 2>/dev/null |
        xargs -0 cat > /dev/null 2>&1 || true
    say "  made cold: $(free -m | awk '/^Mem:/ {print $4 " MB free, " $6 " MB cache"}'), load $(cut -d' ' -f1-3 /proc/loadavg)"
}

touch_1g() {
    s=$(date +%s.%N)
    dd if=/dev/zero of=/dev/null bs=1024M count=1 status=none
    e=$(date +%s.%N)
    echo "$e - $s" | bc
}

for bin in "$@"; do
    say "$bin:"
    cold
    "$bin" bench throughput --agents 1024 --quick > /tmp/startup-cold.$$ 2>&1
    say "  1024 agents, cold: $(grep -o 'start-up ([^)]*): [0-9.]* s' /tmp/startup-cold.$$ | sed 's/.*: //')"
    "$bin" bench throughput --agents 1024 --quick > /tmp/startup-cold.$$ 2>&1
    say "  1024 agents, again (warm): $(grep -o 'start-up ([^)]*): [0-9.]* s' /tmp/startup-cold.$$ | sed 's/.*: //')"
    rm -f /tmp/startup-cold.$$
done
say "floor:"
cold
say "  first touch of 1 GiB, cold: $(touch_1g) s"
say "  first touch of 1 GiB, again: $(touch_1g) s"
say "  first touch of 1 GiB, again: $(touch_1g) s"
