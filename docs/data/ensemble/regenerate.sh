#!/usr/bin/env bash
# docs/validation.md and media/figures/ from the committed ensembles in docs/data/ensemble/
# (issue 17). Adds nothing to the ensembles: grow them with `crackle sweep` (docs/validation.md,
# "The ensembles"), then run this again.
#
#   bash docs/data/ensemble/regenerate.sh [BUILD_DIR]      (default build/ci)
#
# Environment: BOOT (bootstrap replicates, 100), T_CORR (burst window in τ, 5), OUT (analyses,
# default a temporary folder), FIGURES (the ensemble media/figures/ is drawn from: half, the largest
# size with tens of seeds per (limit, m); ci or paper), FRAMES (a folder with rendered runs,
# **/frames/*.png: the last frame per limit becomes media/figures/snapshot_<limit>.png; default:
# keep the snapshots there).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
BUILD=${1:-$ROOT/build/ci}
CRACKLE=${CRACKLE:-$BUILD/src/app/crackle}
ENS=$ROOT/docs/data/ensemble
BOOT=${BOOT:-100}
T_CORR=${T_CORR:-5}
FIGURES=${FIGURES:-half}
OUT=${OUT:-$(mktemp -d)}
PY=/usr/bin/python3
args=()
for size in ci half paper; do
  [ -d "$ENS/$size" ] || continue
  echo "== analyze $size (t_corr = $T_CORR τ)"
  "$CRACKLE" analyze "$ENS/$size" -o "$OUT/$size" -B "$BOOT" --t-corr "$T_CORR" -q
  case $size in ci) label="CI bar";; half) label="half size";; paper) label="paper size";; esac
  args+=("$label=$OUT/$size")
done
echo "== analyze ci with the paper's window (t_corr = 10 Δt)"
"$CRACKLE" analyze "$ENS/ci" -o "$OUT/ci_10dt" -B "$BOOT" -q
[ -d "$OUT/$FIGURES" ] || { echo "regenerate.sh: FIGURES=$FIGURES: no ensemble docs/data/ensemble/$FIGURES (expected ci, half or paper)" >&2; exit 2; }
echo "== figures ($FIGURES ensemble) -> media/figures"
find "$ROOT/media/figures" -maxdepth 1 \( -name '*.png' -o -name '*.pdf' -o -name '*.caption.md' \) ! -name 'snapshot_*' -delete
"$CRACKLE" figures "$ENS/$FIGURES" --analysis "$OUT/$FIGURES" -o "$ROOT/media/figures" ${FRAMES:+--frames "$FRAMES"} -q
echo "== docs/validation.md"
"$PY" "$ROOT/src/figures/validation_page.py" "$ROOT/docs/validation.md" "$ROOT/docs/data/validation_verdicts.json" \
  "${args[@]}" --second "CI bar, 10 Δt=$OUT/ci_10dt" --scaling-figure "$ROOT/media/figures/finite_size_largest_burst"
echo "analyses in $OUT"
