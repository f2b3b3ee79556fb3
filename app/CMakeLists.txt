# The `isac` command-line program: every app/*.cpp goes into this one executable.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
if(sources)
  add_executable(isac ${sources} ${headers})
  target_link_libraries(isac PRIVATE
    isac::isac_studies
    CLI11::CLI11
    fmt::fmt
    nlohmann_json::nlohmann_json
    tomlplusplus::tomlplusplus)
  target_compile_options(isac PRIVATE -Wall -Wextra)
  # Eight of these files include CLI11 (header-only, ~5 s a file to parse): compiled as a few
  # unity files (docs/PERFORMANCE.md "Build time"), so the newcomer's first build parses it
  # fewer times. Each file keeps its own job; the batches only share one compiler run.
  set_target_properties(isac PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
endif()
