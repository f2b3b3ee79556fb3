# Every tests/*_test.cpp is its own GoogleTest executable; its tests are found by
# gtest_discover_tests and run by ctest (see the `release` and `asan` presets).
find_package(GTest REQUIRED)
include(GoogleTest)

# All isac libraries this tree builds (isac_estimation pulls the others anyway).
get_property(_isac_libs GLOBAL PROPERTY ISAC_EXPORTED_TARGETS)
set(isac_test_libs "")
foreach(_lib IN LISTS _isac_libs)
  if(TARGET ${_lib})
    list(APPEND isac_test_libs ${_lib})
  endif()
endforeach()

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS test_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${isac_test_libs} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ISAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Whether the build was configured with NLopt (tests of the nlopt-* solvers skip without it).
  if(ISAC_WITH_NLOPT)
    target_compile_definitions(${name} PRIVATE ISAC_TEST_WITH_NLOPT=1)
  else()
    target_compile_definitions(${name} PRIVATE ISAC_TEST_WITH_NLOPT=0)
  endif()
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  # cli_test and keys_json_test run the isac program
  if((name STREQUAL "cli_test" OR name STREQUAL "keys_json_test") AND TARGET isac)
    target_compile_definitions(${name} PRIVATE ISAC_BINARY="$<TARGET_FILE:isac>")
    add_dependencies(${name} isac)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300)
endforeach()

# scripts/reproduce.py --slurm against a fake sbatch and a fake isac (no Slurm needed; the
# scenario values come from the real `isac keys --json`); the test against a real single-node
# Slurm is scripts/test_slurm.sh (.ci/run).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET isac)
  add_test(NAME reproduce_slurm_dry_run
           COMMAND ${CMAKE_COMMAND} -E env ISAC_BINARY=$<TARGET_FILE:isac>
                   ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_slurm_test.py)
  set_tests_properties(reproduce_slurm_dry_run PROPERTIES TIMEOUT 120)
  # scripts/repro/isac.py against the real isac: scenario values and sweep values as isac reads
  # and writes them.
  add_test(NAME reproduce_isac_values
           COMMAND ${CMAKE_COMMAND} -E env ISAC_BINARY=$<TARGET_FILE:isac>
                   ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_isac_test.py)
  set_tests_properties(reproduce_isac_values PROPERTIES TIMEOUT 120)
endif()

# ---- The golden battery (issue 19; tests/golden/README.md) -------------------------------------
# Runs every case of tests/golden/cases.toml through the isac program and compares its outputs
# with tests/golden/expected/ (1e-9 relative). Release builds only: it checks numbers, not memory,
# and under the asan preset (RelWithDebInfo, -O1, sanitizers) it would take minutes; the numbers
# of another build type may also differ in the last bits. ISAC_GOLDEN_BATTERY overrides the
# choice. Label `golden` (ctest -L golden / -LE golden); PROCESSORS 2: it runs two cases at once.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(_isac_golden_default ON)
else()
  set(_isac_golden_default OFF)
endif()
option(ISAC_GOLDEN_BATTERY "Register the golden battery test (default: Release builds only)"
       ${_isac_golden_default})
if(ISAC_GOLDEN_BATTERY AND TARGET isac AND Python3_Interpreter_FOUND)
  set(_isac_golden_skip "")
  if(NOT ISAC_WITH_NLOPT)  # the cases of the nlopt-* solvers need them
    set(_isac_golden_skip --skip nlopt)
  endif()
  add_test(NAME golden_battery
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.py --check
                   --isac $<TARGET_FILE:isac> --jobs 2 ${_isac_golden_skip})
  set_tests_properties(golden_battery PROPERTIES LABELS golden PROCESSORS 2 TIMEOUT 300)
endif()
# The mission front is a front (issue 21 item 3): `isac pareto --scope mission` with the
# mission horizon at 20 and 30 kJ, two energies that both trade (9 points a front, one run a
# point), and no weighted design of any scaling (either horizon) and no greedy constrained
# design beats any of its points on both the mean rate and the mean CRB at the true target
# (scripts/mission_fronts.py --strict: exit 1 when one does, or when an isac command fails).
# The first guess is at the target (tests/fronts/guess-at-target.toml says why: on the paper's
# scenario every stage-1 design is made for a target 1.17 km from the true one; the check
# fails there at the paper's guess and is undecided over 16 guesses, docs/METHODS.md "The
# test"). About 150 s on two cores, most of it the 30 kJ front's long missions.
# mission_front_check_has_power runs the same check on the
# greedy front of those folders, which the horizon's designs beat: it must report beats.
# Release builds only, with the golden battery (numbers of a front, label golden).
if(ISAC_GOLDEN_BATTERY AND TARGET isac AND Python3_Interpreter_FOUND)
  add_test(NAME mission_front_beats_nothing
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/mission_fronts.py --strict
                   --runs 1 --energies 20,30 --models v3 --threads 2 --jobs 1
                   --scenario ${CMAKE_CURRENT_SOURCE_DIR}/fronts/guess-at-target.toml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/mission_front_beats_nothing
                   --isac $<TARGET_FILE:isac>)
  add_test(NAME mission_front_check_has_power
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/mission_fronts.py
                   --report-only --check-greedy --runs 1 --energies 20,30 --models v3
                   --scenario ${CMAKE_CURRENT_SOURCE_DIR}/fronts/guess-at-target.toml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/mission_front_beats_nothing)
  set_tests_properties(mission_front_beats_nothing PROPERTIES
                       LABELS golden PROCESSORS 2 TIMEOUT 900 FIXTURES_SETUP mission_front)
  # Beats at both energies (the report's summary rows: a count >= 1 in the beats column).
  set_tests_properties(mission_front_check_has_power PROPERTIES
                       LABELS golden FIXTURES_REQUIRED mission_front
                       PASS_REGULAR_EXPRESSION
                       "\\| v3 \\| 20 \\|[^\n]*\\| [1-9][0-9]* \\| [0-9.]+ / [0-9.]+ \\|\n\\| v3 \\| 30 \\|[^\n]*\\| [1-9][0-9]* \\| [0-9.]+ / [0-9.]+ \\|")
endif()
# The comparison itself (no isac; a few seconds): every mutation of the records is reported.
if(Python3_Interpreter_FOUND)
  add_test(NAME golden_battery_self_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.py --self-test)
  set_tests_properties(golden_battery_self_test PROPERTIES LABELS golden TIMEOUT 120)
  # The paired test of the pooled front studies (scripts/mission_fronts.py --guesses): the
  # sign-flip p against brute force, its least values and ties, the signs, the level.
  add_test(NAME mission_front_paired_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fronts/paired_test_check.py)
  set_tests_properties(mission_front_paired_test PROPERTIES LABELS golden TIMEOUT 120)
endif()

# ---- The stand-in "real HSL" of ipopt_hsl_loading_test (issue 20) -----------------------------
# tests/standin_hsl/: a libhsl.so with MA27's routines under HSL's names (a dense LAPACK
# factorisation, no HSL code) that counts its calls. Built into its own folder of the build tree
# only, which the test puts on the library path of a child process; never installed.
if(TARGET ipopt_hsl_loading_test AND ISAC_LAPACK_LIBRARY)
  add_library(isac_test_standin_hsl SHARED standin_hsl/standin_hsl.cpp)
  set_target_properties(isac_test_standin_hsl PROPERTIES OUTPUT_NAME hsl
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/standin_hsl)
  target_link_libraries(isac_test_standin_hsl PRIVATE ${ISAC_LAPACK_LIBRARY})
  add_dependencies(ipopt_hsl_loading_test isac_test_standin_hsl)
  target_compile_definitions(ipopt_hsl_loading_test PRIVATE
    ISAC_STANDIN_HSL_DIR="${CMAKE_CURRENT_BINARY_DIR}/standin_hsl")
  target_link_libraries(ipopt_hsl_loading_test PRIVATE ${CMAKE_DL_LIBS})
endif()
