cmake_minimum_required(VERSION 3.25)
project(syntune VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Design and tune nonlinear (synergetic, sliding-mode) controllers by optimisation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SYNTUNE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SYNTUNE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SYNTUNE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(SYNTUNE_MPI "Build the MPI backend (syntune::distributed, tune --backend mpi; Open MPI)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SyntuneWarnings)
include(GNUInstallDirs)

# Every dependency comes from a Debian 12 package (see .ci/install-deps).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(muparser 2.3 REQUIRED)
if(SYNTUNE_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

add_subdirectory(core)
add_subdirectory(plants)
add_subdirectory(tuner)
add_subdirectory(experiments)

if(SYNTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install and export: find_package(syntune) from another project ----
include(CMakePackageConfigHelpers)
install(EXPORT syntuneTargets NAMESPACE syntune:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/syntune)
configure_package_config_file(cmake/syntuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/syntuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/syntune)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/syntuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/syntuneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/syntuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/syntune)
