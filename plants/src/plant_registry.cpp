#include "syntune/plants/plant_registry.hpp"

#include <stdexcept>

#include "syntune/core/errors.hpp"
#include "syntune/plants/integrator_chain.hpp"
#include "syntune/plants/pendulum.hpp"
#include "syntune/plants/robot2dof.hpp"
#include "syntune/plants/servo_hydraulic.hpp"

namespace syntune {

const PlantRegistry& PlantRegistry::builtin() {
  static const PlantRegistry registry = [] {
    PlantRegistry r;
    r.add(Robot2Dof::factory());
    r.add(ServoHydraulic::factory());
    r.add(IntegratorChain::factory());
    r.add(Pendulum::factory());
    return r;
  }();
  return registry;
}

void PlantRegistry::add(PlantFactory factory) {
  if (factory.type.empty() || factory.type == "expression" || contains(factory.type)) {
    throw std::invalid_argument("PlantRegistry::add: plant type '" + factory.type + "' is " +
                                (factory.type.empty() ? "empty" : "already taken"));
  }
  if (!factory.make || !factory.default_parameters) {
    throw std::invalid_argument("PlantRegistry::add: plant type '" + factory.type +
                                "' needs make and default_parameters");
  }
  factories_.push_back(std::move(factory));
}

bool PlantRegistry::contains(const std::string& type) const {
  for (const PlantFactory& f : factories_) {
    if (f.type == type) return true;
  }
  return false;
}

const PlantFactory& PlantRegistry::find(const std::string& type) const {
  std::string known;
  for (const PlantFactory& f : factories_) {
    if (f.type == type) return f;
    known += (known.empty() ? "" : ", ") + f.type;
  }
  throw InputError("unknown plant type '" + type + "' (known: " + known +
                   ", and expression: a plant whose equations the file gives)");
}

}  // namespace syntune
