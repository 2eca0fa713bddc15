# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
cmake_minimum_required(VERSION 3.18)
project(afdmesh VERSION 0.1.0 DESCRIPTION "Combined advancing-front / Delaunay 2D mesh generator" LANGUAGES CXX)

option(AFD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AFD_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(AFD_BUILD_EXAMPLES "Build the example programs" ON)
option(AFD_WITH_DEALII "Build solver_bridge (the package component bridge) and the deal.II examples (needs deal.II 9.4)" OFF)
option(AFD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AFD_WITH_PYTHON "Build the Python module afdmesh (pybind11; skipped when pybind11 or the Python headers are missing)" ON)
option(AFD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; everything gets -fsanitize=fuzzer-no-link,<AFD_FUZZ_SANITIZERS>)" OFF)
# address,undefined finds memory errors; undefined alone runs the mesher target about
# five times faster, for the long runs by hand (the invariant checker still runs).
set(AFD_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the AFD_FUZZ build")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

include(AfdWarnings)
include(AfdLibrary)
include(GNUInstallDirs)

if(AFD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AFD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every target is instrumented so the fuzzer sees coverage inside the library.
  add_compile_options(-fsanitize=fuzzer-no-link,${AFD_FUZZ_SANITIZERS} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${AFD_FUZZ_SANITIZERS})
endif()

add_subdirectory(mesher)
add_subdirectory(error_estimators)
if(AFD_WITH_DEALII)
  add_subdirectory(solver_bridge)
endif()
# Not in the sanitizer and fuzzing builds: a Python interpreter cannot load an
# instrumented module without preloading the sanitizer runtime.
if(AFD_WITH_PYTHON AND NOT AFD_SANITIZE AND NOT AFD_FUZZ)
  add_subdirectory(python)
endif()
if(AFD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AFD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(AFD_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(AFD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# The installed package: find_package(afdmesh 0.1 CONFIG REQUIRED [COMPONENTS bridge])
# (docs/using-from-cpp.md; scripts/test.sh builds tests/install against it).
include(CMakePackageConfigHelpers)
install(EXPORT afdmeshTargets NAMESPACE afd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/afdmesh)
configure_package_config_file(cmake/afdmeshConfig.cmake.in
  ${PROJECT_BINARY_DIR}/afdmeshConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/afdmesh)
# Below 1.0 a minor version may break the API (semantic versioning's 0.y), so a request
# for 0.1 accepts 0.1.x only (x at least the patch asked for); SameMajorVersion would
# accept any 0.y. From 1.0 on: SameMajorVersion.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/afdmeshConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/afdmeshConfig.cmake ${PROJECT_BINARY_DIR}/afdmeshConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/afdmesh)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/afdmesh)

# The API reference: cmake --build build --target doc (HTML in build/doc/html), from the
# public headers and docs/using-from-cpp.md, when Doxygen is installed.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME afdmesh)
  set(DOXYGEN_PROJECT_NUMBER ${PROJECT_VERSION})
  set(DOXYGEN_PROJECT_BRIEF "${PROJECT_DESCRIPTION}")
  set(DOXYGEN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/doc)
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE ${PROJECT_SOURCE_DIR}/docs/using-from-cpp.md)
  # Headers named as they are included: <afd/mesher.h>.
  set(DOXYGEN_FULL_PATH_NAMES YES)
  set(DOXYGEN_STRIP_FROM_INC_PATH ${PROJECT_SOURCE_DIR}/mesher/include ${PROJECT_SOURCE_DIR}/error_estimators/include
      ${PROJECT_SOURCE_DIR}/solver_bridge/include ${PROJECT_BINARY_DIR}/mesher/include)
  set(DOXYGEN_STRIP_FROM_PATH ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # The headers' formulas are LaTeX; MathJax renders them without a LaTeX installation.
  set(DOXYGEN_USE_MATHJAX YES)
  # Parameters are documented where they need words (@param on some, not all).
  set(DOXYGEN_WARN_IF_UNDOCUMENTED NO)
  set(DOXYGEN_WARN_IF_INCOMPLETE_DOC NO)
  set(DOXYGEN_EXCLUDE_SYMBOLS "detail" "*::detail")
  doxygen_add_docs(doc
    ${PROJECT_SOURCE_DIR}/mesher/include
    ${PROJECT_BINARY_DIR}/mesher/include/afd/version.h
    ${PROJECT_SOURCE_DIR}/error_estimators/include
    ${PROJECT_SOURCE_DIR}/solver_bridge/include
    ${PROJECT_SOURCE_DIR}/docs/using-from-cpp.md
    ${PROJECT_SOURCE_DIR}/docs/input-format.md
    COMMENT "API reference (HTML) in ${PROJECT_BINARY_DIR}/doc/html")
else()
  message(STATUS "Doxygen not found: no 'doc' target (Debian: apt-get install doxygen)")
endif()
