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
