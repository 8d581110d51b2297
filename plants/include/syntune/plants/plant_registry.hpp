#pragma once
// Plants by type name, as experiment files name them ("plant.type").
//
// A registry is a plain value: the built-in one is immutable, and a program that has
// plants of its own copies it and adds them, then hands its registry to the loaders
// (load_experiment, tuner::load_tuning):
//
//   auto plants = std::make_shared<PlantRegistry>(PlantRegistry::builtin());
//   plants->add(MyMotor::factory());
//
// (experiments/examples/cpp_plant is such a program.) Adding a built-in C++ plant: write
// one class deriving from syntune::Plant (header comment with its equations and units),
// give it a static factory() returning a PlantFactory, and add one line
// `registry.add(MyPlant::factory());` in plants/src/plant_registry.cpp.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "syntune/core/parameters.hpp"
#include "syntune/core/plant.hpp"

namespace syntune {

struct PlantFactory {
  std::string type;
  std::string description;
  std::function<ParameterTable()> default_parameters;
  std::function<std::unique_ptr<Plant>(const ParameterTable&)> make;
  /// Default initial state for the default parameters.
  StateVector default_initial_state;
  /// Optional: default initial state for given parameters (when the state size or its
  /// equilibrium depends on them). Falls back to default_initial_state.
  std::function<StateVector(const ParameterTable&)> initial_state;
  /// Optional: a state with the given output derivatives y, ẏ, …, y^(n−1)
  /// (experiment key plant.initial_outputs).
  std::function<StateVector(const ParameterTable&, const std::vector<double>&)> state_from_outputs;
};

class PlantRegistry {
 public:
  /// The built-in plants.
  static const PlantRegistry& builtin();

  /// Adds a plant type. @throws std::invalid_argument if the type name is empty, is
  /// "expression" (the JSON plant) or is already registered, or if `make` or
  /// `default_parameters` is missing.
  void add(PlantFactory factory);
  bool contains(const std::string& type) const;
  /// @throws InputError naming the known types if `type` is unknown.
  const PlantFactory& find(const std::string& type) const;
  const std::vector<PlantFactory>& all() const { return factories_; }

 private:
  std::vector<PlantFactory> factories_;
};

}  // namespace syntune
