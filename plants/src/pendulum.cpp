#include "syntune/plants/pendulum.hpp"

#include <cmath>

namespace syntune {

ParameterTable Pendulum::default_parameters() {
  return ParameterTable({
      {"m", 1.0, "kg", "bob mass", 1e-6, 1e6},
      {"l", 0.5, "m", "rod length", 1e-6, 1e3},
      {"b", 0.1, "N m s/rad", "viscous damping", 0.0, 1e6},
      {"g", 9.81, "m/s^2", "gravitational acceleration", 0.0, 100.0},
  });
}

PlantFactory Pendulum::factory() {
  PlantFactory f;
  f.type = "pendulum";
  f.description = "simple pendulum, m l^2 theta'' + b theta' + m g l sin(theta) = tau";
  f.default_parameters = &Pendulum::default_parameters;
  f.make = [](const ParameterTable& p) { return std::make_unique<Pendulum>(p); };
  f.default_initial_state = StateVector::Constant(2, 0.0);
  f.default_initial_state[0] = 0.5;
  return f;
}

Pendulum::Pendulum(const ParameterTable& p)
    : Plant(PlantShape{{"theta", "theta_dot"}, {"tau"}, {"theta"}, {2}, {"rad"}, {"N·m"}}, p),
      m_(p.get("m")),
      l_(p.get("l")),
      b_(p.get("b")),
      g_(p.get("g")) {}

void Pendulum::dynamics(double, const StateVector& x, const ChannelVector& u,
                        const ChannelVector& d, StateVector& xdot) const {
  const double inertia = m_ * l_ * l_;
  xdot.resize(2);
  xdot[0] = x[1];
  xdot[1] = (u[0] - b_ * x[1] - m_ * g_ * l_ * std::sin(x[0])) / inertia + d[0];
}

void Pendulum::output_derivatives(const StateVector& x, OutputDerivatives& y) const {
  y.y[0][0] = x[0];
  y.y[0][1] = x[1];
}

void Pendulum::normal_form(double, const StateVector& x, NormalForm& nf) const {
  const double inertia = m_ * l_ * l_;
  nf.f.resize(1);
  nf.B.resize(1, 1);
  nf.f[0] = -(b_ * x[1] + m_ * g_ * l_ * std::sin(x[0])) / inertia;
  nf.B(0, 0) = 1.0 / inertia;
}

double Pendulum::energy(const StateVector& x) const {
  return 0.5 * m_ * l_ * l_ * x[1] * x[1] - m_ * g_ * l_ * std::cos(x[0]);
}

}  // namespace syntune
