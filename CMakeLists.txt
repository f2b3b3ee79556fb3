cmake_minimum_required(VERSION 3.25)
project(isac_uav VERSION 0.1.0 LANGUAGES CXX)

# ISAC-UAV: trajectory design for integrated sensing and communication, on a
# small symbolic optimisation framework (expr/). Layering, bottom to top:
#   support/     subprocesses, atomic files, thread and process pools, printable text
#   expr/        expression graph, exact sparse derivatives, compiled functions
#   problems/    nlp/ (generic Nlp type, checker), model/ (ISAC blocks and stages),
#                scenario/ (scenario types and files), testset/ (the problem set)
#   solvers/     generic: solver registry and catalog (Ipopt, NLopt), SCA driver,
#                certificates, the KKT factorisation
#   design/      the ISAC stage designers and their caches
#   estimation/  range measurements, MLE, Monte Carlo, the multi-stage mission;
#                studies/ (sweeps, fronts, comparisons, result files)
#   app/         the `isac` command-line program
# Each library folder compiles every .cpp it holds (see isac_add_library).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# nlohmann::json would write an enum as its number; the project's enums are written by name
# (support/named_enum.hpp), so a json(enum) that forgot name_of is a compile error.
add_compile_definitions(JSON_DISABLE_ENUM_SERIALIZATION=1)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ISAC_BUILD_TESTS "Build the unit tests" ON)
option(ISAC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ISAC_BUILD_EXAMPLES "Build the examples" ON)
option(ISAC_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; see the fuzz preset)" OFF)
option(ISAC_WITH_NLOPT "Build the NLopt solvers (nlopt-slsqp, nlopt-mma, nlopt-ccsaq, nlopt-auglag)" ON)

include(GNUInstallDirs)
include(cmake/IsacHelpers.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
if(ISAC_WITH_NLOPT)
  pkg_check_modules(NLOPT QUIET IMPORTED_TARGET nlopt_cxx)
  if(NOT TARGET PkgConfig::NLOPT)
    message(FATAL_ERROR
      "ISAC_WITH_NLOPT is ON but NLopt was not found (pkg-config module 'nlopt_cxx'): install "
      "Debian's libnlopt-cxx-dev (scripts/install-deps.sh does), or configure with "
      "-DISAC_WITH_NLOPT=OFF to build without the nlopt-* solvers")
  endif()
endif()
# SuiteSparse (SPQR on CHOLMOD) for the optimality certificate; Debian's 5.x ships no CMake
# package, so the headers and libraries are found directly.
find_path(ISAC_SUITESPARSE_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse)
find_library(ISAC_SPQR_LIBRARY spqr)
find_library(ISAC_CHOLMOD_LIBRARY cholmod)
find_library(ISAC_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
if(NOT ISAC_SUITESPARSE_INCLUDE_DIR OR NOT ISAC_SPQR_LIBRARY OR NOT ISAC_CHOLMOD_LIBRARY
   OR NOT ISAC_SUITESPARSECONFIG_LIBRARY)
  message(FATAL_ERROR "SuiteSparse (SuiteSparseQR.hpp, libspqr, libcholmod) not found: install "
                      "Debian's libsuitesparse-dev (scripts/install-deps.sh does)")
endif()
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(support)
add_subdirectory(expr)
add_subdirectory(problems)
add_subdirectory(solvers)
add_subdirectory(design)
add_subdirectory(estimation)
add_subdirectory(app)

if(ISAC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ISAC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ISAC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ISAC_FUZZ)
  add_subdirectory(fuzz)
endif()

include(cmake/IsacInstall.cmake)
