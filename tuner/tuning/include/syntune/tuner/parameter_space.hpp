#pragma once
// The values a tuning job may move, as paths into the resolved experiment document,
// and the map between their physical values v and the optimisers' internal box z:
//
//   linear:  z = v                       z ∈ [min, max]
//   log:     z = log10(v)                z ∈ [log10 min, log10 max], min > 0
//
// A path with a trailing index addresses one entry ("controller.c2[1]": channel 2); a
// gain that the resolved document holds as one number for every channel is first
// expanded to one entry per channel. A path without an index over an array sets every
// entry (the value is shared by all channels). Only controller values are tuned: the
// plants and scenarios of a job are built once and shared by every candidate.
//
// Constraints that are not boxes (σ_lo ≤ σ_hi, set ordering S < M < B, c_n > 0, the α
// chain in (1, 2) for n ≥ 3) are not reparametrised: a candidate that violates one is
// refused by the loader, and the objective gives it the failed cost 2P (a penalty, see
// cost.hpp), counted as `failed`. The default spaces keep them by construction (each
// set moves only its upper σ, from its lower σ up).
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/errors.hpp"
#include "syntune/optimisers/objective.hpp"
#include "syntune/tuner/document_path.hpp"

namespace syntune::tuner {

enum class ParameterScale { linear, log };

struct TunedParameter {
  std::string path;  ///< as written, e.g. "controller.c2[1]"
  double min = 0.0;
  double max = 0.0;
  ParameterScale scale = ParameterScale::linear;
  double start = 0.0;  ///< physical value; from the document unless given
};

class ParameterSpace {
 public:
  ParameterSpace() = default;
  /// Checks every path against `resolved` (the resolved experiment document, which it
  /// may expand: per-channel gains held as one number become arrays of `channels`).
  /// @throws InputError naming `where` + "parameters[i]" and the nearest valid paths.
  ParameterSpace(std::vector<TunedParameter> parameters, nlohmann::json& resolved, int channels,
                 const std::string& where);

  std::size_t size() const { return parameters_.size(); }
  const std::vector<TunedParameter>& parameters() const { return parameters_; }
  const optimisers::Box& box() const { return box_; }

  double to_internal(std::size_t i, double value) const;
  /// The physical value of coordinate z. A log scale does not round-trip in doubles
  /// (10^log10(0.003) is 0.0030000000000000009), so a coordinate that is the internal form
  /// of an exact point (the start, a warm start: add_exact_point) maps back to that point's
  /// value: the start is evaluated in one form only, by the searches and the report alike.
  double to_physical(std::size_t i, double z) const;
  /// Makes to_physical(to_internal(values)) == values exactly (see to_physical).
  void add_exact_point(const std::vector<double>& values);
  std::vector<double> to_internal(const std::vector<double>& values) const;
  std::vector<double> to_physical(std::span<const double> z) const;
  std::vector<double> start_values() const;

  /// Writes the physical values of z into `document` (a copy of the resolved one).
  void apply(std::span<const double> z, nlohmann::json& document) const;
  void apply_values(const std::vector<double>& values, nlohmann::json& document) const;

 private:
  std::vector<TunedParameter> parameters_;
  std::vector<DocumentPath> paths_;
  optimisers::Box box_;
  /// Per coordinate of a log-scaled parameter: (internal, physical) pairs of exact points.
  std::vector<std::vector<std::pair<double, double>>> exact_;
};

/// Each law's documented default space over `resolved` (see README "Default spaces").
/// @throws InputError if the law has none.
std::vector<TunedParameter> default_parameters(const nlohmann::json& resolved,
                                               const Location& where);

const char* to_string(ParameterScale s);

}  // namespace syntune::tuner
