#!/bin/sh
# Reproduces BENCHMARKS.md "The deterministic pipeline against its floor", where a
# launch's vehicles spend their time: `perf record` of one deterministic launch of the
# 64-vehicle binary tree over STEPS steps (default 100,000), then the samples of the
# vehicle processes only (their pids from the run's cpu/<id>.json), grouped.
#
#   benches/pipeline_perf.sh [STEPS]
#
# Needs perf (linux-perf) and root or perf_event_paranoid <= 1. Writes
# benches/results/pipeline/perf-<STEPS>.txt.
set -eu
steps=${1:-100000}
cd "$(dirname "$0")/.."
bin=$PWD/target/release/formation
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
command -v perf > /dev/null || { echo "perf is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" generate --shape binary --vehicles 64 --out "$tmp/tree.toml"
# t_end = t0 + steps * dt (the generated tree starts at 0 with dt = 0.01).
python3 - "$tmp/tree.toml" "$steps" <<'PY'
import re, sys
path, steps = sys.argv[1], int(sys.argv[2])
text = open(path).read()
dt = float(re.search(r"^dt = (.*)$", text, re.M).group(1))
t0 = float(re.search(r"^t0 = (.*)$", text, re.M).group(1))
tf = float(re.search(r"^tf = (.*)$", text, re.M).group(1))
t_end = t0 + steps * dt
text = re.sub(r"^t_end = .*$", "t_end = %r" % t_end, text, flags=re.M)
if t_end < tf:
    text = re.sub(r"^tf = .*$", "tf = %r" % (t0 + max(1, int(steps * 5 / 6)) * dt), text, flags=re.M)
open(path, "w").write(text)
PY
perf record -q -F 999 -o "$tmp/perf.data" -- "$bin" launch "$tmp/tree.toml" --mode deterministic --out "$tmp/out" > /dev/null 2>&1
perf script -i "$tmp/perf.data" -F pid,ip,sym > "$tmp/samples.txt" 2> /dev/null
out=benches/results/pipeline/perf-$steps.txt
python3 - "$tmp/out/cpu" "$tmp/samples.txt" "$steps" > "$out" <<'PY'
import collections, glob, json, os, re, sys
roles = {}
for f in glob.glob(os.path.join(sys.argv[1], "*.json")):
    d = json.load(open(f))
    roles[d["pid"]] = d["role"]
symbols = collections.Counter()
for line in open(sys.argv[2]):
    parts = line.split(None, 2)
    if len(parts) == 3 and parts[0].isdigit() and roles.get(int(parts[0])) == "vehicle":
        symbols[parts[2].strip()] += 1
total = sum(symbols.values())
groups = [
    ("the law and its maths", r"feedback|atan2|__sin|__cos|sincos|hypot|propagate|Controller|Stepper|exp_|log_"),
    ("context switches and the blocked send's back-pressure", r"finish_task_switch|sched_yield|clock_nanosleep|adaptive_wait|__schedule|thread::sleep"),
    ("the inbox's checks of each state", r"Inbox|StateSample>::check|admission"),
    ("iceoryx2's loan, send and notify", r"iceoryx2"),
    ("the journal's write", r"Journal|copy_folio|ext4|filemap"),
    ("page faults", r"page_fault|clear_page|handle_mm_fault"),
]
print("perf record of a deterministic launch, 64-vehicle binary tree, %s steps: %d samples of the vehicle processes" % (sys.argv[3], total))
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
PY
cat "$out"
