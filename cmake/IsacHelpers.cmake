# isac_add_library(<name> DEPS <targets...> PRIVATE_DEPS <targets...>)
# Builds every .cpp of the current folder into library isac::<name>; the headers
# are included as <isac/<folder>/<file>.hpp>, in the build tree as in an install.
# The build tree gets that layout from a link <build>/include/isac/<folder> to the
# source folder, so the project root itself is never on the include path and a
# bare <expr/...> include does not compile.
# A folder without any .cpp yet (headers only, or empty) becomes an INTERFACE
# library, so the dependency graph, the export set and the configure step stay
# valid while the folder is being written.
function(isac_add_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/isac)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/include/isac/${folder}
       SYMBOLIC)
  if(sources)
    add_library(${name} ${sources} ${headers})
    target_include_directories(${name} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    message(STATUS "isac: ${name} has no .cpp yet; building it as an INTERFACE library")
    add_library(${name} INTERFACE ${headers})
    target_include_directories(${name} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(isac::${name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${name})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isac/${folder})
  set_property(GLOBAL APPEND PROPERTY ISAC_EXPORTED_TARGETS ${name})
endfunction()
