#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Installs what is missing, builds afdmesh and meshes the built-in example (the 10 x 6
# plate with a round and a square hole at h = 0.05): writes out/plate.msh, .vtu, .svg,
# .png and the quality report out/plate_report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target afdmesh
mkdir -p out
build/bin/afdmesh examples/inputs/plate_two_holes.json \
  -o out/plate.msh -o out/plate.vtu -o out/plate.svg --report out/plate_report.json --check
rsvg-convert -w 1600 -o out/plate.png out/plate.svg
echo "wrote out/plate.msh out/plate.vtu out/plate.svg out/plate.png out/plate_report.json"
