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
endif()
