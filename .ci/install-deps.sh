#!/usr/bin/env bash
# The one list of Debian packages crackle needs. .ci/demo, .ci/test and .ci/run call this.
# Usage: .ci/install-deps.sh   (uses sudo when not root)
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # numerics and geometry
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libtbb-dev
  # scene, CLI, logging, RNG, JSON
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libpcg-cpp-dev
  # rendering and output (VTK pulls MPI; EGL surfaceless for headless)
  libvtk9-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libgl-dev ffmpeg
  # statistics oracle
  libplfit-dev plfit
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # figures
  python3 python3-matplotlib python3-numpy fonts-dejavu-core
  # the real-ParaView test (tests/paraview): Debian's ParaView 5.11 and an X server for pvbatch.
  # Without its Recommends: python3-paraview conflicts with python3-vtk9, and is unpacked into a
  # private prefix instead (tests/paraview/setup.sh)
  paraview xvfb xauth
  # the scene-parser fuzzer (tests/fuzz): clang with libFuzzer and the sanitizers
  clang libclang-rt-14-dev
  # crackle sweep under mpirun (issue 18; libvtk9-dev pulls the library in, the launcher is named here)
  libopenmpi-dev openmpi-bin
  # a real single-node SLURM for the job-array test (tests/cluster/slurm_local.sh starts its daemons)
  slurmctld slurmd slurm-client munge
)
# Only what is missing: on a machine that has everything this is a quick check, so every entry
# point (.ci/demo, .ci/test, .ci/run) can call it.
missing=()
for p in "${PACKAGES[@]}"; do
  [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null)" = installed ] || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} of ${#PACKAGES[@]} packages: ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
