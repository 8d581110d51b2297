#pragma once
// Named physical parameters of a model, each with its unit, documentation and
// allowed range. Plants are built from a ParameterTable so that JSON overrides,
// model mismatch and the tuner all speak the same names.
#include <limits>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"

namespace syntune {

struct Parameter {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string description;
  double min = -std::numeric_limits<double>::infinity();  ///< inclusive
  double max = std::numeric_limits<double>::infinity();   ///< inclusive
};

class ParameterTable {
 public:
  ParameterTable() = default;
  explicit ParameterTable(std::vector<Parameter> parameters) : parameters_(std::move(parameters)) {}

  bool contains(const std::string& name) const;
  /// @throws InputError if the name is unknown.
  double get(const std::string& name) const;
  /// @throws InputError naming `context` if the name is unknown or the value out of range.
  void set(const std::string& name, double value, const Location& context);
  const std::vector<Parameter>& entries() const { return parameters_; }
  std::string names() const;  ///< comma-separated, for error messages

 private:
  const Parameter* find(const std::string& name) const;
  std::vector<Parameter> parameters_;
};

}  // namespace syntune
