#pragma once
// Why a search stopped, as a value (Ceres' TerminationType is the model): a kind, which
// code tests, and the text a report prints, made from the kind at the edge.
//
//   kind          text()                      who decided
//   budget        "budget"                    the search: its evaluation budget is spent
//   deadline      "deadline"                  the search: the job's time limit passed
//   interrupted   "interrupted"               the search: the stop flag (Ctrl-C) was set
//   error         "error: <what>"             the search: the objective or an observer threw
//   converged     "xtol reached", "converged" the algorithm: its own tolerance
//   limit         "iteration limit", …        the algorithm: its own iteration limit
//   failed        "NLopt failure: …", "start failed", "Ceres failure: …"
//   skipped       "nothing left to continue with"  the portfolio did not run it
#include <atomic>
#include <chrono>
#include <optional>
#include <string>

namespace syntune::optimisers {

/// A search's own reason to stop before its algorithm says so (while it runs).
enum class OwnStop { none, budget, deadline, interrupted, error };

/// The two stops from outside, as every search, polish and evaluator reads them: interrupted
/// once the stop flag is set, else deadline once the deadline has passed, else none (either
/// may be absent).
OwnStop outside_stop(const std::atomic<bool>* stop,
                     const std::optional<std::chrono::steady_clock::time_point>& deadline);

struct StopReason {
  enum class Kind { none, budget, deadline, interrupted, error, converged, limit, failed, skipped };

  Kind kind = Kind::none;
  std::string detail;  ///< the error, or the algorithm's words for converged/limit/failed/skipped

  static StopReason own(OwnStop stop, const std::string& error = "");
  static StopReason of(Kind kind, std::string detail = "") { return {kind, std::move(detail)}; }

  /// The words of the table above (empty for none).
  std::string text() const;
  /// Cut short from outside (the stop flag or the deadline): the result is the best so far
  /// rather than where the search would end.
  bool from_outside() const { return kind == Kind::interrupted || kind == Kind::deadline; }

  friend bool operator==(const StopReason&, const StopReason&) = default;
};

}  // namespace syntune::optimisers
