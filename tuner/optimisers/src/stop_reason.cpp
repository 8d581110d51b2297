#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::tuner {

std::string to_string(OwnStop stop, const std::string& error) {
  switch (stop) {
    case OwnStop::budget:
      return "budget";
    case OwnStop::deadline:
      return "deadline";
    case OwnStop::interrupted:
      return "interrupted";
    case OwnStop::error:
      return "error: " + error;
    case OwnStop::none:
      break;
  }
  return {};
}

bool stopped_from_outside(const std::string& stop_reason) {
  return stop_reason == to_string(OwnStop::interrupted) ||
         stop_reason == to_string(OwnStop::deadline);
}

}  // namespace syntune::tuner
