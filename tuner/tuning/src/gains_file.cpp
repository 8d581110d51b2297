#include "syntune/tuner/gains_file.hpp"

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/document_path.hpp"

namespace syntune::tuner {

using nlohmann::json;

std::string expression_plant_identity(const json& plant) {
  if (!plant.is_object() || plant.value("type", json()) != "expression") return {};
  json equations = json::array();
  if (plant.contains("channels") && plant["channels"].is_array()) {
    for (const json& c : plant["channels"]) {
      json e = json::object();
      for (const char* key : {"f", "b", "order", "output", "input", "states"}) {
        if (c.is_object() && c.contains(key)) e[key] = c[key];
      }
      equations.push_back(e);
    }
  }
  json names = json::array();
  if (plant.contains("parameters") && plant["parameters"].is_object()) {
    for (auto it = plant["parameters"].begin(); it != plant["parameters"].end(); ++it) {
      names.push_back(it.key());  // sorted: nlohmann's objects are
    }
  }
  return fnv1a64_hex(json{{"channels", equations}, {"parameters", names}}.dump());
}

void validate_gains(const json& gains, const std::string& source) {
  if (!gains.is_object()) throw InputError(Location(source, ""), "a gains file is a JSON object");
  if (!gains.contains("syntune_gains")) {
    throw InputError(Location(source, ""), "not a gains file (no 'syntune_gains' key)");
  }
  const json& v = gains["syntune_gains"];
  if (!v.is_number_integer() || v.get<long long>() != kGainsFormat) {
    throw InputError(
        Location(source, "syntune_gains"),
        excerpt(v.dump()) + ": this syntune reads gains format " + std::to_string(kGainsFormat),
        InputError::Form::equals);
  }
  for (const char* key : {"plant_type", "controller_type"}) {
    if (!gains.contains(key) || !gains[key].is_string())
      throw InputError(Location(source, key), "expected a string");
  }
  if (!gains.contains("channels") || !gains["channels"].is_number_integer()) {
    throw InputError(Location(source, "channels"), "expected an integer");
  }
  if (!gains.contains("controller") || !gains["controller"].is_object()) {
    throw InputError(Location(source, "controller"), "expected the controller section (an object)");
  }
  if (gains.contains("plant_equations") &&
      !(gains["plant_equations"].is_string() &&
        gains["plant_equations"].get<std::string>().size() == 16)) {
    throw InputError(Location(source, "plant_equations"), "expected 16 hex digits");
  }
  if (!gains["controller"].contains("type") ||
      gains["controller"]["type"] != gains["controller_type"]) {
    throw InputError(Location(source, "controller.type"), "differs from controller_type",
                     InputError::Form::phrase);
  }
}

json apply_gains(const json& experiment, const std::string& experiment_source, const json& gains,
                 const std::string& gains_source, const PlantRegistry& plants) {
  validate_gains(gains, gains_source);
  const Experiment base = load_experiment(experiment, experiment_source, plants);
  const std::string plant_type = base.resolved["plant"]["type"].get<std::string>();
  const std::string controller_type = base.resolved["controller"]["type"].get<std::string>();
  if (gains["plant_type"] != plant_type) {
    throw InputError(Location(gains_source, "plant_type"),
                     "'" + gains["plant_type"].get<std::string>() + "', but " + experiment_source +
                         " simulates plant '" + plant_type + "'",
                     InputError::Form::equals);
  }
  if (gains["controller_type"] != controller_type) {
    throw InputError(Location(gains_source, "controller_type"),
                     "'" + gains["controller_type"].get<std::string>() + "', but " +
                         experiment_source + " uses controller '" + controller_type + "'",
                     InputError::Form::equals);
  }
  if (gains.contains("plant_equations")) {
    const std::string ours = expression_plant_identity(base.resolved["plant"]);
    if (!ours.empty() && gains["plant_equations"] != ours) {
      throw InputError(Location(gains_source, "plant_equations"),
                       excerpt(gains["plant_equations"].dump()) +
                           ": the gains were tuned for "
                           "another expression plant; " +
                           experiment_source + "'s equations or parameter names differ (" + ours +
                           ")",
                       InputError::Form::equals);
    }
  }
  if (gains["channels"].get<long long>() != base.plant->channel_count()) {
    throw InputError(Location(gains_source, "channels"),
                     gains["channels"].dump() + ", but " + experiment_source + "'s plant has " +
                         std::to_string(base.plant->channel_count()),
                     InputError::Form::equals);
  }
  json out = experiment;
  out["controller"] = gains["controller"];
  return out;
}

std::vector<std::string> gains_edited_since_tuned(const json& gains) {
  std::vector<std::string> out;
  const json* list =
      gains.is_object() && gains.contains("parameters") ? &gains["parameters"] : nullptr;
  if (!list || !list->is_array() || !gains.contains("controller")) return out;
  const json section = {{"controller", gains["controller"]}};
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& p = (*list)[i];
    if (!p.is_object() || !p.contains("path") || !p["path"].is_string() || !p.contains("value") ||
        !p["value"].is_number())
      continue;
    const std::string path = p["path"].get<std::string>();
    const json* now = nullptr;
    try {
      now = DocumentPath::parse(path).find(section);
    } catch (const std::invalid_argument&) {
      continue;  // not a path of a tuning file: nothing recorded to compare with
    }
    if (now && now->is_number() && now->get<double>() == p["value"].get<double>()) continue;
    out.push_back(excerpt(path, 80) + " = " +
                  (now ? excerpt(now->dump(), 40) : std::string("absent")) + ", tuned " +
                  excerpt(p["value"].dump(), 40) + " (parameters[" + std::to_string(i) + "])");
  }
  return out;
}

}  // namespace syntune::tuner
