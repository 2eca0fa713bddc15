# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Poisson on the L-shape: afdmesh's adaptive remeshing against deal.II's refinement.
# (find_package again: deal.II's configuration variables are directory-scoped.)
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
add_executable(lshape_adaptive main.cpp)
deal_ii_setup_target(lshape_adaptive)
target_link_libraries(lshape_adaptive afd_solver_bridge afd_bridge_problems afd::cli_rules)
