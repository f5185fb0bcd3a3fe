#!/usr/bin/env bash
# Debian 12's real ParaView 5.11 for the tests, beside the build's VTK 9.1 (issue 21).
#
#   bash tests/paraview/setup.sh [PREFIX]        (default build/paraview)
#
# - The `paraview` package (pvbatch, the ParaView libraries under paraview-5.11/) and xvfb are in
#   .ci/install-deps.sh: they install beside libvtk9-dev without conflict.
# - Its Python modules, python3-paraview, conflict with python3-vtk9 (both ship
#   dist-packages/vtkmodules), which libvtk9-dev needs. They are unpacked here into PREFIX with
#   `apt-get download` + `dpkg -x`, never installed.
# - So is Debian 12's newest libexpat1 (the security update, 2.5.0-1+deb12u2 or later, with the
#   reparse-deferral change that breaks ParaView 5.11's appended-data reader). pvbatch runs with
#   it whatever this machine has installed, so the test sees what an up-to-date Debian 12 user sees.
# PREFIX/env.sh then sets PYTHONPATH and LD_LIBRARY_PATH for tests/paraview/pvbatch.sh.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
PREFIX=${1:-$ROOT/build/paraview}
mkdir -p "$PREFIX/debs"
PREFIX=$(cd "$PREFIX" && pwd)
for tool in pvbatch xvfb-run; do
  command -v "$tool" >/dev/null || { echo "paraview setup: $tool not found; run .ci/install-deps.sh" >&2; exit 2; }
done
pv_version=$(dpkg-query -W -f='${Version}' paraview)
if [ -f "$PREFIX/env.sh" ] && grep -qF "# paraview $pv_version" "$PREFIX/env.sh"; then
  echo "paraview setup: $PREFIX is ready (ParaView $pv_version)"
  exit 0
fi
cd "$PREFIX/debs"
rm -f ./*.deb
# apt-get download runs as the calling user; as root it warns that _apt cannot write here.
apt-get download "python3-paraview=$pv_version" libexpat1 2>&1 | grep -v '^W: Download is performed unsandboxed' || true
ls python3-paraview_*.deb libexpat1_*.deb >/dev/null
rm -rf "$PREFIX/root"
for deb in ./*.deb; do dpkg -x "$deb" "$PREFIX/root"; done
expat=$(dpkg-deb -f libexpat1_*.deb Version)
cat > "$PREFIX/env.sh" <<ENV
# written by tests/paraview/setup.sh
# paraview $pv_version
# libexpat1 $expat
export PYTHONPATH="$PREFIX/root/usr/lib/python3/dist-packages\${PYTHONPATH:+:\$PYTHONPATH}"
export LD_LIBRARY_PATH="$PREFIX/root/lib/x86_64-linux-gnu:$PREFIX/root/usr/lib/x86_64-linux-gnu\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}"
export CRACKLE_PARAVIEW_VERSION="$pv_version"
export CRACKLE_EXPAT_VERSION="$expat"
ENV
echo "paraview setup: ParaView $pv_version with python3-paraview and libexpat1 $expat in $PREFIX"
