# libFuzzer targets for the loaders and the expression-plant parser (-DSYNTUNE_FUZZ=ON,
# clang only). .ci/fuzz configures build/fuzz, builds `syntune_fuzzers`, seeds a corpus
# from experiments/ and runs each target for a bounded time.
#
# The targets are built with -fsanitize=fuzzer,address,undefined. The libraries they
# exercise get the coverage instrumentation (fuzzer-no-link) and the same sanitizers,
# and pass the sanitizer runtimes on to whatever links them, so the rest of a fuzz build
# (tests, CLI) still links.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SYNTUNE_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
check_cxx_source_compiles([=[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]=] SYNTUNE_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(NOT SYNTUNE_HAVE_LIBFUZZER)
  message(FATAL_ERROR "clang cannot link -fsanitize=fuzzer,address,undefined: the fuzzer "
                      "runtime is missing (Debian: apt-get install libclang-rt-14-dev)")
endif()

set(SYNTUNE_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                            -fno-omit-frame-pointer -g)
foreach(lib syntune_core syntune_io syntune_plants syntune_experiment syntune_optimisers syntune_tuner
    syntune_studies)
  target_compile_options(${lib} PRIVATE ${SYNTUNE_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link)
  target_link_options(${lib} INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined>)
endforeach()

# syntune_add_fuzzer(name library...): tests/fuzz/<name>.cpp as a libFuzzer program.
function(syntune_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  syntune_set_warnings(${name})
  target_compile_options(${name} PRIVATE ${SYNTUNE_FUZZ_SANITIZERS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(${name} PRIVATE SYNTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(syntune_fuzzers ${name})
endfunction()

add_custom_target(syntune_fuzzers)
syntune_add_fuzzer(fuzz_experiment syntune::experiment)
syntune_add_fuzzer(fuzz_tuning syntune::tuner)
target_compile_definitions(fuzz_tuning PRIVATE
  SYNTUNE_FUZZ_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/fuzz_tuning_files")
syntune_add_fuzzer(fuzz_gains syntune::tuner)
syntune_add_fuzzer(fuzz_expression syntune::plants)
syntune_add_fuzzer(fuzz_checkpoint syntune::tuner)
syntune_add_fuzzer(fuzz_comparison syntune::studies)
syntune_add_fuzzer(fuzz_reproduction syntune::studies)
