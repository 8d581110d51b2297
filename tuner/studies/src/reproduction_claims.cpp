// The paper's claims: their texts and their verdicts from the checks (reproduction.hpp).
#include "reproduction_claims.hpp"

#include <algorithm>
#include <array>
#include <map>

#include "syntune/studies/reproduction.hpp"

namespace syntune::studies {

const std::vector<ClaimText>& claim_texts() {
  static const std::vector<ClaimText> claims{
      {"tracks", "Both controllers track the reference (Figs. 3, 10)"},
      {"accurate", "AFINTSC tracks more accurately than NTSMC (Tables 3, 7)"},
      {"faster", "AFINTSC converges faster than NTSMC"},
      {"less_energy", "NTSMC uses much more control energy than AFINTSC"},
      {"smoother", "AFINTSC gives a smoother (chattering-free) control signal than NTSMC"},
      {"robust", "AFINTSC is more robust than NTSMC as the disturbance size ζ grows"},
      {"non_singular",
       "The non-singular terminal synergetic law solves the singularity problem: no run of "
       "it breaks down"},
      {"it2_better",
       "An interval type-2 fuzzy µ tracks better than a type-1 µ under noise on the "
       "fuzzy inputs"},
      {"type2_faster", "The type-2 fuzzy µ converges faster than the type-1 µ (Fig. 8)"},
      {"it2_vs_manual", "The IT2 fuzzy µ tracks better than a well-chosen constant (manual) µ"},
      {"mu_matters", "The value of µ matters: a mistuned µ degrades the response"},
      {"printed_law",
       "The nth-order law as printed (eq. 15) makes the actuator track its reference"},
      {"finite_time", "The tracking error converges in finite time"}};
  return claims;
}

namespace reproduction_internal {

namespace {

// How the checks with one set of gains came out.
struct CheckCount {
  int held = 0, failed = 0, undecided = 0;

  // The rule of ReproductionClaim, the same for both sets of gains.
  ClaimVerdict verdict() const {
    if (held + failed == 0) return ClaimVerdict::cannot_be_checked;
    return failed == 0 ? ClaimVerdict::holds : ClaimVerdict::does_not_hold;
  }
  std::string text(const std::string& gains) const {
    const int n = held + failed;
    std::string t = gains + ": ";
    if (n == 0 && undecided == 0) return t + "no check";
    t += n == 0 ? "none decided" : std::to_string(held) + " of " + std::to_string(n) + " held";
    if (undecided > 0) t += ", " + std::to_string(undecided) + " not decided or inconclusive";
    return t;
  }
};

// One claim: its checks' evidence and figures, both verdicts, and the paper's numbers of
// the results it rests on.
ReproductionClaim decide_claim(const ClaimText& ct, const std::vector<CheckResult>& checks,
                               const std::vector<ReproductionSection>& sections) {
  ReproductionClaim claim;
  claim.id = ct.id;
  claim.claim = ct.text;
  CheckCount count[2];
  std::map<std::string, std::array<CheckCount, 2>>
      sweeps;  // by the choice a sensitivity check varies
  for (const CheckResult& c : checks) {
    if (c.claim != ct.id) continue;
    claim.evidence.push_back(c.evidence);
    if (std::find(claim.figures.begin(), claim.figures.end(), c.figure) == claim.figures.end()) {
      claim.figures.push_back(c.figure);
    }
    CheckCount& k = c.sweep.empty() ? count[c.tuned] : sweeps[c.sweep][c.tuned];
    k.held += c.verdict == 1;
    k.failed += c.verdict == 0;
    k.undecided += c.verdict < 0;
  }
  for (const ReproductionSection& s : sections) {
    if (std::find(claim.figures.begin(), claim.figures.end(), s.paper_ref) == claim.figures.end())
      continue;
    claim.paper_numbers += s.paper_numbers;
    claim.reproduced_numbers += s.reproduced_numbers;
  }
  std::string counts = count[0].text("paper's gains") + "; " + count[1].text("tuned gains") + ".";
  for (const auto& [choice, k] : sweeps) {
    counts += " The sweep over " + choice + " (not deciding): " + k[0].text("paper's gains") +
              "; " + k[1].text("tuned gains") + ".";
  }
  if (ct.id == "finite_time") {
    claim.summary = counts +
                    " A simulation only shows |e| entering its band and staying; near e = 0 "
                    "the manifold's linear term dominates (all αi > 1), so the last approach "
                    "is asymptotic (errata notes).";
    return claim;  // cannot be checked, with either set of gains
  }
  claim.verdict = count[0].verdict();
  claim.tuned_verdict = count[1].verdict();
  claim.summary = counts;
  return claim;
}

}  // namespace

std::vector<ReproductionClaim> decide_claims(const std::vector<CheckResult>& checks,
                                             const std::vector<ReproductionSection>& sections) {
  std::vector<ReproductionClaim> claims;
  for (const ClaimText& ct : claim_texts()) claims.push_back(decide_claim(ct, checks, sections));
  return claims;
}

}  // namespace reproduction_internal

}  // namespace syntune::studies
