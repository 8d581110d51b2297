#pragma once
// Internal to syntune::studies: a decided check of a reproduction and the claims' verdicts
// drawn from the checks (reproduction.hpp explains the rules; not a public header).
#include <string>
#include <vector>

#include "syntune/studies/reproduction_report.hpp"

namespace syntune::studies::reproduction_internal {

/// One check of one reproduction file, with the paper's or the tuned gains.
struct CheckResult {
  std::string claim, evidence, figure;
  int verdict = -1;  ///< 1 holds, 0 does not hold, -1 undecided
  bool tuned = false;
  std::string sweep;  ///< the choice a sensitivity check varies; empty for a deciding check
};

/// Every claim of claim_texts(), in order, with its evidence and both verdicts from
/// `checks`, and the paper's numbers counted in the `sections` its checks come from.
std::vector<ReproductionClaim> decide_claims(const std::vector<CheckResult>& checks,
                                             const std::vector<ReproductionSection>& sections);

}  // namespace syntune::studies::reproduction_internal
