#pragma once
// Why a search stopped on its own account, before its algorithm said so: the budget, the
// deadline, the stop flag (interrupted) or an exception in the objective or an observer.
// A search's stop_reason (nlopt_search.hpp) is to_string() of it, or else the algorithm's
// own reason ("xtol reached", "converged", …).
#include <string>

namespace syntune::tuner {

enum class OwnStop { none, budget, deadline, interrupted, error };

/// "budget", "deadline", "interrupted", "error: <error>"; empty for none.
std::string to_string(OwnStop stop, const std::string& error = "");

/// Whether a stop reason says the search was cut short from outside (the stop flag or the
/// deadline), so that its result is the best so far rather than where it would end.
bool stopped_from_outside(const std::string& stop_reason);

}  // namespace syntune::tuner
