#!/bin/bash
# The cost of checkpoints and of a resume at paper size (docs/performance.md, "Checkpoints"):
#   bash tests/app/checkpoint_bench.sh [CRACKLE] [SECONDS] [CADENCE]
# runs the paper-size quasi-static stretching scene on one thread with a checkpoint every CADENCE
# seconds of wall time (default 30), stops it with SIGTERM after SECONDS (default 100), prints
# summary.json's checkpoint record, then times a resume to its first work unit against a fresh
# start to its first work unit. Work folder: $TMPDIR/crackle_checkpoint_bench.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
C=${1:-$here/build/ci/src/app/crackle}
secs=${2:-100}
cadence=${3:-30}
S=$here/scenes/three_point_bending_stretching.toml
W=${TMPDIR:-/tmp}/crackle_checkpoint_bench
rm -rf "$W" && mkdir -p "$W"
"$C" run "$S" -o "$W/run" -q --set run.threads=1 output.checkpoint_wall="$cadence" &
pid=$!
sleep "$secs"
kill -TERM $pid
wait $pid || echo "stopped: exit $?"
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print('checkpoints', json.dumps(s['checkpoints']), 'wall', s['wall_time_s'], 'work units', s['work_units'], 'broken', s['broken'])" "$W/run.partial/summary.json"
units=$(sed -n 2p "$W/run.partial/checkpoint.bin" | python3 -c "import json,sys; print(json.load(sys.stdin)['work_units'])")
/usr/bin/time -f "resume to the first work unit: %e s wall, %M KB" env CRACKLE_TEST_KILL_AT_CALL=$((units + 1)) "$C" run --resume "$W/run.partial" -q || true
/usr/bin/time -f "fresh start to the first work unit: %e s wall, %M KB" env CRACKLE_TEST_KILL_AT_CALL=1 "$C" run "$S" -o "$W/fresh" -q --set run.threads=1 || true
