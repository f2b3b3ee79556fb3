# libisac_ldl_kkt: the project's factorisation of Ipopt's KKT systems (ldl_kkt.h), a shared
# library under the project's own name. Its routines follow MA27's calling convention under
# names of their own; IpoptSolver hands them to Ipopt through HSLLoader.h's LSL_setMA27, so no
# file or symbol of the project answers to HSL's names (a real libhsl.so stays Ipopt's "ma27").
# Needs SuiteSparse's LDL and AMD and LAPACK (dsytrf, which Ipopt needs too); without them Ipopt
# keeps MUMPS (IpoptSolver's linear_solver "ldl" then means MUMPS).
find_library(ISAC_LDL_LIBRARY ldl)
find_library(ISAC_AMD_LIBRARY amd)
find_library(ISAC_LAPACK_LIBRARY lapack)
if(ISAC_LDL_LIBRARY AND ISAC_AMD_LIBRARY AND ISAC_LAPACK_LIBRARY)
  add_library(isac_ldl_kkt SHARED ldl_kkt.cpp)
  set_target_properties(isac_ldl_kkt PROPERTIES EXPORT_NAME isac_ldl_kkt
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(isac_ldl_kkt PRIVATE ${ISAC_SUITESPARSE_INCLUDE_DIR}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(isac_ldl_kkt PRIVATE ${ISAC_LDL_LIBRARY} ${ISAC_AMD_LIBRARY}
    ${ISAC_LAPACK_LIBRARY})
  target_compile_options(isac_ldl_kkt PRIVATE -Wall -Wextra)
  # Only the isac_ldl_kkt_* entry points of ldl_kkt.h are exported (hidden visibility for the
  # rest): the library defines no symbol of another package.
  target_compile_definitions(isac_ldl_kkt PRIVATE ISAC_LDL_KKT_BUILDING=1)
  add_library(isac::isac_ldl_kkt ALIAS isac_ldl_kkt)
  install(FILES ldl_kkt.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isac/solvers/ldl_kkt)
  set_property(GLOBAL APPEND PROPERTY ISAC_EXPORTED_TARGETS isac_ldl_kkt)
endif()
