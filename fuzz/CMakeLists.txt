# libFuzzer harnesses (ISAC_FUZZ=ON, the `fuzz` preset): one executable per reader of outside
# input, each a thin wrapper that hands the fuzzer's bytes to the reader the program uses.
# The whole tree is built with ASan/UBSan and -fsanitize=fuzzer-no-link by the preset; the
# harnesses link libFuzzer's main. Run them with scripts/fuzz.sh (seed corpora in corpus/).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ISAC_FUZZ needs clang (libFuzzer): configure with `cmake --preset fuzz`")
endif()

function(isac_add_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_compile_options(${name} PRIVATE -Wall -Wextra -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

isac_add_fuzzer(scenario_toml_fuzz)
target_link_libraries(scenario_toml_fuzz PRIVATE isac::isac_problems)

isac_add_fuzzer(set_override_fuzz)
target_link_libraries(set_override_fuzz PRIVATE isac::isac_problems)

isac_add_fuzzer(run_row_fuzz)
target_link_libraries(run_row_fuzz PRIVATE isac::isac_estimation)

# The shard reader lives in the `isac merge` command: the harness drives that command, so it
# is built with the program's sources (all but main.cpp).
file(GLOB _app_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/app/*.cpp)
list(FILTER _app_sources EXCLUDE REGEX "/main\\.cpp$")
isac_add_fuzzer(sweep_shard_fuzz ${_app_sources})
target_include_directories(sweep_shard_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(sweep_shard_fuzz PRIVATE
  isac::isac_estimation CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus)
