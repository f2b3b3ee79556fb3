# Every examples/*.cpp is a small program named after its file.
# (examples/consumer/ is a separate out-of-tree project using the installed
# package, built by .ci/run; it is deliberately not added here.)
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS example_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE isac::isac_solvers isac::isac_studies)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endforeach()
