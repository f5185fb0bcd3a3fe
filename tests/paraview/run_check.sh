#!/usr/bin/env bash
# The real-ParaView test (issue 21): Debian 12's ParaView 5.11 opens crackle's outputs.
#
#   bash tests/paraview/run_check.sh CRACKLE WORKDIR [PREFIX]
#
# PREFIX (default $CRACKLE_PARAVIEW_PREFIX, else build/paraview) is made by
# tests/paraview/setup.sh. Without it the test is skipped (exit 77), unless
# CRACKLE_REQUIRE_PARAVIEW=1 (.ci/test sets it), when it fails.
#  1. the demo run (scenes/demo.toml: VTU series and frames): every dataset at every time step
#     (check_outputs.py run);
#  2. the paper-size specimen, whose files are larger than expat's first parse buffer
#     (check_outputs.py specimen);
#  3. a control: a cut grains.vtu must make check_outputs.py fail;
#  4. open_in_paraview.py under pvbatch saves a screenshot of the last step, compared with
#     crackle's own last frame (compare_frame.py), and a control: the first frame, before the
#     crack, must not match;
#  5. for the record (docs/paraview.md): does this ParaView read the appended layout?
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
HERE=$ROOT/tests/paraview
crackle=$(realpath "$1")
work=$2
prefix=${3:-${CRACKLE_PARAVIEW_PREFIX:-$ROOT/build/paraview}}
if [ ! -f "$prefix/env.sh" ]; then
  msg="no ParaView prefix in $prefix (make it with: bash tests/paraview/setup.sh $prefix)"
  if [ "${CRACKLE_REQUIRE_PARAVIEW:-0}" = 1 ]; then echo "paraview test: $msg" >&2; exit 1; fi
  echo "paraview test skipped: $msg"
  exit 77
fi
pv() { "$HERE/pvbatch.sh" "$prefix" "$@" > "$work/pvbatch.log" 2>&1; local rc=$?; grep -E '^(FAIL|paraview check|saved|opened)' "$work/pvbatch.log" | tail -25; return $rc; }
rm -rf "$work"
mkdir -p "$work"
cd "$ROOT"
echo "== 1. demo run, ParaView reads every dataset at every time step"
"$crackle" run scenes/demo.toml -o "$work/demo" -q --set render.movie=false render.view=both render.png=true
pv "$HERE/check_outputs.py" run "$work/demo"
echo "== 2. paper-size specimen"
"$crackle" specimen scenes/three_point_bending_stretching.toml -o "$work/specimen" -q
pv "$HERE/check_outputs.py" specimen "$work/specimen"
echo "== 3. control: a cut file fails the check"
cp -r "$work/specimen" "$work/cut"
size=$(stat -c %s "$work/cut/grains.vtu")
truncate -s $((size / 2)) "$work/cut/grains.vtu"
if pv "$HERE/check_outputs.py" specimen "$work/cut"; then
  echo "paraview test: the check passed a cut grains.vtu" >&2
  exit 1
fi
echo "== 4. open_in_paraview.py screenshot against crackle's frame"
CRACKLE_SCREENSHOT="$work/paraview.png" CRACKLE_SCREENSHOT_LEGEND=0 pv "$work/demo/open_in_paraview.py"
frames=("$work"/demo/frames/frame_*.png)
/usr/bin/python3 "$HERE/compare_frame.py" "$work/paraview.png" "${frames[-1]}" --crop 0,0,0.66,0.58 --json "$work/compare.json"
if /usr/bin/python3 "$HERE/compare_frame.py" "$work/paraview.png" "${frames[0]}" --crop 0,0,0.66,0.58 > "$work/control.log"; then
  echo "paraview test: the screenshot of the last step matched the first frame too" >&2
  exit 1
fi
echo "control: the first frame differs ($(tail -1 "$work/control.log"))"
echo "== 5. for the record: the appended layout in this ParaView"
"$crackle" specimen scenes/three_point_bending_stretching.toml -o "$work/appended" -q --set output.vtu_layout=appended
# shellcheck disable=SC1091
source "$prefix/env.sh"
if pv "$HERE/check_outputs.py" specimen "$work/appended" > /dev/null; then
  echo "NOTE: ParaView $CRACKLE_PARAVIEW_VERSION with libexpat1 $CRACKLE_EXPAT_VERSION reads appended files (docs/paraview.md says it does not: update it)"
else
  echo "as documented: ParaView $CRACKLE_PARAVIEW_VERSION with libexpat1 $CRACKLE_EXPAT_VERSION cannot read appended files"
fi
echo "paraview test: passed"
