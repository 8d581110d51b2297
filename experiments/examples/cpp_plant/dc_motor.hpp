#pragma once
// A DC motor driving an inertia against viscous and Coulomb friction: the example of a plant
// written in C++ outside syntune's tree.
//
//   J·θ̈ = τ − b·θ̇ − τ_c·tanh(θ̇/ω_s) + J·d                      [N·m]
//
// State x = (θ, ω) [rad, rad/s]; input τ, the motor torque [N·m]; output θ, relative degree
// 2; d an acceleration disturbance [rad/s²]. The Coulomb friction τ_c·sign(ω) is smoothed
// over |ω| ≲ ω_s so the dynamics stay Lipschitz. Normal form θ̈ = f + B·τ + d with
// f = −(b·ω + τ_c·tanh(ω/ω_s))/J and B = 1/J.
#include "syntune/core/plant.hpp"
#include "syntune/plants/plant_registry.hpp"

namespace example {

class DcMotor final : public syntune::Plant {
 public:
  explicit DcMotor(const syntune::ParameterTable& parameters);
  static syntune::ParameterTable default_parameters();
  /// Registered as plant type "dc_motor".
  static syntune::PlantFactory factory();

  std::string_view type_name() const override { return "dc_motor"; }
  void dynamics(double t, const syntune::StateVector& x, const syntune::ChannelVector& u,
                const syntune::ChannelVector& d, syntune::StateVector& xdot) const override;
  void output_derivatives(const syntune::StateVector& x,
                          syntune::OutputDerivatives& y) const override;
  void normal_form(double t, const syntune::StateVector& x, syntune::NormalForm& nf) const override;

 private:
  double friction(double omega) const;
  double J_, b_, tau_c_, omega_s_;
};

}  // namespace example
