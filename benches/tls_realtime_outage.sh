#!/usr/bin/env bash
# Realtime across hosts over TLS against plain TCP on a loaded machine: the
# one-command local run of scenarios/two-hosts.toml with bravo cut for 1 s at t = 2
# (realtime, --speed 2), N times each way, while two busy loops (started and ended
# here, by pid) take both cores. Prints per run the exit code, the states bravo's
# gateway took in (900 when nothing is lost beyond the cut) and the longest outage of
# an edge that crosses hosts (1.0 s is the cut itself).
#
#   benches/tls_realtime_outage.sh [N] [FORMATION]
set -euo pipefail
n=${1:-4}
bin=${2:-target/release/formation}
repo=$(cd "$(dirname "$0")/.." && pwd)
dir=$(mktemp -d)
hogs=()
cleanup() {
    for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
    rm -rf "$dir"
}
trap cleanup EXIT
cp "$repo/scenarios/two-hosts.toml" "$dir/cut.toml"
printf '\n[[faults]]\nat = 2.0\ncut = "bravo"\nduration = 1.0\n' >> "$dir/cut.toml"
echo "mode run exit bravo_states_in longest_crossing_outage_s"
for mode in tls tcp; do
    flag=()
    [ "$mode" = tcp ] && flag=(--insecure)
    for i in $(seq "$n"); do
        out="$dir/$mode-$i"
        sh -c 'while :; do :; done' & hogs+=($!)
        sh -c 'while :; do :; done' & hogs+=($!)
        set +e
        "$bin" launch "$dir/cut.toml" --out "$out" --mode realtime --speed 2 "${flag[@]}" > /dev/null 2>&1
        code=$?
        set -e
        kill "${hogs[@]}" 2>/dev/null || true
        wait "${hogs[@]}" 2>/dev/null || true
        hogs=()
        python3 - "$out/report.json" "$mode" "$i" "$code" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
bravo = next(h for h in r["hosts"] if h["name"] == "bravo")
outage = max(e["outage_s"] for e in r["runtime"]["edges"] if e.get("cross_host"))
print(sys.argv[2], sys.argv[3], sys.argv[4], bravo["gateway"]["states_in"], round(outage, 2))
PY
    done
done
