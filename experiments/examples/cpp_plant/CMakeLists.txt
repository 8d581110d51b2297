# An outside project that uses an INSTALLED syntune: a plant written in C++ (a DC motor with
# Coulomb friction), registered beside the built-in plants and tuned by the library's
# tuning job, exactly as `syntune tune` tunes a built-in plant.
#
#   cmake --install build/release --prefix /opt/syntune
#   cmake -S experiments/examples/cpp_plant -B /tmp/cpp_plant -DCMAKE_PREFIX_PATH=/opt/syntune
#   cmake --build /tmp/cpp_plant && /tmp/cpp_plant/tune_dc_motor /tmp/cpp_plant/out
cmake_minimum_required(VERSION 3.25)
project(syntune_cpp_plant_example LANGUAGES CXX)

find_package(syntune 0.1 REQUIRED)

add_executable(tune_dc_motor main.cpp dc_motor.cpp)
target_compile_features(tune_dc_motor PRIVATE cxx_std_20)
target_link_libraries(tune_dc_motor PRIVATE syntune::tuner)
