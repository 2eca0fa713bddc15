# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# A plate with a circular hole under tension: the stress concentration factor by
# adaptive remeshing with 6-node triangles, against Kirsch's 3.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
add_executable(plate_hole main.cpp)
deal_ii_setup_target(plate_hole)
target_link_libraries(plate_hole afd_solver_bridge afd::cli_rules)
