# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# libFuzzer targets (AFD_FUZZ=ON, clang only): one per input reader (JSON, .poly, DXF,
# density files) and one for the whole pipeline on random polygons. The library is built with
# -fsanitize=fuzzer-no-link,${AFD_FUZZ_SANITIZERS} by the top-level CMakeLists; these link
# libFuzzer's main. Run them with scripts/fuzz.sh.
foreach(target fuzz_json fuzz_poly fuzz_dxf fuzz_density fuzz_mesher)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE afd::mesher)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,${AFD_FUZZ_SANITIZERS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,${AFD_FUZZ_SANITIZERS})
endforeach()
