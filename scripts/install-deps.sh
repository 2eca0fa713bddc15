#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Installs the Debian 12 packages afdmesh needs (as root, or with sudo). Idempotent:
# packages already present are not fetched again.
set -euo pipefail
packages=(build-essential cmake libgtest-dev libnanoflann-dev nlohmann-json3-dev
          libcli11-dev libeigen3-dev librsvg2-bin python3 clang libclang-rt-14-dev
          gmsh python3-meshio python3-jsonschema python3-ezdxf
          python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-scipy
          python3-matplotlib)
# gmsh, meshio and jsonschema are only used by tests (Gmsh and meshio load our .msh and
# .vtu, the JSON schema agrees with the documented examples; ezdxf writes the DXF drawings
# of tests/test_read_dxf.cpp and examples/inputs/dxf); without them those tests are
# skipped, so CI installs them.
# The Python module afdmesh (python/) needs the Python headers, pybind11 and numpy; its
# pytest suite, its examples (examples/python/) and benchmark use scipy and matplotlib.
# The deal.II bridge (solver_bridge/, examples/lshape_adaptive) when asked for:
# AFD_WITH_DEALII=1 bash scripts/install-deps.sh (deal.II pulls in many packages).
if [ "${AFD_WITH_DEALII:-0}" = 1 ]; then
  packages+=(libdeal.ii-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
