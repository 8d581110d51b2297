#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::optimisers {

OwnStop outside_stop(const std::atomic<bool>* stop,
                     const std::optional<std::chrono::steady_clock::time_point>& deadline) {
  if (stop != nullptr && stop->load(std::memory_order_relaxed)) return OwnStop::interrupted;
  if (deadline && std::chrono::steady_clock::now() >= *deadline) return OwnStop::deadline;
  return OwnStop::none;
}

StopReason StopReason::own(OwnStop stop, const std::string& error) {
  switch (stop) {
    case OwnStop::budget:
      return of(Kind::budget);
    case OwnStop::deadline:
      return of(Kind::deadline);
    case OwnStop::interrupted:
      return of(Kind::interrupted);
    case OwnStop::error:
      return of(Kind::error, error);
    case OwnStop::none:
      break;
  }
  return {};
}

std::string StopReason::text() const {
  switch (kind) {
    case Kind::budget:
      return "budget";
    case Kind::deadline:
      return "deadline";
    case Kind::interrupted:
      return "interrupted";
    case Kind::error:
      return "error: " + detail;
    case Kind::none:
      return {};
    case Kind::converged:
    case Kind::limit:
    case Kind::failed:
    case Kind::skipped:
      break;
  }
  return detail;
}

}  // namespace syntune::optimisers
