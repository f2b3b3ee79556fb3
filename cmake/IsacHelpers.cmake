# isac_add_library(<name> DEPS <targets...> PRIVATE_DEPS <targets...>)
# Builds every .cpp of the current folder and of its sub-folders into library
# isac::<name>, except sub-folders with a CMakeLists.txt of their own (another
# library, e.g. estimation/studies/). The headers are included by their path from the
# project root, <isac/<folder>/<sub>/<file>.hpp>, in the build tree as in an install.
# The build tree gets that layout from a link <build>/include/isac/<top folder> to the
# source folder, so the project root itself is never on the include path and a
# bare <expr/...> include does not compile.
# A folder without any .cpp yet (headers only, or empty) becomes an INTERFACE
# library, so the dependency graph, the export set and the configure step stay
# valid while the folder is being written.
function(isac_add_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  # Sub-folders that are libraries of their own are left to them.
  file(GLOB_RECURSE own_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
  foreach(list IN LISTS own_lists)
    get_filename_component(sub ${list} DIRECTORY)
    list(FILTER sources EXCLUDE REGEX "^${sub}/")
    list(FILTER headers EXCLUDE REGEX "^${sub}/")
  endforeach()
  list(TRANSFORM sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT folder MATCHES "/")  # a top-level folder: link it into the build tree's include/
    file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/isac)
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/include/isac/${folder}
         SYMBOLIC)
  endif()
  if(sources)
    add_library(${name} ${sources})
    target_include_directories(${name} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    # A switch over an enum that misses a value does not compile (the enums of named_enum.hpp).
    target_compile_options(${name} PRIVATE -Wall -Wextra -Werror=switch)
    set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    message(STATUS "isac: ${name} has no .cpp yet; building it as an INTERFACE library")
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(isac::${name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${name})
  foreach(header IN LISTS headers)
    get_filename_component(sub ${header} DIRECTORY)
    install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/${header}
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isac/${folder}/${sub})
  endforeach()
  set_property(GLOBAL APPEND PROPERTY ISAC_EXPORTED_TARGETS ${name})
endfunction()
