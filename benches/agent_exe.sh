#!/bin/sh
# What each of a run's processes loads (BENCHMARKS "Start-up"): `formation` against
# `formation-agent`, the executable of the reference, the vehicles and the monitor:
# size of the code (.text), relative relocations the loader applies, and the CPU and
# page faults of `--version` (perf stat, 50 runs; /usr/bin/time once without perf).
#   sh benches/agent_exe.sh
# Writes benches/results/startup-1024/agent-exe-<UTC date and time>.txt.
set -eu
cd "$(dirname "$0")/.."
dir=target/release
for b in formation formation-agent; do
    [ -x "$dir/$b" ] || { echo "build first: cargo build --release" >&2; exit 2; }
done
mkdir -p benches/results/startup-1024
out=benches/results/startup-1024/agent-exe-$(date -u +%Y-%m-%dT%H%M).txt
{
    echo "# $(date -u +%FT%TZ), $(git describe --always --dirty), load $(cut -d' ' -f1-3 /proc/loadavg)"
    for b in formation formation-agent; do
        text=$(readelf -S -W "$dir/$b" | awk '$2 == ".text" { print $6 }')
        relocs=$(readelf -r -W "$dir/$b" | grep -c R_X86_64_RELATIVE || true)
        printf '%s: .text %d bytes, %s relative relocations\n' "$b" "0x$text" "$relocs"
        if command -v perf > /dev/null; then
            perf stat -r 50 -e task-clock,page-faults "$dir/$b" --version 2>&1 > /dev/null |
                grep -E 'task-clock|page-faults' | sed 's/^ */  --version: /'
        else
            /usr/bin/time -f "  --version: %e s, %R minor page faults" "$dir/$b" --version > /dev/null
        fi
    done
} | tee "$out"
