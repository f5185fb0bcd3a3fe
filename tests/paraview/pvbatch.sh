#!/usr/bin/env bash
# Debian's pvbatch with the private prefix of tests/paraview/setup.sh, under Xvfb (Debian's
# ParaView is built for X; pvbatch renders off-screen into an Xvfb screen).
#   tests/paraview/pvbatch.sh PREFIX script.py [args...]
set -euo pipefail
PREFIX=$1
shift
# shellcheck disable=SC1091
source "$PREFIX/env.sh"
exec xvfb-run -a -s "-screen 0 1600x1200x24" pvbatch "$@"
