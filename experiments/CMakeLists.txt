# experiments/: the `syntune` CLI, the benchmarks and the shipped experiment, tuning,
# comparison and reproduction files.

add_executable(syntune cli/main.cpp cli/fuzzy_commands.cpp cli/validate_command.cpp
               cli/compare_command.cpp cli/reproduce_command.cpp)
target_link_libraries(syntune PRIVATE syntune::studies CLI11::CLI11)
syntune_set_warnings(syntune)
# `syntune reproduce` finds experiments/paper/ of the source tree unless given --dir.
target_compile_definitions(syntune PRIVATE
  SYNTUNE_PAPER_DIR="${PROJECT_SOURCE_DIR}/experiments/paper")
set_target_properties(syntune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS syntune EXPORT syntuneTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SYNTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
