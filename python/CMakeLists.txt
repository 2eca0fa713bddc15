# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# The Python module afdmesh (pybind11): built into build/python/afdmesh, so that
# PYTHONPATH=build/python python3 -c "import afdmesh" works after the build; installed
# with the rest into AFD_PYTHON_INSTALL_DIR (docs/using-from-python.md).
#
# The interpreter: Python_EXECUTABLE when given, else the first of /usr/bin/python3
# (Debian's, with python3-numpy) and the python3 on PATH that imports numpy (a
# pyenv or venv interpreter without numpy would build a module nothing can import).
if(NOT DEFINED Python_EXECUTABLE)
  set(afd_python_candidates)
  if(EXISTS /usr/bin/python3)
    list(APPEND afd_python_candidates /usr/bin/python3)
  endif()
  find_program(AFD_PATH_PYTHON3 python3)
  if(AFD_PATH_PYTHON3)
    list(APPEND afd_python_candidates ${AFD_PATH_PYTHON3})
  endif()
  foreach(candidate IN LISTS afd_python_candidates)
    execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE afd_numpy_missing
                    OUTPUT_QUIET ERROR_QUIET)
    if(afd_numpy_missing EQUAL 0)
      set(Python_EXECUTABLE ${candidate} CACHE FILEPATH "Python interpreter the afdmesh module is built for")
      break()
    endif()
  endforeach()
endif()

find_package(Python 3.7 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  # pybind11's own FindPython mode, on the interpreter found above.
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "afdmesh Python module: not built (needs the Python headers and pybind11; Debian: "
                 "apt-get install python3-dev pybind11-dev python3-numpy); -DAFD_WITH_PYTHON=OFF silences this")
  return()
endif()
message(STATUS "afdmesh Python module: for ${Python_EXECUTABLE} (Python ${Python_VERSION})")

# Field transfer and split_into_quads come from the bridge's deal.II-free half
# (afd_bridge_core); without deal.II that library is not configured, so its two
# sources are built here into a library of the module's own.
if(TARGET afd_bridge_core)
  set(afd_python_bridge afd_bridge_core)
else()
  add_library(afd_python_bridge_core STATIC ${PROJECT_SOURCE_DIR}/solver_bridge/src/field_transfer.cpp
                                            ${PROJECT_SOURCE_DIR}/solver_bridge/src/adaptive_loop.cpp)
  target_include_directories(afd_python_bridge_core PUBLIC ${PROJECT_SOURCE_DIR}/solver_bridge/include)
  target_link_libraries(afd_python_bridge_core PUBLIC afd::mesher afd::error_estimators)
  set_target_properties(afd_python_bridge_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
  afd_set_warnings(afd_python_bridge_core)
  set(afd_python_bridge afd_python_bridge_core)
endif()

# NO_EXTRAS: no link-time optimisation or stripping (the libraries are not built with
# LTO either, and the build stays as fast as the rest).
pybind11_add_module(afdmesh_python MODULE NO_EXTRAS
  src/module.cpp
  src/errors.cpp
  src/arrays.cpp
  src/mesh.cpp
  src/analysis.cpp
  src/adaptive.cpp
)
target_link_libraries(afdmesh_python PRIVATE afd::mesher afd::error_estimators ${afd_python_bridge})
set(afd_python_package_dir ${PROJECT_BINARY_DIR}/python/afdmesh)
set_target_properties(afdmesh_python PROPERTIES OUTPUT_NAME _afdmesh LIBRARY_OUTPUT_DIRECTORY ${afd_python_package_dir})
afd_set_warnings(afdmesh_python)

# The package's Python files beside the extension, copied again when they change.
set(afd_python_files afdmesh/__init__.py afdmesh/_mesh.py)
set(afd_python_copies)
foreach(file IN LISTS afd_python_files)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${PROJECT_BINARY_DIR}/python/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  list(APPEND afd_python_copies ${PROJECT_BINARY_DIR}/python/${file})
endforeach()
add_custom_target(afdmesh_python_files ALL DEPENDS ${afd_python_copies})
add_dependencies(afdmesh_python afdmesh_python_files)

# Installed as a plain package directory. The default is the layout of Python's own
# prefix scheme (lib/pythonX.Y/site-packages): `cmake --install build --prefix ~/.local`
# lands in the user's site directory, which Python searches without PYTHONPATH.
set(AFD_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Where cmake --install puts the afdmesh package, relative to the prefix (or absolute)")
install(TARGETS afdmesh_python LIBRARY DESTINATION ${AFD_PYTHON_INSTALL_DIR}/afdmesh)
install(FILES ${afd_python_files} DESTINATION ${AFD_PYTHON_INSTALL_DIR}/afdmesh)
