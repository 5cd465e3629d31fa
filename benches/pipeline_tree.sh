#!/bin/sh
# The tree of BENCHMARKS.md's pipeline profiles (`pipeline_perf.sh`,
# `pipeline_sched.sh`): a generated 64-vehicle binary tree over STEPS steps, the same
# tree `bench throughput --agents 64 --steps STEPS` launches.
#
#   benches/pipeline_tree.sh BINARY STEPS OUT
#
# Writes the scenario to OUT with t_end = t0 + STEPS * dt (tf moved inside the run if
# it would fall after its end).
set -eu
bin=$1
steps=$2
out=$3
"$bin" generate --shape binary --vehicles 64 --out "$out"
python3 - "$out" "$steps" <<'PY'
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
