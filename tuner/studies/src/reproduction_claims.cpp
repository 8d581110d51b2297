// The paper's claims: their texts and their verdicts from the checks (reproduction.hpp).
#include "reproduction_claims.hpp"

#include <algorithm>

#include "syntune/studies/reproduction.hpp"

namespace syntune::studies {

const std::vector<ClaimText>& claim_texts() {
  static const std::vector<ClaimText> claims{
      {"smoother", "AFINTSC gives a smoother (chattering-free) control signal than NTSMC"},
      {"robust", "AFINTSC is more robust than NTSMC as the disturbance size ζ grows"},
      {"it2_better",
       "An interval type-2 fuzzy µ tracks better than a type-1 µ under noise on the "
       "fuzzy inputs"},
      {"mu_matters", "The value of µ matters: a mistuned µ degrades the response"},
      {"finite_time", "The tracking error converges in finite time"}};
  return claims;
}

namespace reproduction_internal {

namespace {

// One claim: its checks' evidence and figures, and the verdict of the checks with the
// paper's gains (the tuned gains' checks are counted in the summary beside it).
ReproductionClaim decide_claim(const ClaimText& ct, const std::vector<CheckResult>& checks) {
  ReproductionClaim claim;
  claim.id = ct.id;
  claim.claim = ct.text;
  int held[2] = {0, 0}, failed[2] = {0, 0}, undecided[2] = {0, 0};
  for (const CheckResult& c : checks) {
    if (c.claim != ct.id) continue;
    claim.evidence.push_back(c.evidence);
    if (std::find(claim.figures.begin(), claim.figures.end(), c.figure) == claim.figures.end()) {
      claim.figures.push_back(c.figure);
    }
    held[c.tuned] += c.verdict == 1;
    failed[c.tuned] += c.verdict == 0;
    undecided[c.tuned] += c.verdict < 0;
  }
  // The verdict is the paper's claim under the paper's settings: its printed gains. The
  // tuned gains' checks are reported beside it.
  const auto count = [&](int k, const std::string& what) {
    const int n = held[k] + failed[k];
    const std::string open =
        undecided[k] > 0 ? " (" + std::to_string(undecided[k]) + " not decided)" : "";
    if (n == 0) return "no check with " + what + open;
    return std::to_string(held[k]) + " of " + std::to_string(n) + " checks hold with " + what +
           open;
  };
  const std::string counts =
      count(0, "the paper's gains") + "; " + count(1, "syntune's tuned gains");
  if (ct.id == "finite_time") {
    claim.verdict = ClaimVerdict::cannot_be_checked;
    claim.summary =
        "A simulation can only show that |e| enters its band and stays there (" + counts +
        "); it cannot prove finite-time arithmetic, and near e = 0 the linear term of the "
        "manifold dominates (all αi > 1), so the last approach is asymptotic, not finite-time "
        "(errata notes).";
  } else if (held[0] + failed[0] == 0) {
    claim.verdict = ClaimVerdict::cannot_be_checked;
    claim.summary = "no check with the paper's gains could be decided (" + counts + ").";
  } else if (failed[0] == 0) {
    claim.verdict = ClaimVerdict::holds;
    claim.summary = counts + ".";
  } else {
    claim.verdict = ClaimVerdict::does_not_hold;
    claim.summary = counts + ".";
  }
  return claim;
}

}  // namespace

std::vector<ReproductionClaim> decide_claims(const std::vector<CheckResult>& checks) {
  std::vector<ReproductionClaim> claims;
  for (const ClaimText& ct : claim_texts()) claims.push_back(decide_claim(ct, checks));
  return claims;
}

}  // namespace reproduction_internal

}  // namespace syntune::studies
