# Every bench/*.cpp is its own Google Benchmark program (each provides its own
# main, e.g. BENCHMARK_MAIN()). ADOL-C, when present, is offered as a reference
# AD tool: ISAC_HAVE_ADOLC is defined and the library linked.
find_package(benchmark REQUIRED)

get_property(_isac_libs GLOBAL PROPERTY ISAC_EXPORTED_TARGETS)
set(isac_bench_libs "")
foreach(_lib IN LISTS _isac_libs)
  if(TARGET ${_lib})
    list(APPEND isac_bench_libs ${_lib})
  endif()
endforeach()

# ADOL-C. Debian's libadolc-dev ships the headers in /usr/include/adolc, the
# library libadolc and an adolc.pc; that .pc also asks for -lboost_system, which
# libadolc does not need and Debian does not pull in, so pkg-config only serves
# as a hint here and the library itself is linked directly. Debian's libadolc
# is also configured without ColPack: sparse_hess()/sparse_jac() abort at run
# time ("can only be used if linked with ColPack"), while hess_pat(),
# hov_wk_forward() and hos_ov_reverse() work (objective_bench builds its sparse
# Hessian from those).
set(isac_adolc "")
pkg_check_modules(ADOLC_PC QUIET adolc)
find_library(ADOLC_LIBRARY NAMES adolc HINTS ${ADOLC_PC_LIBRARY_DIRS})
find_path(ADOLC_INCLUDE_DIR NAMES adolc/adolc.h HINTS ${ADOLC_PC_INCLUDE_DIRS})
if(ADOLC_LIBRARY AND ADOLC_INCLUDE_DIR)
  add_library(isac_adolc_lib UNKNOWN IMPORTED)
  set_target_properties(isac_adolc_lib PROPERTIES
    IMPORTED_LOCATION ${ADOLC_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${ADOLC_INCLUDE_DIR})
  set(isac_adolc isac_adolc_lib)
endif()
if(isac_adolc)
  message(STATUS "isac: benchmarks compare against ADOL-C (${ADOLC_LIBRARY})")
else()
  message(STATUS "isac: ADOL-C not found; benchmarks without it")
endif()

file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${isac_bench_libs} benchmark::benchmark)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  if(isac_adolc)
    target_link_libraries(${name} PRIVATE ${isac_adolc})
    target_compile_definitions(${name} PRIVATE ISAC_HAVE_ADOLC=1)
  endif()
endforeach()

# A/B benchmarks against a baseline commit (bench/ab/): empty ISAC_BENCH_BASELINE (the
# default) builds none; scripts/bench_ab.sh and scripts/bench_stage_ab.sh set it to 910c651.
# The baseline's expr/, problems/ and solvers/ are extracted with git archive into the build
# tree and compiled with -Disac=isac_base, so both versions link into one program:
#   ab_bench        expr/ and problems/ (isac_ab_base): evaluations and set-up
#   ab_stage_bench  also solvers/ (isac_ab_base_solvers, with Ipopt): whole stage solves
set(ISAC_BENCH_BASELINE "" CACHE STRING "commit for bench/ab/ab_bench (empty: not built)")
if(ISAC_BENCH_BASELINE)
  set(base_src ${CMAKE_CURRENT_BINARY_DIR}/baseline-${ISAC_BENCH_BASELINE})
  # solvers/ is checked apart: build trees configured before ab_stage_bench hold only expr/
  # and problems/.
  foreach(base_dir_file IN ITEMS expr/expr.cpp problems/model/stage.cpp design/stage_design.cpp)
    if(NOT EXISTS ${base_src}/${base_dir_file})
      get_filename_component(base_dir ${base_dir_file} DIRECTORY)
      file(MAKE_DIRECTORY ${base_src})
      execute_process(
        COMMAND git -C ${PROJECT_SOURCE_DIR} archive --format=tar ${ISAC_BENCH_BASELINE} ${base_dir}
        COMMAND tar -x -C ${base_src}
        RESULT_VARIABLE base_rc)
      if(NOT base_rc EQUAL 0)
        message(FATAL_ERROR "isac: cannot extract ${base_dir}/ of baseline ${ISAC_BENCH_BASELINE} (git archive)")
      endif()
    endif()
  endforeach()
  file(GLOB base_sources ${base_src}/expr/*.cpp ${base_src}/problems/*.cpp)
  add_library(isac_ab_base STATIC ${base_sources} ${CMAKE_CURRENT_SOURCE_DIR}/ab/ab_case.cpp)
  target_include_directories(isac_ab_base BEFORE PRIVATE ${base_src})
  target_include_directories(isac_ab_base PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(isac_ab_base PRIVATE isac=isac_base)
  target_link_libraries(isac_ab_base PRIVATE Eigen3::Eigen fmt::fmt Threads::Threads
    nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus benchmark::benchmark ${CMAKE_DL_LIBS})
  add_executable(ab_bench ab/ab_bench.cpp ab/ab_case.cpp)
  target_include_directories(ab_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ab_bench PRIVATE isac_ab_base isac_problems isac_expr
    benchmark::benchmark Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
    tomlplusplus::tomlplusplus Threads::Threads ${CMAKE_DL_LIBS})
  target_compile_options(ab_bench PRIVATE -Wall -Wextra)
  message(STATUS "isac: bench/ab/ab_bench against ${ISAC_BENCH_BASELINE}")

  # The baseline's solvers/ (Ipopt as for isac_solvers: pkg-config ipopt, which also passes
  # HAVE_CSTDDEF) and the baseline's copy of ab_stage_case.cpp.
  file(GLOB base_solver_sources ${base_src}/solvers/*.cpp)
  add_library(isac_ab_base_solvers STATIC ${base_solver_sources}
    ${CMAKE_CURRENT_SOURCE_DIR}/ab/ab_stage_case.cpp)
  target_include_directories(isac_ab_base_solvers BEFORE PRIVATE ${base_src})
  target_include_directories(isac_ab_base_solvers PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(isac_ab_base_solvers PRIVATE isac=isac_base HAVE_CSTDDEF)
  target_link_libraries(isac_ab_base_solvers PUBLIC isac_ab_base PRIVATE PkgConfig::IPOPT
    Eigen3::Eigen fmt::fmt Threads::Threads nlohmann_json::nlohmann_json
    tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS})
  add_executable(ab_stage_bench ab/ab_stage_bench.cpp ab/ab_stage_case.cpp)
  target_include_directories(ab_stage_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(ab_stage_bench PRIVATE
    ISAC_AB_BASELINE_NAME="${ISAC_BENCH_BASELINE}")
  target_link_libraries(ab_stage_bench PRIVATE isac_ab_base_solvers isac_studies
    isac_solvers isac_problems isac_expr Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
    tomlplusplus::tomlplusplus Threads::Threads ${CMAKE_DL_LIBS})
  target_compile_options(ab_stage_bench PRIVATE -Wall -Wextra)
  message(STATUS "isac: bench/ab/ab_stage_bench against ${ISAC_BENCH_BASELINE}")
endif()
