#pragma once
// The plant interface: true dynamics for the integrator and the controller's model in
// normal form.
//
//   true dynamics:   ẋ = F(t, x, u, d)                      (integrated by the simulator)
//   normal form:     y_j^(n_j) = f_j(x) + Σ_k B_jk(x)·u_k + d_j,   j = 1..m, B square
//   inverse map:     u = B(x)⁻¹·(v − f(x))                   (v: demanded y^(n))
//
// A Plant is a const object: it holds parameters, never run state, so one instance
// serves any number of simultaneous simulations. A controller's model is a second
// Plant of the same type built from nominal parameters; the true plant may differ
// (model mismatch). d enters each channel's highest derivative (the d of eq. (3)).
#include <array>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "syntune/core/parameters.hpp"
#include "syntune/core/types.hpp"

namespace syntune {

/// y_j^(k) for k = 0..n_j − 1 of every channel j, computed from a state.
struct OutputDerivatives {
  std::array<std::array<double, kMaxOrder>, kMaxChannels> y{};
};

/// f(x) and B(x) of the normal form.
struct NormalForm {
  ChannelVector f;
  ChannelMatrix B;
};

/// What the simulator checks and enforces.
struct PlantLimits {
  /// |x_i| beyond state_bound[i] stops the run as diverged.
  StateVector state_bound;
  /// Actuator saturation: the applied u_j is clamped to [input_min_j, input_max_j].
  ChannelVector input_min, input_max;
  /// |u_j| demanded by the controller beyond this stops the run as diverged.
  double input_hard_bound = 1e9;
};

/// Names and dimensions of a plant.
struct PlantShape {
  std::vector<std::string> state_names;
  std::vector<std::string> input_names;   ///< one per channel
  std::vector<std::string> output_names;  ///< one per channel
  std::vector<int> channel_orders;        ///< relative degree n_j of each channel
  /// The unit of each output and input ("rad", "N·m", "m", "V"), for axis labels; empty
  /// (or shorter than the names) where the plant does not say.
  std::vector<std::string> output_units{}, input_units{};

  /// Output (input) j's unit, or "" when unknown.
  std::string output_unit(std::size_t j) const {
    return j < output_units.size() ? output_units[j] : std::string();
  }
  std::string input_unit(std::size_t j) const {
    return j < input_units.size() ? input_units[j] : std::string();
  }
};

class Plant {
 public:
  virtual ~Plant() = default;

  virtual std::string_view type_name() const = 0;
  const PlantShape& shape() const { return shape_; }
  int state_dim() const { return static_cast<int>(shape_.state_names.size()); }
  int channel_count() const { return static_cast<int>(shape_.channel_orders.size()); }
  int channel_order(int j) const { return shape_.channel_orders[j]; }
  const ParameterTable& parameters() const { return parameters_; }
  /// Default limits (divergence bounds, actuator range); experiments may override them.
  virtual PlantLimits default_limits() const;

  /// True dynamics ẋ = F(t, x, u, d).
  virtual void dynamics(double t, const StateVector& x, const ChannelVector& u,
                        const ChannelVector& d, StateVector& xdot) const = 0;
  /// y_j^(0..n_j−1) from a state.
  virtual void output_derivatives(const StateVector& x, OutputDerivatives& y) const = 0;
  /// f(t, x), B(t, x) (t for time-varying models).
  virtual void normal_form(double t, const StateVector& x, NormalForm& nf) const = 0;
  /// u from the demanded highest derivatives v. Default: B⁻¹(v − f) by LU with partial
  /// pivoting. Plants override it where a closed form is cheaper or where B depends
  /// on the sign of u (two valve branches).
  virtual void inverse_input(double t, const StateVector& x, const ChannelVector& v,
                             ChannelVector& u) const;

  /// Physical events this plant counts (end stops, cavitation, …); empty by default.
  virtual std::span<const std::string_view> event_names() const { return {}; }
  /// Called by the simulator after every sample interval: enforces hard physical
  /// constraints on x (e.g. a piston at its end stop) and adds 1 to event_counts[k]
  /// for each event k active in this sample. Default: no constraints.
  virtual void enforce_constraints(StateVector& x, long* event_counts) const;

 protected:
  Plant(PlantShape shape, ParameterTable parameters)
      : shape_(std::move(shape)), parameters_(std::move(parameters)) {}

 private:
  PlantShape shape_;
  ParameterTable parameters_;
};

}  // namespace syntune
