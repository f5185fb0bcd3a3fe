#!/usr/bin/env bash
# The one list of Debian packages crackle needs. README and .ci/run both call this.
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
)
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}"
