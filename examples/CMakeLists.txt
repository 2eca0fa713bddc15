# Example programs and inputs (added with the pipeline).

# The deal.II examples (adaptive remeshing with solver_bridge).
if(AFD_WITH_DEALII)
  add_subdirectory(lshape_adaptive)
endif()
