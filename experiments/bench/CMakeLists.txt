find_package(benchmark REQUIRED)
add_executable(syntune_bench bench_closed_loop.cpp)
target_link_libraries(syntune_bench PRIVATE syntune::experiment benchmark::benchmark)
target_compile_definitions(syntune_bench PRIVATE SYNTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
syntune_set_warnings(syntune_bench)
set_target_properties(syntune_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(syntune_bench_fuzzy bench_fuzzy.cpp)
target_link_libraries(syntune_bench_fuzzy PRIVATE syntune::core benchmark::benchmark)
syntune_set_warnings(syntune_bench_fuzzy)
set_target_properties(syntune_bench_fuzzy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

find_package(TBB 2021 REQUIRED)
add_executable(syntune_bench_tuner bench_tuner.cpp)
target_link_libraries(syntune_bench_tuner PRIVATE syntune::tuner TBB::tbb benchmark::benchmark)
target_compile_definitions(syntune_bench_tuner PRIVATE SYNTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
syntune_set_warnings(syntune_bench_tuner)
set_target_properties(syntune_bench_tuner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(syntune_compare_optimisers compare_optimisers.cpp)
target_link_libraries(syntune_compare_optimisers PRIVATE syntune::tuner TBB::tbb)
syntune_set_warnings(syntune_compare_optimisers)
set_target_properties(syntune_compare_optimisers PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                            ${PROJECT_BINARY_DIR})

add_executable(syntune_pareto_vs_sweep pareto_vs_sweep.cpp)
target_link_libraries(syntune_pareto_vs_sweep PRIVATE syntune::studies)
syntune_set_warnings(syntune_pareto_vs_sweep)
set_target_properties(syntune_pareto_vs_sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                         ${PROJECT_BINARY_DIR})
