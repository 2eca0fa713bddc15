#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Installs what is missing, builds afdmesh and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
# The deal.II bridge is built and tested whenever deal.II can be installed (Debian 12:
# libdeal.ii-dev, 9.4); AFD_WITH_DEALII=0 skips it, AFD_WITH_DEALII=1 requires it.
if [ -z "${AFD_WITH_DEALII:-}" ]; then
  AFD_WITH_DEALII=0
  if dpkg-query -W -f='${Status}' libdeal.ii-dev 2>/dev/null | grep -q "install ok installed"; then
    AFD_WITH_DEALII=1
  elif command -v apt-cache >/dev/null; then
    if ! apt-cache show libdeal.ii-dev >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ]; then
      apt-get update -qq || true
    fi
    apt-cache show libdeal.ii-dev >/dev/null 2>&1 && AFD_WITH_DEALII=1
  fi
fi
export AFD_WITH_DEALII
dealii=OFF
[ "$AFD_WITH_DEALII" = 1 ] && dealii=ON
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DAFD_WITH_DEALII="$dealii"
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"

# The Python module (python/), by pytest on the interpreter CMake built it for (Debian's
# /usr/bin/python3, with numpy, rather than a pyenv or venv python3 without it); the
# command line for the tests that compare its output bit for bit.
python_exe="$(sed -n 's/^Python_EXECUTABLE:[A-Z]*=//p' build/CMakeCache.txt)"
if [ -z "$python_exe" ] || [ ! -d build/python/afdmesh ]; then
  echo "the Python module was not built (see the 'afdmesh Python module' line of the cmake output)" >&2
  exit 1
fi
PYTHONPATH="$PWD/build/python" AFDMESH_CLI="$PWD/build/bin/afdmesh" "$python_exe" -m pytest -q python/tests

# The installed package, used from outside the tree as a user would: install into
# build/install-test/prefix, check that only public headers went there, build
# tests/install against it (find_package(afdmesh), COMPONENTS bridge with deal.II) and
# run its programs. With deal.II, the tutorial examples/step6_remesh is also built on
# its own against the package, as a user's copy of it would be, and run with a short
# parameter file (two cycles of every method on every element).
prefix="$PWD/build/install-test/prefix"
rm -rf build/install-test
cmake --install build --prefix "$prefix"
# The installed Python package imports and meshes from outside the tree.
python_dir="$(sed -n 's/^AFD_PYTHON_INSTALL_DIR:[A-Z]*=//p' build/CMakeCache.txt)"
(cd / && PYTHONPATH="$prefix/$python_dir" "$python_exe" -c "
import afdmesh
m = afdmesh.mesh([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1], [1, 2], [2, 3], [3, 0]], h=0.1)
assert afdmesh.__file__.startswith('$prefix') and m.n_triangles > 200 and m.check() == []")
(cd "$prefix/include" && find afd -type f) | while read -r header; do
  [ "$header" = afd/version.h ] && continue
  public=0
  for lib in mesher error_estimators solver_bridge; do
    [ -f "$lib/include/$header" ] && public=1
  done
  [ "$public" = 1 ] || { echo "installed header is not a public header: $header" >&2; exit 1; }
done
cmake -S tests/install -B build/install-test/build -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DAFD_INSTALL_TEST_BRIDGE="$dealii"
cmake --build build/install-test/build -j"$(nproc)"
(
  cd build/install-test
  build/mesh_domain
  build/mesh_domain ../../examples/inputs/unit_square.json unit_square.msh
  if [ "$dealii" = ON ]; then
    for program in remesh_loop to_triangulation; do
      build/"$program"
    done
  fi
)
if [ "$dealii" = ON ]; then
  step6=build/install-test/step6_remesh
  cmake -S examples/step6_remesh -B "$step6/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix"
  cmake --build "$step6/build" -j"$(nproc)"
  printf 'subsection Tutorial\n  set Number of cycles = 2\nend\n' > "$step6/short.prm"
  "$step6/build/step6_remesh" --out "$step6/out" --prm "$step6/short.prm" > "$step6/out.log"
  csv="$step6/out/convergence.csv"
  [ "$(head -n 1 "$csv")" = method,element,cycle,n_cells,n_dofs,h1_error,l2_error ] ||
    { echo "step6_remesh: bad header in $csv" >&2; exit 1; }
  for run in remesh,P1 remesh,P2 remesh,Q1 remesh,Q2 dealii_fixed_number,Q1 dealii_fixed_number,Q2 \
    dealii_fixed_fraction_0.3,Q1 dealii_fixed_fraction_0.3,Q2 dealii_fixed_fraction_0.6,Q1 \
    dealii_fixed_fraction_0.6,Q2 dealii_optimize,Q1 dealii_optimize,Q2; do
    [ "$(grep -c "^$run,[01]," "$csv")" = 2 ] || { echo "step6_remesh: no 2 cycles of $run in $csv" >&2; exit 1; }
  done
fi

# Robustness, both with AddressSanitizer and UndefinedBehaviorSanitizer:
# - the libFuzzer targets (clang) of the three input readers and of the whole mesher on
#   random polygons, a fixed 20000 runs each with a fixed seed (scripts/fuzz.sh);
# - the core test suite (library, CLI and afd_tests; not the deal.II bridge) in its own
#   build directory, build-asan (scripts/sanitize.sh), without the all-quad pass over
#   the external corpus (90 s of the suite's 150 s, three times that under the
#   sanitizers; the triangle corpus tests do run). AFD_SANITIZE_TESTS=0 skips it.
bash scripts/fuzz.sh
if [ "${AFD_SANITIZE_TESTS:-1}" = 1 ]; then
  FILTER="${AFD_SANITIZE_FILTER:--AllQuadCorpus.*}" bash scripts/sanitize.sh
fi
