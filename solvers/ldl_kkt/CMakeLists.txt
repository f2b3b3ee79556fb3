# The project's sparse LDL^T behind Ipopt's MA27 interface (ldl_ma27.cpp): a shared
# library named libhsl.so, which Ipopt's HSL loader dlopen()s by that name and finds already
# loaded because isac_solvers links it. Needs SuiteSparse's LDL and AMD; without them Ipopt
# keeps MUMPS (IpoptSolver's linear_solver "ldl" then falls back to it).
find_library(ISAC_LDL_LIBRARY ldl)
find_library(ISAC_AMD_LIBRARY amd)
if(ISAC_LDL_LIBRARY AND ISAC_AMD_LIBRARY)
  add_library(isac_hsl SHARED ldl_ma27.cpp)
  set_target_properties(isac_hsl PROPERTIES OUTPUT_NAME hsl EXPORT_NAME isac_hsl)
  target_include_directories(isac_hsl PRIVATE ${ISAC_SUITESPARSE_INCLUDE_DIR})
  target_link_libraries(isac_hsl PRIVATE ${ISAC_LDL_LIBRARY} ${ISAC_AMD_LIBRARY})
  target_compile_options(isac_hsl PRIVATE -Wall -Wextra)
  add_library(isac::isac_hsl ALIAS isac_hsl)
  set_property(GLOBAL APPEND PROPERTY ISAC_EXPORTED_TARGETS isac_hsl)
endif()
