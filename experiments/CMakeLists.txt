# experiments/: the `syntune` CLI, the benchmarks and the shipped experiment, tuning,
# comparison and reproduction files.

# One file per command (cli/<name>_command.cpp), what they share in cli/cli_support.cpp.
add_executable(syntune cli/main.cpp cli/cli_support.cpp cli/simulate_command.cpp
               cli/tune_command.cpp cli/backend_option.cpp cli/fuzzy_commands.cpp cli/resolve_command.cpp
               cli/validate_command.cpp cli/compare_command.cpp cli/reproduce_command.cpp
               cli/plants_command.cpp cli/default_experiment_command.cpp)
target_link_libraries(syntune PRIVATE syntune::studies CLI11::CLI11)
if(SYNTUNE_MPI)  # tune --backend mpi
  target_link_libraries(syntune PRIVATE syntune::distributed)
  target_compile_definitions(syntune PRIVATE SYNTUNE_WITH_MPI=1)
endif()
syntune_set_warnings(syntune)
# `syntune reproduce` finds experiments/paper/ of the source tree unless given --dir.
target_compile_definitions(syntune PRIVATE
  SYNTUNE_PAPER_DIR="${PROJECT_SOURCE_DIR}/experiments/paper")
set_target_properties(syntune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS syntune EXPORT syntuneTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SYNTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
