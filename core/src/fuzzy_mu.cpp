#include "syntune/core/controllers/fuzzy_mu.hpp"

#include "syntune/core/errors.hpp"

namespace syntune {

FuzzyMu::FuzzyMu(std::shared_ptr<const FuzzySystem> system) : system_(std::move(system)) {
  if (!system_) throw InputError("mu: a fuzzy system is required");
  if (!(system_->output_min() > 0.0)) {
    throw InputError("mu: every consequent and the fallback must be > 0 (mu must stay positive)");
  }
}

}  // namespace syntune
