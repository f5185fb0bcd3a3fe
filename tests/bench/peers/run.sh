#!/usr/bin/env bash
# Side-by-side throughput of crackle and two peers on one core (issue 20; docs/performance.md):
# the same-size bonded bar (~10⁴ particles) in
#   - crackle bench (full physics: Gear, beams, overlap contacts of bonded and unbonded pairs,
#     damping, friction, plates, breaking), with contact.bonded_overlap = exact and = shared_edge;
#   - LAMMPS (Debian's lammps): harmonic bonds + Hookean granular contacts with friction
#     (lammps_bar.in);
#   - ESyS-Particle (Debian's esys-particle): BrittleBeam bonds + RotFriction contacts
#     (esys_bar.py; one worker process, plus the MPI master, which waits).
# The programs alternate in every round (the VM's speed drifts by ±15 %), and the script prints
# each one's median rate in particle-steps/s and the ratios to crackle's within the rounds.
#
#   tests/bench/peers/run.sh [ROUNDS]      (default 5)
# Environment: CRACKLE (default build/ci/src/app/crackle), N (10000), STEPS (peers' timed steps,
# 2000 LAMMPS / 300 ESyS), INSTALL=0 to skip the apt-get install.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
rounds=${1:-5}
crackle=${CRACKLE:-$root/build/ci/src/app/crackle}
n=${N:-10000}
export OMP_WAIT_POLICY=passive OMP_NUM_THREADS=1
if [ "${INSTALL:-1}" = 1 ] && { ! command -v lmp >/dev/null || ! command -v esysparticle >/dev/null; }; then
  echo "== installing Debian's lammps and esys-particle"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q lammps esys-particle >/dev/null
fi
[ -x "$crackle" ] || { echo "run.sh: no crackle at $crackle (build it, or set CRACKLE)" >&2; exit 2; }
command -v lmp >/dev/null || { echo "run.sh: lmp (Debian package lammps) not found" >&2; exit 2; }
command -v esysparticle >/dev/null || { echo "run.sh: esysparticle (Debian package esys-particle) not found" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# LAMMPS lattice: 2 atoms per cell of 1 × √3; a bar 5:1 in cells, about n atoms.
ny=$(python3 -c "import math; print(max(1, round(math.sqrt($n / 10.0))))")
nx=$(python3 -c "print(max(1, round($n / (2 * $ny))))")
crackle_rate() {
  "$crackle" bench --sizes "$n" --threads 1 --seconds 2 --repeat 1 --warmup 100 --set "contact.bonded_overlap=$1" |
    awk -v n="$n" '$2 == 1 && $1 > 0.8 * n && $1 < 1.2 * n { print $5; exit }'
}
lammps_rate() {
  local steps=${STEPS:-2000}
  (cd "$work" && lmp -var nx "$nx" -var ny "$ny" -var steps "$steps" -in "$here/lammps_bar.in" -log none -screen lmp.out >/dev/null)
  awk '/^Loop time of/ { t = $4; s = $9; a = $12 } END { printf "%.4g\n", a * s / t }' "$work/lmp.out"
}
esys_rate() {
  local steps=${STEPS:-300}
  (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np 2 esysparticle "$here/esys_bar.py" "$n" "$steps" 2>/dev/null) |
    awk '/^esys-particle particles/ { print $NF }'
}
printf "%-6s %-22s %-22s %-14s %-14s\n" round crackle_exact crackle_shared_edge lammps esys
: >"$work/rates"
for r in $(seq 1 "$rounds"); do
  a=$(crackle_rate exact); b=$(crackle_rate shared_edge); c=$(lammps_rate); d=$(esys_rate)
  printf "%-6s %-22s %-22s %-14s %-14s\n" "$r" "$a" "$b" "$c" "$d"
  echo "$a $b $c $d" >>"$work/rates"
done
python3 - "$work/rates" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
names = ["crackle (exact)", "crackle (shared_edge)", "LAMMPS bonds + granular", "ESyS-Particle BrittleBeam"]
print("\nmedians over %d rounds, one core, particle-steps/s; ratio = rate / crackle (exact) in the same round:" % len(rows))
for k, name in enumerate(names):
    rate = statistics.median(r[k] for r in rows)
    ratio = statistics.median(r[k] / r[0] for r in rows)
    print("  %-28s %10.3g   x %.2f" % (name, rate, ratio))
PY
