#!/bin/sh
# Reproduces BENCHMARKS.md "The deterministic pipeline against its floor", where a
# launch's vehicles spend their time: `perf record` of RUNS deterministic launches
# (default 1) of the 64-vehicle binary tree over STEPS steps (default 100,000), then
# the samples of the vehicle processes only (their pids from the run's
# cpu/<id>.json), grouped: over their whole life, and over their loops alone (each
# sample between the process's `start_at_ns` and `loop_end_at_ns`, perf's clock being
# CLOCK_MONOTONIC by `-k mono`).
#
#   benches/pipeline_perf.sh [STEPS] [RUNS] [FREQ] [ROLE]
#
# FREQ: samples per second per CPU (default 999; a 600-step loop lasts half a
# millisecond, so take 20000 and 10 runs there). ROLE: vehicle (default), monitor or
# reference. Samples carry their call chains (-g): the loops' samples are also
# grouped by where they entered the kernel (a page fault, by the user code that
# touched the memory; a system call, by its name and caller) or, in user code, by
# their function. Needs perf (linux-perf) and root or perf_event_paranoid <= 1.
# Writes benches/results/pipeline/perf-<STEPS>[-<ROLE>].txt.
set -eu
steps=${1:-100000}
runs=${2:-1}
freq=${3:-999}
role=${4:-vehicle}
cd "$(dirname "$0")/.."
bin=$PWD/target/release/formation
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
command -v perf > /dev/null || { echo "perf is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sh benches/pipeline_tree.sh "$bin" "$steps" "$tmp/tree.toml"
i=0
while [ "$i" -lt "$runs" ]; do
    i=$((i + 1))
    perf record -q -g -k mono -F "$freq" -o "$tmp/perf.data" -- "$bin" launch "$tmp/tree.toml" --mode deterministic --out "$tmp/out$i" > /dev/null 2>&1
    perf script -i "$tmp/perf.data" -F pid,time,ip,sym --ns > "$tmp/samples$i.txt" 2> /dev/null
    rm -f "$tmp/perf.data"
done
suffix=""
[ "$role" = vehicle ] || suffix="-$role"
out=benches/results/pipeline/perf-$steps$suffix.txt
python3 - "$tmp" "$runs" "$steps" "$freq" "$role" > "$out" <<'PY'
import collections, glob, json, os, re, sys
tmp, runs, steps, freq, role = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
whole, loops, entries = collections.Counter(), collections.Counter(), collections.Counter()
windows = 0
def entry(frames):
    """Where a sample entered the kernel, or its user function."""
    kernel = [f for a, f in frames if a.startswith("ffffffff")]
    user = [f for a, f in frames if not a.startswith("ffffffff")]
    caller = user[0] if user else "?"
    if not kernel:
        return "user: " + caller
    if any("exc_page_fault" in f for f in kernel):
        return "page fault, touched by " + caller
    if "do_syscall_64" in kernel:
        below = kernel[:kernel.index("do_syscall_64")]
        calls = [f for f in below if f.startswith("__x64_sys_") or f.startswith("__se_sys_")]
        name = calls[-1] if calls else (below[-1] if below else "?")
        name = re.sub(r"^__(x64|se)_sys_", "", name)
        return "system call %s, from %s" % (name, caller)
    return "kernel, other: " + kernel[-1]
for i in range(1, runs + 1):
    pids = {}
    for f in glob.glob(os.path.join(tmp, "out%d" % i, "cpu", "*.json")):
        d = json.load(open(f))
        if d["role"] == role:
            pids[d["pid"]] = (d.get("start_at_ns"), d.get("loop_end_at_ns"))
    windows += sum(1 for w in pids.values() if None not in w)
    for block in open(os.path.join(tmp, "samples%d.txt" % i)).read().split("\n\n"):
        lines = block.strip("\n").split("\n")
        m = re.match(r"\s*(\d+)\s+([\d.]+):", lines[0]) if lines else None
        if not m or int(m.group(1)) not in pids:
            continue
        frames = []
        for l in lines[1:]:
            parts = l.split(None, 1)
            if parts:
                name = parts[1] if len(parts) > 1 else "?"
                frames.append((parts[0], re.sub(r"\s*\(.*\)$", "", name).strip()))
        if not frames:
            continue
        whole[frames[0][1]] += 1
        start, end = pids[int(m.group(1))]
        t = round(float(m.group(2)) * 1e9)
        if start is not None and end is not None and start <= t <= end:
            loops[frames[0][1]] += 1
            entries[entry(frames)] += 1
groups = [
    ("the law and its maths", r"feedback|atan2|__sin|__cos|sincos|hypot|propagate|Controller|Stepper|exp_|log_"),
    ("context switches and the blocked send's back-pressure", r"finish_task_switch|sched_yield|clock_nanosleep|adaptive_wait|__schedule|thread::sleep"),
    ("the inbox's checks of each state", r"Inbox|StateSample>::check|admission"),
    ("iceoryx2's loan, send and notify", r"iceoryx2"),
    ("the journal's write", r"Journal|copy_folio|ext4|filemap"),
    ("page faults", r"page_fault|clear_page|handle_mm_fault"),
]
def show(title, symbols):
    total = sum(symbols.values())
    print("%s: %d samples" % (title, total))
    grouped = collections.Counter()
    for sym, n in symbols.items():
        for name, pattern in groups:
            if re.search(pattern, sym):
                grouped[name] += n
                break
        else:
            grouped["everything else"] += n
    for name, n in grouped.most_common():
        print("%5.1f %%  %s" % (100.0 * n / max(total, 1), name))
    print("top symbols:")
    for sym, n in symbols.most_common(25):
        print("%5.1f %%  %s" % (100.0 * n / max(total, 1), sym[:100]))
print("perf record -g (-F %s) of %d deterministic launch(es), 64-vehicle binary tree, %s steps; %s processes only" % (freq, runs, steps, role))
show("over their whole life", whole)
print()
show("in their loops alone (%d windows)" % windows, loops)
print()
total = sum(entries.values())
print("in their loops alone, by where each sample entered the kernel (or its user function): %d samples" % total)
for name, n in entries.most_common(30):
    print("%5.1f %%  %s" % (100.0 * n / max(total, 1), name[:110]))
PY
cat "$out"
