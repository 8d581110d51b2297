find_package(GTest REQUIRED)
include(GoogleTest)

# syntune_add_test(name source...): one GoogleTest executable, registered with ctest.
function(syntune_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE syntune::experiment GTest::gtest_main)
  syntune_set_warnings(${name})
  target_compile_definitions(${name} PRIVATE
    SYNTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SYNTUNE_BINARY="$<TARGET_FILE:syntune>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

syntune_add_test(test_signals test_signals.cpp)
syntune_add_test(test_integrators test_integrators.cpp)
syntune_add_test(test_robot2dof test_robot2dof.cpp)
syntune_add_test(test_controllers test_controllers.cpp)
syntune_add_test(test_metrics test_metrics.cpp)
syntune_add_test(test_experiment_input test_experiment_input.cpp)
syntune_add_test(test_determinism test_determinism.cpp)
add_dependencies(test_experiment_input syntune)
syntune_add_test(test_type_reducers test_type_reducers.cpp)
syntune_add_test(test_fuzzy_system test_fuzzy_system.cpp)
syntune_add_test(test_afintsc test_afintsc.cpp)
syntune_add_test(test_hydraulic test_hydraulic.cpp)
syntune_add_test(test_nth_order test_nth_order.cpp)
syntune_add_test(test_expression_plant test_expression_plant.cpp)
syntune_add_test(test_optimisers test_optimisers.cpp)
target_link_libraries(test_optimisers PRIVATE syntune::tuner)
syntune_add_test(test_security test_security.cpp)
syntune_add_test(test_input_limits test_input_limits.cpp)
add_dependencies(test_input_limits syntune)
syntune_add_test(test_tuner test_tuner.cpp)
target_link_libraries(test_tuner PRIVATE syntune::tuner)
add_dependencies(test_tuner syntune)
add_dependencies(test_security syntune)
syntune_add_test(test_requirements test_requirements.cpp)
target_link_libraries(test_requirements PRIVATE syntune::tuner)
# Pareto fronts: hypervolume and knee, NSGA-II on ZDT1, the Pareto job and its loader.
syntune_add_test(test_pareto test_pareto.cpp)
target_link_libraries(test_pareto PRIVATE syntune::studies)
syntune_add_test(test_monte_carlo test_monte_carlo.cpp)
target_link_libraries(test_monte_carlo PRIVATE syntune::tuner)
syntune_add_test(test_tuning_plots test_tuning_plots.cpp)
target_link_libraries(test_tuning_plots PRIVATE syntune::tuner)
# syntune compare: the comparison library, the report writer (synthetic results) and the
# shipped comparison files in smoke mode.
syntune_add_test(test_compare test_compare.cpp)
target_link_libraries(test_compare PRIVATE syntune::studies)
add_dependencies(test_compare syntune)
# syntune reproduce: every experiments/paper/ file in smoke mode (the CI check), report.html
# parsed, the report writer on a synthetic report, the loader's errors.
syntune_add_test(test_reproduce test_reproduce.cpp)
target_link_libraries(test_reproduce PRIVATE syntune::studies)
add_dependencies(test_reproduce syntune)
# The JSON Schemas (experiments/schema/) against the loaders and `syntune validate`; the
# schemas are checked by python3-jsonschema (skipped where it is missing).
syntune_add_test(test_schemas test_schemas.cpp)
add_dependencies(test_schemas syntune)
# simulate's output folder (checked first, locked), metrics.json's trace hash, Ctrl-C,
# the cost estimate, and the fuzzy commands' finite output and µ keys.
syntune_add_test(test_reliability test_reliability.cpp)
add_dependencies(test_reliability syntune)
# The figures README.md shows (tests/golden/*.json): README still quotes each one, and the
# command it comes from still produces it, read from metrics.json, summary.json, gains.json
# or summary.csv, within the tolerance its file justifies.
syntune_add_test(test_golden test_golden.cpp)
add_dependencies(test_golden syntune)

# The code follows the checked-in .clang-format. CI (warnings as errors) must run this
# check, so a missing clang-format stops the configuration there instead of silently
# dropping the test; elsewhere it is a warning.
find_program(CLANG_FORMAT NAMES clang-format clang-format-14)
if(NOT CLANG_FORMAT)
  if(SYNTUNE_WARNINGS_AS_ERRORS)
    message(FATAL_ERROR "clang-format not found: the clang_format_check test cannot run. "
                        "Install it (bash .ci/install-deps) or configure with "
                        "SYNTUNE_WARNINGS_AS_ERRORS=OFF.")
  endif()
  message(WARNING "clang-format not found: the clang_format_check test is not registered")
else()
  file(GLOB_RECURSE SYNTUNE_FORMATTED_SOURCES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/core/*.hpp ${PROJECT_SOURCE_DIR}/core/*.cpp
       ${PROJECT_SOURCE_DIR}/plants/*.hpp ${PROJECT_SOURCE_DIR}/plants/*.cpp
       ${PROJECT_SOURCE_DIR}/experiments/*.hpp ${PROJECT_SOURCE_DIR}/experiments/*.cpp
       ${PROJECT_SOURCE_DIR}/tuner/*.hpp ${PROJECT_SOURCE_DIR}/tuner/*.cpp
       ${PROJECT_SOURCE_DIR}/tests/*.hpp ${PROJECT_SOURCE_DIR}/tests/*.cpp)
  add_test(NAME clang_format_check
           COMMAND ${CLANG_FORMAT} --dry-run --Werror ${SYNTUNE_FORMATTED_SOURCES})
endif()

# Stress: random gains from each law's whole allowed range on every plant.
# PlantRegistry values: a program's own plants through the loaders and a tuning spec.
syntune_add_test(test_plant_registry test_plant_registry.cpp)
target_link_libraries(test_plant_registry PRIVATE syntune::tuner)

syntune_add_test(test_stress test_stress.cpp)
target_link_libraries(test_stress PRIVATE syntune::tuner)  # the tuner's cost of each run
# Regression tests for what the fuzz targets found (tests/fuzz/).
syntune_add_test(test_fuzz_regressions test_fuzz_regressions.cpp)
target_link_libraries(test_fuzz_regressions PRIVATE syntune::tuner)

# libFuzzer targets for the loaders and the expression-plant parser (clang only; .ci/fuzz).
option(SYNTUNE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(SYNTUNE_FUZZ)
  add_subdirectory(fuzz)
endif()

# The layers, read off the includes (core < io < plants < experiment < optimisers < tuner
# < studies < experiments < tests): no file includes a header of a library above its own.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layers_check COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
                                   ${PROJECT_SOURCE_DIR})

# Every numeric bound of the experiment and tuning schemas, tried on the loader at the
# bound and just beyond it, in every shipped file (schema and loader must agree); skipped
# (exit 3) without python3-jsonschema. About 2900 probes, one `syntune validate` each, as many
# at once as there are cores; under the sanitizers (.ci/sanitize) each takes several times
# longer (439 s here with ASan and UBSan, 175 s without), hence the timeout.
add_test(NAME schema_bounds
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/schema_bounds.py $<TARGET_FILE:syntune>
                 ${PROJECT_SOURCE_DIR}/experiments/schema ${CMAKE_CURRENT_BINARY_DIR}/schema_bounds
                 ${PROJECT_SOURCE_DIR}/experiments)
set_tests_properties(schema_bounds PROPERTIES SKIP_RETURN_CODE 3 TIMEOUT 1200)

# tune, compare and reproduce --retune with --backend mpi under mpirun -np 3 (and a resume
# with 2 ranks) against the local runs.
if(SYNTUNE_MPI)
  add_test(NAME mpi_tune
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_tune.sh $<TARGET_FILE:syntune>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mpi_tune)
  set_tests_properties(mpi_tune PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # MpiObjective against its objective: answers, a worker's exception, a portfolio's path
  add_executable(test_mpi_objective test_mpi_objective.cpp)
  target_link_libraries(test_mpi_objective PRIVATE syntune::distributed GTest::gtest)
  syntune_set_warnings(test_mpi_objective)
  add_test(NAME mpi_objective
           COMMAND mpirun --allow-run-as-root --oversubscribe --bind-to none -np 3
                   $<TARGET_FILE:test_mpi_objective>)
  set_tests_properties(mpi_objective PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# The outside example project (experiments/examples/cpp_plant) built against this build
# INSTALLED into a fresh prefix, with find_package(syntune): it tunes a C++ plant through
# syntune::tuner and checks the tuned cost and the bit-for-bit replay of its gains.
option(SYNTUNE_TEST_INSTALLED_PACKAGE
       "Test the example project against this build, installed (off in sanitizer builds)" ON)
if(SYNTUNE_TEST_INSTALLED_PACKAGE)
  add_test(NAME installed_package_example
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_example.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/installed_example)
  set_tests_properties(installed_package_example PROPERTIES TIMEOUT 900)
endif()
