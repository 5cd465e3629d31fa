#!/bin/sh
# Every output of every scenario in scenarios/ and of two generated trees, written by
# two `formation` binaries, compared byte for byte: what a refactoring must leave as
# it was.
#  - `simulate --mcap` of each file: trajectory.csv, plant.csv (where a vehicle has
#    a body), report.json, every SVG, run.mcap;
#  - a deterministic `launch` of each file (multi-host files too, on this machine):
#    trajectory.csv, plant.csv, and report.json without the fields that measure this launch
#    (wall times, pids, latencies: "runtime" and "supervision", and each host's
#    supervision and clock measurements in "hosts").
# Prints one line per file compared and exits 1 at the first difference; a scenario
# the before binary refuses (a newer feature) is skipped, saying so. A change meant
# to change some outputs (a new noise generator changes every noisy run) names those
# scenarios in EXPECT_DIFFERENT (space-separated names without .toml): they are run
# and compared too, and each is said to differ or not, without stopping.
#
#   [EXPECT_DIFFERENT="plant-lag-noise"] benches/outputs_identical.sh BEFORE_BIN AFTER_BIN
set -eu
cd "$(dirname "$0")/.."
before=$1
after=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# report.json without what differs from one launch to the next.
stable_report() {
    python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))
for k in ("runtime", "supervision"):
    r.pop(k, None)
for h in r.get("hosts") or []:
    for k in ("supervision", "clock_offset_ns", "round_trip_ns"):
        h.pop(k, None)
print(json.dumps(r, sort_keys=True))' "$1"
}

# Two generated trees beside the shipped files: 64 vehicles of a binary tree over
# 20,000 steps (SE(2)), and a random tree of 16 in SE(3) over 6,000.
mkdir -p "$tmp/gen"
"$after" generate --shape binary --vehicles 64 --out "$tmp/gen/generated-binary-64.toml"
"$after" generate --shape random --vehicles 16 --group SE3 --out "$tmp/gen/generated-se3-16.toml"
sed -i 's/^t_end = .*/t_end = 200.0/' "$tmp/gen/generated-binary-64.toml"
sed -i 's/^t_end = .*/t_end = 60.0/' "$tmp/gen/generated-se3-16.toml"

compared=0
for file in scenarios/*.toml "$tmp"/gen/*.toml; do
    name=$(basename "$file" .toml)
    # A scenario the before binary refuses is newer than it (vehicles with bodies
    # before it had them): nothing to compare.
    if ! "$before" check "$file" > /dev/null 2>&1; then
        echo "skipped: $name (the before binary refuses it)"
        continue
    fi
    expected=no
    for e in ${EXPECT_DIFFERENT:-}; do
        [ "$e" = "$name" ] && expected=yes
    done
    for b in before after; do
        eval bin=\$$b
        "$bin" simulate "$file" --out "$tmp/$b/sim/$name" --mcap > /dev/null 2>&1 || true
        "$bin" launch "$file" --out "$tmp/$b/launch/$name" > /dev/null 2>&1 || true
    done
    if [ "$expected" = yes ]; then
        if diff -rq "$tmp/before/sim/$name" "$tmp/after/sim/$name" > /dev/null \
            && cmp -s "$tmp/before/launch/$name/trajectory.csv" "$tmp/after/launch/$name/trajectory.csv"; then
            echo "expected to differ, but the same: $name"
        else
            echo "differs, as EXPECT_DIFFERENT says: $name ($(diff -rq "$tmp/before/sim/$name" "$tmp/after/sim/$name" | wc -l) of simulate's files)"
        fi
        continue
    fi
    for out in $(cd "$tmp/before/sim/$name" && ls trajectory.csv plant.csv report.json ./*.svg run.mcap 2>/dev/null); do
        if ! cmp -s "$tmp/before/sim/$name/$out" "$tmp/after/sim/$name/$out"; then
            echo "DIFFERENT: simulate $file: $out" >&2
            exit 1
        fi
        compared=$((compared + 1))
        echo "same: simulate $name/$out"
    done
    if [ ! -e "$tmp/before/launch/$name/trajectory.csv" ] && [ ! -e "$tmp/after/launch/$name/trajectory.csv" ]; then
        # Neither binary launches it deterministically (robots over ROS 2 run in
        # realtime only): nothing of a launch to compare.
        echo "no deterministic launch by either binary: $name"
        continue
    fi
    if ! cmp -s "$tmp/before/launch/$name/trajectory.csv" "$tmp/after/launch/$name/trajectory.csv"; then
        echo "DIFFERENT: launch $file: trajectory.csv" >&2
        exit 1
    fi
    if [ "$(stable_report "$tmp/before/launch/$name/report.json")" != "$(stable_report "$tmp/after/launch/$name/report.json")" ]; then
        echo "DIFFERENT: launch $file: report.json" >&2
        exit 1
    fi
    compared=$((compared + 2))
    echo "same: launch $name/trajectory.csv, report.json"
    # The bodies' record (measured poses, applied twists), where a body is not ideal.
    if [ -e "$tmp/before/launch/$name/plant.csv" ] || [ -e "$tmp/after/launch/$name/plant.csv" ]; then
        if ! cmp -s "$tmp/before/launch/$name/plant.csv" "$tmp/after/launch/$name/plant.csv"; then
            echo "DIFFERENT: launch $file: plant.csv" >&2
            exit 1
        fi
        compared=$((compared + 1))
        echo "same: launch $name/plant.csv"
    fi
done
echo "$compared files the same"
