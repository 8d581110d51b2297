#include "syntune/tuner/trial_log.hpp"

#include <algorithm>

#include "syntune/optimisers/portfolio.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

void sort_trials(std::vector<Trial>& trials) {
  std::sort(trials.begin(), trials.end(), [](const Trial& a, const Trial& b) {
    const auto sa = a.search == Candidate::warm_start ? 0 : a.search + 1;
    const auto sb = b.search == Candidate::warm_start ? 0 : b.search + 1;
    return sa != sb ? sa < sb : a.sequence < b.sequence;
  });
}

}  // namespace syntune::tuner
