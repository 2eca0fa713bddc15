# A circular tunnel excavated in an elastic medium under in-situ stress, against the
# closed form.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
add_executable(tunnel_excavation main.cpp)
deal_ii_setup_target(tunnel_excavation)
target_link_libraries(tunnel_excavation afd_solver_bridge)
