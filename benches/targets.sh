#!/bin/sh
# Measures every row of BENCHMARKS.md "Targets at a glance" in one sitting, on the
# current binary, and writes what the table quotes to one summary:
#
#   benches/targets.sh [--quick] [--out DIR]      (default DIR: benches/results/targets)
#
# -> DIR/<row>.txt (the command's printed output), DIR/<row>.json where the command has
#    --json, DIR/<row>.log (its stderr: progress lines), DIR/load.txt (the time and
#    `cat /proc/loadavg` before each measurement, and how long each took), and
#    DIR/summary.txt (one line per target row, the figures the table quotes, extracted
#    from the files above).
#
# Full mode: about 30 minutes on this 2-core machine (see the durations in load.txt),
# plus the build of `cargo bench --bench maths` if anything needs compiling; run it on
# a quiet machine. --quick: the same steps at their smallest sizes (16-64 vehicles,
# 1-2 s of realtime, 1 pair or repeat, `bench latency --quick`) and no maths (no
# cargo), a few minutes: to check that the script works, not for figures.
#
# Root only. The whole sitting runs in a private /dev/shm: the script re-executes
# itself under `unshare --mount --propagation private` with a fresh tmpfs on /dev/shm
# (as benches/rt_cpu.sh suggests), so that no other iceoryx2 user's files weigh on it
# and nothing of it stays behind in the machine's /dev/shm. Root is also what
# `--rt-priority 10` (SCHED_FIFO) needs.
#
# Order of the sitting (a target row may read several files, several rows one file):
#  1. maths (full mode only): `cargo bench --bench maths` -> maths.txt (time lines,
#     as benches/sweep.sh keeps them), maths-raw.txt. It runs first because cargo
#     may rebuild target/release/formation; then that binary is copied into a
#     temporary folder and every later step runs the copy, so that a rebuild by
#     someone else during the sitting cannot mix two binaries into it.
#  2. `bench latency --json` three times -> latency-{1,2,3}: the per-hop rows
#     (busy, event, SE(3) sample) and the across-hosts row formation-zenoh
#     (as benches/hosts.sh step 1).
#  3. `bench throughput --agents 64 --shape binary --json`, three runs -> throughput-64-{1,2,3}.
#  4. start-up: `bench throughput --agents N --quick --json` for N = 256 and 1024,
#     five runs each, alternately (as benches/startup.sh) -> startup-<N>-<run>.
#  5. a 1024-vehicle run completes: `bench throughput --agents 1024` (600 steps)
#     and `bench tree --shape binary --agents 1024` (3 s at 100 Hz) -> complete-1024-*.
#  6. realtime trees of 64 vehicles (as benches/rt_priority.sh): `bench tree --shape S
#     --agents 64 --seconds 3`, each shape as an ordinary run and with
#     `--rt-priority 10`, then the same beside two CPU hogs (`yes > /dev/null`)
#     -> rt64-<shape>-<other|fifo>[-hogs]; the ordinary runs also give the CPU per
#     process-tick against the floor and the wake-ups per process-tick.
#  7. the same for 256 vehicles, without hogs -> rt256-<shape>-<other|fifo>.
#  8. across hosts (as benches/hosts.sh steps 2-3): `bench throughput --agents 64
#     --hosts 2 --repeat 5` -> hosts-throughput-64; `bench tree --shape S --agents 32
#     --hosts 2` for 3 s and 10 s -> hosts-tree-<shape>-32[-10s].
#  9. observers: benches/observers.sh BEFORE AFTER 7 100000, AFTER the binary,
#     BEFORE the same binary with `--observers 0` added to its `launch`es (no observe
#     services at all): its part 3 (start-up CPU of 258 processes) is then the cost
#     of the observe services with nobody attached, part 2 the cost of an attached
#     reader; part 1 (`bench throughput`, which starts its own launch and cannot pass
#     --observers) compares the binary with itself: the noise of that measure
#     -> observers.txt.
# 10. fault detection: benches/detection.sh BIN 5 -> detection.txt.
# 11. against c44cc6b (when target/baseline/formation-c44cc6b exists, skipped with a
#     message otherwise): benches/ab_throughput.sh OLD NEW 7 and benches/ab_latency.sh
#     OLD NEW 5 10000 -> ab-throughput.txt, ab-throughput-summary.txt, ab-latency.txt.
# Steps 9-11 run the existing scripts unchanged, from a temporary folder that stands
# for the repository root (the scripts `cd` to their folder's parent and write into
# its benches/results/), so the files they write there, and keep citing in
# BENCHMARKS.md and docs/benchmarks-history.md, are not overwritten; their outputs are
# copied into DIR.
# A step that fails is recorded (its exit status in load.txt and DIR/failed.txt, a
# FAILED line at the top of summary.txt) and the sitting goes on.
set -eu
cd "$(dirname "$0")/.."
root=$(pwd)
self=$root/benches/targets.sh

quick=0
out=benches/results/targets
while [ $# -gt 0 ]; do
    case $1 in
        --quick) quick=1 ;;
        --out) [ $# -ge 2 ] || { echo "targets.sh: --out needs a folder" >&2; exit 2; }; out=$2; shift ;;
        *) echo "usage: $0 [--quick] [--out DIR]" >&2; exit 2 ;;
    esac
    shift
done
case $out in /*) ;; *) out=$root/$out ;; esac

[ "$(id -u)" = 0 ] || { echo "targets.sh: needs root (a private /dev/shm, SCHED_FIFO)" >&2; exit 2; }
if [ "${FORMATION_TARGETS_PRIVATE_SHM:-}" != 1 ]; then
    export FORMATION_TARGETS_PRIVATE_SHM=1
    if [ $quick = 1 ]; then set -- --quick; else set --; fi
    # shellcheck disable=SC2016
    exec unshare --mount --propagation private -- sh -c \
        'mount -t tmpfs -o mode=1777 tmpfs /dev/shm && exec "$0" "$@"' "$self" "$@" --out "$out"
fi

mkdir -p "$out"
load=$out/load.txt
summary=$out/summary.txt
failed=$out/failed.txt
: > "$load"
: > "$failed"
rm -f "$summary"
began=$(date +%s)
echo "# benches/targets.sh$( [ $quick = 1 ] && echo ' --quick'), $(date -u +%FT%TZ), $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')$(git -C "$root" diff --quiet HEAD 2>/dev/null || echo ' (work tree differs from HEAD)'), private /dev/shm" >> "$load"

tmp=$(mktemp -d /tmp/formation-targets.XXXXXX)
hogs=""
stop_hogs() {
    for p in $hogs; do kill "$p" 2>/dev/null || true; done
    for p in $hogs; do wait "$p" 2>/dev/null || true; done
    hogs=""
}
trap 'stop_hogs; rm -rf "$tmp"' EXIT
trap 'exit 130' INT TERM

step=0
elapsed() { echo $(($(date +%s) - began)); }
say() { echo "[targets $(elapsed) s] $*"; }

# measure NAME COMMAND...: stdout -> NAME.txt, stderr -> NAME.log, load before it.
measure() {
    name=$1
    shift
    step=$((step + 1))
    echo "$(date -u +%T) before $name: $(cat /proc/loadavg)" >> "$load"
    t0=$(date +%s)
    say "$step. $name"
    if "$@" > "$out/$name.txt" 2> "$out/$name.log"; then rc=0; else rc=$?; fi
    [ -s "$out/$name.log" ] || rm -f "$out/$name.log"
    echo "$(date -u +%T) after $name: exit $rc, $(($(date +%s) - t0)) s" >> "$load"
    if [ $rc != 0 ]; then
        echo "$name: exit $rc (see $name.log)" >> "$failed"
        say "   $name FAILED (exit $rc), see $out/$name.log"
    fi
    return 0
}

src=$root/target/release/formation
# Wait for the binary if a build is replacing it right now.
i=0
while [ ! -x "$src" ] && [ $i -lt 60 ]; do sleep 5; i=$((i + 1)); done
[ -x "$src" ] || { echo "targets.sh: no $src" >&2; exit 2; }

# 1. maths (full mode only)
if [ $quick = 0 ]; then
    echo "$(date -u +%T) before maths: $(cat /proc/loadavg)" >> "$load"
    t0=$(date +%s)
    step=$((step + 1))
    say "$step. maths (cargo bench --bench maths)"
    if (cd "$root" && cargo bench --bench maths) > "$out/maths-raw.txt" 2> "$out/maths.log"; then rc=0; else rc=$?; fi
    awk '
        BEGIN { print "# cargo bench --bench maths: [lower bound, estimate, upper bound] of the time per call" }
        /^[a-z0-9_]+\/[a-z0-9_.-]+/ { name = $1 }
        /time:/ { sub(/.*time: */, ""); print name " time: " $0 }' "$out/maths-raw.txt" > "$out/maths.txt"
    echo "$(date -u +%T) after maths: exit $rc, $(($(date +%s) - t0)) s" >> "$load"
    [ $rc = 0 ] || echo "maths: exit $rc (see maths.log)" >> "$failed"
fi

i=0
while [ ! -x "$src" ] && [ $i -lt 60 ]; do sleep 5; i=$((i + 1)); done
cp "$src" "$tmp/formation"
bin=$tmp/formation
echo "# binary: copy of $src ($(stat -c '%y' "$src"), $(sha256sum "$src" | cut -c1-12)), $("$bin" --version)" >> "$load"

if [ $quick = 1 ]; then
    latency_runs=1; latency_args=--quick
    n64=16; n256=64; n1024=256; startup_runs=1; tput_runs=1; tput_args=--quick
    rt_seconds=1; hosts_n=8; hosts_tput_n=16; hosts_repeat=1; hosts_long=2
    obs_repeats=1; obs_steps=2000; det_repeats=1; ab_pairs=1; abl_pairs=1; abl_samples=2000
else
    latency_runs=3; latency_args=""
    n64=64; n256=256; n1024=1024; startup_runs=5; tput_runs=3; tput_args=""
    rt_seconds=3; hosts_n=32; hosts_tput_n=64; hosts_repeat=5; hosts_long=10
    obs_repeats=7; obs_steps=100000; det_repeats=5; ab_pairs=7; abl_pairs=5; abl_samples=10000
fi

# 2. per-hop latency, and the formation-zenoh row across hosts
for i in $(seq $latency_runs); do
    # shellcheck disable=SC2086
    measure "latency-$i" "$bin" bench latency $latency_args --json "$out/latency-$i.json"
done

# 3. deterministic throughput of 64 vehicles
for i in $(seq $tput_runs); do
    # shellcheck disable=SC2086
    measure "throughput-$n64-$i" "$bin" bench throughput --agents "$n64" --shape binary $tput_args \
        --json "$out/throughput-$n64-$i.json"
done

# 4. start-up of 256 and 1024 agents (benches/startup.sh's command)
for run in $(seq $startup_runs); do
    for n in $n256 $n1024; do
        measure "startup-$n-$run" "$bin" bench throughput --agents "$n" --quick --json "$out/startup-$n-$run.json"
    done
done

# 5. a 1024-vehicle run completes, deterministic and realtime
# shellcheck disable=SC2086
measure "complete-$n1024-deterministic" "$bin" bench throughput --agents "$n1024" $tput_args \
    --json "$out/complete-$n1024-deterministic.json"
measure "complete-$n1024-realtime" "$bin" bench tree --shape binary --agents "$n1024" --seconds "$rt_seconds" \
    --json "$out/complete-$n1024-realtime.json"

# 6. and 7. realtime trees at 100 Hz, ordinary and SCHED_FIFO (benches/rt_priority.sh's runs)
rt_pair() { # shape agents suffix
    measure "rt$2-$1-other$3" "$bin" bench tree --shape "$1" --agents "$2" --seconds "$rt_seconds" \
        --json "$out/rt$2-$1-other$3.json"
    measure "rt$2-$1-fifo$3" "$bin" bench tree --shape "$1" --agents "$2" --seconds "$rt_seconds" \
        --rt-priority 10 --json "$out/rt$2-$1-fifo$3.json"
}
for shape in chain binary star; do rt_pair "$shape" "$n64" ""; done
yes > /dev/null & hogs="$hogs $!"
yes > /dev/null & hogs="$hogs $!"
echo "$(date -u +%T) two CPU hogs started (yes > /dev/null):$hogs" >> "$load"
for shape in chain binary star; do rt_pair "$shape" "$n64" -hogs; done
stop_hogs
echo "$(date -u +%T) hogs stopped" >> "$load"
for shape in chain binary star; do rt_pair "$shape" "$n256" ""; done

# 8. across hosts (benches/hosts.sh steps 2 and 3)
# shellcheck disable=SC2086
measure "hosts-throughput-$hosts_tput_n" "$bin" bench throughput --agents "$hosts_tput_n" --hosts 2 \
    --repeat "$hosts_repeat" $tput_args --json "$out/hosts-throughput-$hosts_tput_n.json"
for shape in binary chain star; do
    measure "hosts-tree-$shape-$hosts_n" "$bin" bench tree --shape "$shape" --agents "$hosts_n" --hosts 2 \
        --seconds "$rt_seconds" --json "$out/hosts-tree-$shape-$hosts_n.json"
done
for shape in binary chain star; do
    measure "hosts-tree-$shape-$hosts_n-${hosts_long}s" "$bin" bench tree --shape "$shape" --agents "$hosts_n" \
        --hosts 2 --seconds "$hosts_long" --json "$out/hosts-tree-$shape-$hosts_n-${hosts_long}s.json"
done

# Steps 9-11: the existing scripts, from a stand-in repository root.
shadow=$tmp/root
mkdir -p "$shadow/benches/results"
ln -s "$root/scenarios" "$shadow/scenarios"
for s in observers detection ab_throughput ab_latency; do
    ln -s "$root/benches/$s.sh" "$shadow/benches/$s.sh"
done
keep() { # script's result file -> DIR
    if [ -f "$shadow/benches/results/$1" ]; then cp "$shadow/benches/results/$1" "$out/$1"; fi
}

# 9. observers
cat > "$tmp/formation-observers-0" <<EOF
#!/bin/sh
# $bin, with --observers 0 added to every launch (no observe services)
if [ "\${1:-}" = launch ]; then exec "$bin" "\$@" --observers 0; fi
exec "$bin" "\$@"
EOF
chmod +x "$tmp/formation-observers-0"
measure observers-run "$shadow/benches/observers.sh" "$tmp/formation-observers-0" "$bin" "$obs_repeats" "$obs_steps"
keep observers.txt
rm -f "$out/observers-run.txt"

# 10. fault detection
measure detection-run "$shadow/benches/detection.sh" "$bin" "$det_repeats"
keep detection.txt
rm -f "$out/detection-run.txt"

# 11. against c44cc6b
old=$root/target/baseline/formation-c44cc6b
if [ -x "$old" ]; then
    measure ab-throughput-run "$shadow/benches/ab_throughput.sh" "$old" "$bin" "$ab_pairs"
    keep ab-throughput.txt
    keep ab-throughput-summary.txt
    rm -f "$out/ab-throughput-run.txt"
    measure ab-latency-run "$shadow/benches/ab_latency.sh" "$old" "$bin" "$abl_pairs" "$abl_samples"
    keep ab-latency.txt
    rm -f "$out/ab-latency-run.txt"
else
    say "skipped: the A/B against c44cc6b ($old not found; build it from c44cc6b in a worktree of its own and copy it there)"
    echo "skipped ab-throughput, ab-latency: no $old" >> "$load"
fi

echo "$(date -u +%T) end: $(cat /proc/loadavg), $(elapsed) s in all" >> "$load"

# The summary: one line per target row of BENCHMARKS.md, from the files above.
python3 - "$out" "$quick" "$n64" "$n256" "$n1024" "$hosts_n" "$hosts_tput_n" "$hosts_long" \
    "$latency_runs" "$tput_runs" "$startup_runs" "$(elapsed)" > "$summary" <<'EOF'
import json, os, re, statistics, sys
out, quick = sys.argv[1], sys.argv[2] == "1"
n64, n256, n1024, hn, htn, hlong, lat_runs, tput_runs, su_runs, secs = sys.argv[3:]
lat_runs, tput_runs, su_runs = int(lat_runs), int(tput_runs), int(su_runs)

def path(name):
    return os.path.join(out, name)

def load(name):
    try:
        with open(path(name)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None

def text(name):
    try:
        with open(path(name)) as f:
            return f.read()
    except OSError:
        return None

def line(row, figures):
    print(f"{row}: {figures}")

def ms(ns):
    return f"{ns / 1e6:.2f} ms"

def pct(rate):
    return f"{100 * rate:.3f} %"

def rng(values, fmt):
    values = sorted(values)
    if not values:
        return "no data"
    if len(values) == 1:
        return fmt(values[0])
    return f"{fmt(values[0])}-{fmt(values[-1])}"

print(f"# benches/targets.sh{' --quick (smallest sizes: not figures for the table)' if quick else ''}: "
      f"one line per row of BENCHMARKS.md 'Targets at a glance'; {secs} s in all; load in load.txt")
failed = text("failed.txt")
if failed:
    for l in failed.splitlines():
        print(f"FAILED {l}")

# maths
m = text("maths.txt")
if m is None:
    for row in ("SE(2) exp, log, Ad < 30 ns", "one law < 150 ns", "closed-form exp >= 10x Matrix3::exp",
                "SE(3) exp, log < 60 ns"):
        line(row, "not measured (--quick: no cargo bench)" if quick else "not measured (maths.txt missing)")
else:
    t = {}
    unit = {"ps": 1e-3, "ns": 1.0, "µs": 1e3, "us": 1e3, "ms": 1e6}
    for l in m.splitlines():
        g = re.match(r"(\S+) time: \[\S+ \S+ (\S+) (\S+)", l)
        if g:
            t[g.group(1)] = float(g.group(2)) * unit.get(g.group(3), 1.0)
    def ns(k):
        return f"{t[k]:.1f} ns" if k in t else "?"
    line("SE(2) exp, log, Ad < 30 ns", f"exp {ns('se2/exp')}, log {ns('se2/log')}, adjoint {ns('se2/adjoint')}")
    zoh = [v for k, v in t.items() if k.startswith("law/") and k.endswith("-zoh")]
    exact = [v for k, v in t.items() if k.startswith("law/") and k.endswith("-exact")]
    line("one law < 150 ns", f"SE(2) zoh {rng(zoh, lambda v: f'{v:.1f}')} ns, exact {rng(exact, lambda v: f'{v:.1f}')} ns")
    if "exp_vs_general/nalgebra_matrix3_exp" in t and "exp_vs_general/se2_closed_form" in t:
        r = t["exp_vs_general/nalgebra_matrix3_exp"] / t["exp_vs_general/se2_closed_form"]
        line("closed-form exp >= 10x Matrix3::exp",
             f"{r:.1f}x ({ns('exp_vs_general/nalgebra_matrix3_exp')} / {ns('exp_vs_general/se2_closed_form')})")
    else:
        line("closed-form exp >= 10x Matrix3::exp", "?")
    line("SE(3) exp, log < 60 ns", f"exp {ns('se3/exp')}, log {ns('se3/log')}")

# per-hop latency
def rows(name):
    d = load(name)
    return {(r["transport"], r["wait"]): r for r in d} if d else None
lat = [r for r in (rows(f"latency-{i}.json") for i in range(1, lat_runs + 1)) if r]
def ratios(a, b, wait_a, wait_b):
    return ", ".join(f"{l[(a, wait_a)]['p50_ns'] / l[(b, wait_b)]['p50_ns']:.2f}x" for l in lat
                     if (a, wait_a) in l and (b, wait_b) in l) or "no data"
line("busy-poll p50 <= 1.2x raw iceoryx2",
     f"formation / iceoryx2-raw p50: {ratios('formation', 'iceoryx2-raw', 'busy', 'busy')} "
     f"({', '.join(str(l[('formation', 'busy')]['p50_ns']) + ' vs ' + str(l[('iceoryx2-raw', 'busy')]['p50_ns']) + ' ns' for l in lat)}; {len(lat)} run(s))")
line("event p50 <= 1.2x raw event path",
     f"formation / iceoryx2-raw p50: {ratios('formation', 'iceoryx2-raw', 'event', 'event')} "
     f"({', '.join(str(l[('formation', 'event')]['p50_ns']) + ' vs ' + str(l[('iceoryx2-raw', 'event')]['p50_ns']) + ' ns' for l in lat)})")
if lat and ("formation-se3", "busy") in lat[0]:
    b3, b2 = lat[0][("formation-se3", "busy")], lat[0][("formation", "busy")]
    line("SE(3) sample per hop",
         f"{b3.get('sample_bytes', '?')} vs {b2.get('sample_bytes', '?')} bytes; SE(3) / SE(2) p50 "
         f"busy {ratios('formation-se3', 'formation', 'busy', 'busy')}, event {ratios('formation-se3', 'formation', 'event', 'event')}")
else:
    line("SE(3) sample per hop", "no data")

# deterministic throughput
tp = [d for d in (load(f"throughput-{n64}-{i}.json") for i in range(1, tput_runs + 1)) if d]
line(f"{n64} vehicles >= 50 % of simulate",
     "launch / simulate (best): " + (", ".join(f"{100 * d['ratio_to_simulate']:.1f} %" for d in tp) or "no data")
     + (" (launch " + ", ".join(f"{d['vehicle_steps_per_s']:.3e}" for d in tp) + " vehicle-steps/s)" if tp else ""))

# start-up
for n, target in ((n256, "publishing within 3 s"), (n1024, "ready in <= 5 s")):
    su = [d for d in (load(f"startup-{n}-{r}.json") for r in range(1, su_runs + 1)) if d]
    line(f"{n} agents {target}",
         "startup_s " + (", ".join(f"{d['startup_s']:.3f}" for d in su) or "no data") + f" s ({len(su)} run(s))")

# 1024 completes
det, rt = load(f"complete-{n1024}-deterministic.json"), load(f"complete-{n1024}-realtime.json")
parts = []
parts.append(f"deterministic: completed, start-up {det['startup_s']:.3f} s, run {det['wall_s']:.3f} s" if det
             else "deterministic: did not complete")
parts.append(f"realtime binary: completed, start-up {rt['startup_s']:.3f} s, misses {pct(rt['deadline_miss_rate'])}, "
             f"missing states {rt['missing_states']}" if rt else "realtime binary: did not complete")
line(f"a {n1024}-vehicle run completes", "; ".join(parts))

# realtime trees
def tree(name):
    d = load(f"{name}.json")
    if not d:
        return f"{name.split('-')[1]} failed"
    return (f"{d['shape']} {pct(d['deadline_miss_rate'])}, p99 {ms(d['worst_edge_p99_ns'])}"
            + (f" (floor {ms(d['floor_worst_edge_p99_ns'])})" if 'floor_worst_edge_p99_ns' in d else ""))
for n in (n64,):
    for suffix, what in (("", ""), ("-hogs", " beside two hogs")):
        line(f"{n} vehicles at 100 Hz: misses < 0.1 %, p99 < 1 ms{what}",
             "ordinary: " + "; ".join(tree(f"rt{n}-{s}-other{suffix}") for s in ("chain", "binary", "star"))
             + " | --rt-priority 10: " + "; ".join(tree(f"rt{n}-{s}-fifo{suffix}") for s in ("chain", "binary", "star")))
cpu = [load(f"rt{n64}-{s}-other.json") for s in ("chain", "binary", "star")]
line(f"CPU per process-tick <= 2x the floor ({n64} vehicles)",
     "chain, binary, star: " + ", ".join(f"{d['cpu_ratio_to_floor']:.2f}x ({d['cpu_per_process_tick_ns'] / 1e3:.1f} vs "
                                        f"{d['floor_cpu_per_process_tick_ns'] / 1e3:.1f} us)" if d else "failed" for d in cpu)
     + "; wake-ups per process-tick " + ", ".join(f"{d['wakeups_per_process_tick']:.2f}" if d else "?" for d in cpu)
     + " (floor 1.00)")
line(f"{n256} vehicles at 100 Hz: misses < 0.1 %",
     "ordinary: " + "; ".join(tree(f"rt{n256}-{s}-other") for s in ("chain", "binary", "star"))
     + " | --rt-priority 10: " + "; ".join(tree(f"rt{n256}-{s}-fifo") for s in ("chain", "binary", "star")))

# across hosts
parts = []
for l in lat:
    if ("formation-zenoh", "event") in l:
        fz, zr, ev = (l[k]["p50_ns"] for k in (("formation-zenoh", "event"), ("zenoh-raw", "blocking"), ("formation", "event")))
        gf = l.get(("gateway-floor", "event"), {}).get("p50_ns")
        bound = zr + 2 * ev
        parts.append(f"{fz / 1e3:.1f} vs bound {bound / 1e3:.1f} us ({'met' if fz <= bound else 'missed'} by {abs(fz - bound) / 1e3:.1f} us"
                     + (f"; gateway-floor {gf / 1e3:.1f} us, formation-zenoh / floor {fz / gf:.2f}x" if gf else "") + ")")
line("formation-zenoh p50 <= zenoh-raw p50 + 2 local event hops", "; ".join(parts) or "no data")
h = load(f"hosts-throughput-{htn}.json")
if h and "across_hosts" in h:
    a = h["across_hosts"]
    pr = [p["ratio"] for p in a.get("pairs", [])]
    line(f"{htn} vehicles on 2 hosts >= 0.5x one host",
         f"{a['ratio_to_single_host']:.2f}x (median of {len(pr)} pair(s): {rng(pr, lambda v: f'{v:.2f}x')})")
else:
    line(f"{htn} vehicles on 2 hosts >= 0.5x one host", "no data")
parts = []
for suffix, label in (("", "3 s" if not quick else "1 s"), (f"-{hlong}s", f"{hlong} s")):
    for s in ("binary", "chain", "star"):
        d = load(f"hosts-tree-{s}-{hn}{suffix}.json")
        parts.append(f"{s} {label} {pct(d['deadline_miss_rate'])}" if d else f"{s} {label} failed")
line(f"2 x {int(hn) // 2} vehicles at 100 Hz on 2 hosts: misses < 0.1 %", "; ".join(parts))

# observers
o = text("observers.txt")
if o:
    g1 = re.search(r"after / before: ([0-9.]+)", o)
    g3 = re.findall(r"after / before: ([0-9.]+)", o)
    none = re.search(r"^none +([0-9.]+) s", o, re.M)
    idle = re.findall(r"^idle +[0-9.]+ s +\(([0-9.]+) x none", o, re.M)
    read = re.findall(r"^reading +[0-9.]+ s +\(([0-9.]+) x none", o, re.M)
    line("observers: no measurable cost with none attached",
         f"start-up CPU of 258 processes, observe services / --observers 0: {g3[-1] if len(g3) > 1 else '?'}; "
         f"bench throughput A/A (noise): {g1.group(1) if g1 else '?'}; attached idle / reading reader: wall "
         f"{idle[0] if idle else '?'}x / {read[0] if read else '?'}x, loop CPU {idle[1] if len(idle) > 1 else '?'}x / "
         f"{read[1] if len(read) > 1 else '?'}x")
else:
    line("observers: no measurable cost with none attached", "no data")

# fault detection
d = text("detection.txt")
if d:
    med = [float(l.split()[1]) for l in d.splitlines() if "@" in l and not l.startswith("#")]
    mx = [float(l.split()[2]) for l in d.splitlines() if "@" in l and not l.startswith("#")]
    line("fault detection latency", f"median per role {rng(med, lambda v: f'{v:.2f}')} ms, at most {max(mx):.2f} ms"
         if med else "no data")
else:
    line("fault detection latency", "no data")

# against c44cc6b
a = text("ab-throughput-summary.txt")
if a:
    r = [l.split() for l in a.splitlines()[1:] if l.strip()]
    line("SE(2) throughput within 5 % of c44cc6b",
         "launch new/old " + ", ".join(f"{x[0]}: {x[3]}" for x in r) + "; simulate " + ", ".join(f"{x[0]}: {x[6]}" for x in r))
else:
    line("SE(2) throughput within 5 % of c44cc6b", "skipped (no target/baseline/formation-c44cc6b)")
a = text("ab-latency.txt")
if a:
    r = [l.split() for l in a.splitlines() if l.startswith("formation")]
    line("SE(2) per-hop latency within 5 % of c44cc6b",
         "p50 new/old " + ", ".join(f"{x[0]} {x[3]}" for x in r) + "; p99 " + ", ".join(f"{x[6]}" for x in r))
else:
    line("SE(2) per-hop latency within 5 % of c44cc6b", "skipped (no target/baseline/formation-c44cc6b)")
EOF
[ -s "$failed" ] || rm -f "$failed"
say "done in $(elapsed) s; $summary:"
cat "$summary"
