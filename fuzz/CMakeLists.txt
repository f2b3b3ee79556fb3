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
target_link_libraries(run_row_fuzz PRIVATE isac::isac_studies)

isac_add_fuzzer(sweep_shard_fuzz)
target_link_libraries(sweep_shard_fuzz PRIVATE isac::isac_studies)

# The newer inputs (issue 23): the Slurm array variables and the list-valued flags of sweep,
# pareto and compare. Their readers live in app/ (the program, not a library), so the harnesses
# compile those sources themselves; cli_common.cpp brings read_number and UsageError.
isac_add_fuzzer(slurm_env_fuzz ${PROJECT_SOURCE_DIR}/app/slurm_env.cpp)
target_link_libraries(slurm_env_fuzz PRIVATE isac::isac_studies CLI11::CLI11)

isac_add_fuzzer(flag_lists_fuzz ${PROJECT_SOURCE_DIR}/app/list_flags.cpp
                ${PROJECT_SOURCE_DIR}/app/cli_common.cpp)
target_link_libraries(flag_lists_fuzz PRIVATE isac::isac_studies CLI11::CLI11)
