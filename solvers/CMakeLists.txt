# The project's sparse LDL^T behind Ipopt's MA27 interface is a library of its own (ldl_kkt/).
add_subdirectory(ldl_kkt)

# LAPACK (dsyev, for the certificate's reduced Hessian) comes with SuiteSparse.
find_library(ISAC_LAPACK_LIBRARY lapack REQUIRED)
set(_isac_solver_deps PkgConfig::IPOPT ${ISAC_SPQR_LIBRARY} ${ISAC_CHOLMOD_LIBRARY}
    ${ISAC_SUITESPARSECONFIG_LIBRARY} ${ISAC_LAPACK_LIBRARY})
if(ISAC_WITH_NLOPT)
  list(APPEND _isac_solver_deps PkgConfig::NLOPT)
endif()
isac_add_library(isac_solvers DEPS isac_problems PRIVATE_DEPS ${_isac_solver_deps})
target_include_directories(isac_solvers PRIVATE ${ISAC_SUITESPARSE_INCLUDE_DIR})
if(ISAC_WITH_NLOPT)
  target_compile_definitions(isac_solvers PRIVATE ISAC_HAVE_NLOPT=1)
endif()

if(TARGET isac_ldl_kkt)
  target_link_libraries(isac_solvers PRIVATE isac_ldl_kkt ${CMAKE_DL_LIBS})
  target_compile_definitions(isac_solvers PRIVATE ISAC_HAVE_LDL_KKT=1)
endif()
