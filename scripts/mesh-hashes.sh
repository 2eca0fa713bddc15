#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Hashes of the meshes afdmesh makes of every example input with several option sets,
# for refactorings that must not change a mesh: run it with the binary before and after
# and diff the two listings.
#   bash scripts/mesh-hashes.sh BUILD/bin/afdmesh OUTDIR > hashes.txt
set -uo pipefail
bin=$(realpath "$1")
out=$(realpath -m "$2")
mkdir -p "$out"
cd "$(dirname "$0")/.."
for f in examples/inputs/*.json examples/analysis_*/input.json examples/tunnel_excavation/lined_tunnel.json; do
  name=$(echo "$f" | tr '/' '_' | sed 's/.json$//')
  i=0
  while read -r opts; do
    i=$((i + 1))
    # shellcheck disable=SC2086
    "$bin" "$f" -o "$out/$name.$i.msh" -o "$out/$name.$i.vtu" $opts --quiet >/dev/null 2>"$out/$name.$i.err"
    echo "exit $?" >>"$out/$name.$i.err"
  done <<'OPTIONS'

--elements mixed
--elements quad
--order 2
--elements quad --order 2
--elements mixed --quad-angle 20
OPTIONS
done
cd "$out" && sha256sum -- *.msh *.vtu *.err | sort -k2
