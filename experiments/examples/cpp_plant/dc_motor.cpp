#include "dc_motor.hpp"

#include <cmath>
#include <memory>

namespace example {

syntune::ParameterTable DcMotor::default_parameters() {
  return syntune::ParameterTable({
      {"J", 0.01, "kg m^2", "rotor and load inertia", 1e-6, 1e3},
      {"b", 0.02, "N m s/rad", "viscous friction", 0.0, 1e3},
      {"tau_c", 0.05, "N m", "Coulomb friction torque", 0.0, 1e3},
      {"omega_s", 0.05, "rad/s", "speed over which the Coulomb friction changes sign", 1e-6, 1e3},
  });
}

syntune::PlantFactory DcMotor::factory() {
  syntune::PlantFactory f;
  f.type = "dc_motor";
  f.description = "DC motor, J theta'' = tau - b theta' - tau_c tanh(theta'/omega_s)";
  f.default_parameters = &DcMotor::default_parameters;
  f.make = [](const syntune::ParameterTable& p) { return std::make_unique<DcMotor>(p); };
  f.default_initial_state = syntune::StateVector::Zero(2);
  return f;
}

DcMotor::DcMotor(const syntune::ParameterTable& p)
    : Plant(syntune::PlantShape{{"theta", "omega"}, {"tau"}, {"theta"}, {2}}, p),
      J_(p.get("J")),
      b_(p.get("b")),
      tau_c_(p.get("tau_c")),
      omega_s_(p.get("omega_s")) {}

double DcMotor::friction(double omega) const {
  return b_ * omega + tau_c_ * std::tanh(omega / omega_s_);
}

void DcMotor::dynamics(double, const syntune::StateVector& x, const syntune::ChannelVector& u,
                       const syntune::ChannelVector& d, syntune::StateVector& xdot) const {
  xdot.resize(2);
  xdot[0] = x[1];
  xdot[1] = (u[0] - friction(x[1])) / J_ + d[0];
}

void DcMotor::output_derivatives(const syntune::StateVector& x,
                                 syntune::OutputDerivatives& y) const {
  y.y[0][0] = x[0];
  y.y[0][1] = x[1];
}

void DcMotor::normal_form(double, const syntune::StateVector& x, syntune::NormalForm& nf) const {
  nf.f.resize(1);
  nf.B.resize(1, 1);
  nf.f[0] = -friction(x[1]) / J_;
  nf.B(0, 0) = 1.0 / J_;
}

}  // namespace example
