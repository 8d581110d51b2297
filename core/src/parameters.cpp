#include "syntune/core/parameters.hpp"

#include <sstream>

#include "syntune/core/errors.hpp"

namespace syntune {

const Parameter* ParameterTable::find(const std::string& name) const {
  for (const Parameter& p : parameters_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

bool ParameterTable::contains(const std::string& name) const {
  return find(name) != nullptr;
}

double ParameterTable::get(const std::string& name) const {
  const Parameter* p = find(name);
  if (!p) throw InputError("unknown parameter '" + name + "' (known: " + names() + ")");
  return p->value;
}

void ParameterTable::set(const std::string& name, double value, const Location& context) {
  for (Parameter& p : parameters_) {
    if (p.name != name) continue;
    if (!(value >= p.min && value <= p.max)) {
      std::ostringstream os;
      os << value << " is outside the allowed range [" << p.min << ", " << p.max
         << "] of parameter '" << name << "' (" << p.unit << ")";
      throw InputError(context, os.str());
    }
    p.value = value;
    return;
  }
  throw InputError(context, "unknown parameter '" + name + "' (known: " + names() + ")");
}

std::string ParameterTable::names() const {
  std::string out;
  for (const Parameter& p : parameters_) out += (out.empty() ? "" : ", ") + p.name;
  return out;
}

}  // namespace syntune
