#!/usr/bin/env bash
# Two `formation` binaries' bodies in `simulate`, alternated in one sitting: ROUNDS
# rounds of `bench plant --simulate-only --steps STEPS --repeat REPEAT`, the before
# binary first in each round, every table printed whole (the ratios are each run's
# own, to its ideal body). The load of the machine is printed first.
#
#   benches/plant_ab.sh BEFORE_BIN AFTER_BIN [ROUNDS=3] [STEPS=20000] [REPEAT=7]
set -euo pipefail
before=$1
after=$2
rounds=${3:-3}
steps=${4:-20000}
repeat=${5:-7}
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(git -C "$(dirname "$0")" rev-parse --short HEAD), load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# before: $before; after: $after; bench plant --simulate-only --steps $steps --repeat $repeat"
for r in $(seq 1 "$rounds"); do
    for side in before after; do
        bin=$before
        [ "$side" = after ] && bin=$after
        echo "## round $r, $side"
        "$bin" bench plant --simulate-only --steps "$steps" --repeat "$repeat" 2>/dev/null
    done
done
