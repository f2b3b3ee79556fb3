# Install rules and the CMake package `isac` (find_package(isac) gives the
# imported targets isac::isac_expr, isac::isac_problems, isac::isac_solvers,
# isac::isac_estimation, whichever of them this tree builds).
include(CMakePackageConfigHelpers)

set(ISAC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/isac
    CACHE STRING "Where isacConfig.cmake is installed, relative to the prefix")

get_property(_isac_candidates GLOBAL PROPERTY ISAC_EXPORTED_TARGETS)
set(_isac_targets "")
foreach(_t IN LISTS _isac_candidates)
  if(TARGET ${_t})
    list(APPEND _isac_targets ${_t})
  endif()
endforeach()
list(REMOVE_DUPLICATES _isac_targets)

# One export set per library, so that find_package(isac COMPONENTS expr) loads
# isac_expr and the packages it needs, and nothing else (isacConfig.cmake.in).
foreach(_t IN LISTS _isac_targets)
  install(TARGETS ${_t}
    EXPORT ${_t}Targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT ${_t}Targets
    NAMESPACE isac::
    FILE ${_t}Targets.cmake
    DESTINATION ${ISAC_INSTALL_CMAKEDIR})
  # Lets a parent project use this build tree directly as well.
  export(EXPORT ${_t}Targets NAMESPACE isac:: FILE ${PROJECT_BINARY_DIR}/${_t}Targets.cmake)
endforeach()
if(NOT _isac_targets)
  message(WARNING "isac: no library targets registered; only the executable is installed")
endif()

if(TARGET isac)
  install(TARGETS isac RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

list(TRANSFORM _isac_targets PREPEND "isac::" OUTPUT_VARIABLE _isac_names)
list(JOIN _isac_names " " ISAC_EXPORTED_TARGETS_LIST)
# The optional packages isac_solvers was built with (isacConfig.cmake.in finds them again).
set(ISAC_SOLVER_EXTRA_PACKAGES "")
if(ISAC_WITH_NLOPT)
  string(APPEND ISAC_SOLVER_EXTRA_PACKAGES " NLopt")
endif()
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/isacConfig.cmake.in
  ${PROJECT_BINARY_DIR}/isacConfig.cmake
  INSTALL_DESTINATION ${ISAC_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/isacConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/isacConfig.cmake
  ${PROJECT_BINARY_DIR}/isacConfigVersion.cmake
  DESTINATION ${ISAC_INSTALL_CMAKEDIR})

unset(_isac_candidates)
unset(_isac_targets)
unset(_t)
unset(_isac_names)
