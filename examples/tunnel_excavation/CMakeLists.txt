# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# A circular tunnel excavated in an elastic medium under in-situ stress, against the
# closed form.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
add_executable(tunnel_excavation main.cpp layered.cpp)
# The layered scenario meshes the analysis-model example's input, the lined one its own.
target_compile_definitions(tunnel_excavation PRIVATE
  AFD_LAYERED_TUNNEL_INPUT="${PROJECT_SOURCE_DIR}/examples/analysis_tunnel/input.json"
  AFD_LINED_TUNNEL_INPUT="${CMAKE_CURRENT_SOURCE_DIR}/lined_tunnel.json")
deal_ii_setup_target(tunnel_excavation)
target_link_libraries(tunnel_excavation afd_solver_bridge afd::cli_rules)
# The layered scenario with remeshing, run as the README does: it exits 1 when one of
# its checks fails, each named with its figures on stderr (it failed once on the
# ground's area after the remesh, which moved with the chords of the arcs).
if(AFD_BUILD_TESTS)
  add_test(NAME Examples.TunnelLayeredRemeshKeepsTheTrueGroundArea
    COMMAND tunnel_excavation --scenario layered --remesh --out ${CMAKE_CURRENT_BINARY_DIR}/test_layered_remesh)
  set_tests_properties(Examples.TunnelLayeredRemeshKeepsTheTrueGroundArea PROPERTIES TIMEOUT 300)
endif()
