#include "syntune/plants/robot2dof.hpp"

#include <cmath>

namespace syntune {

ParameterTable Robot2Dof::default_parameters() {
  return ParameterTable({
      {"m1", 0.5, "kg", "mass at the end of link 1", 1e-6, 1e6},
      {"m2", 0.8, "kg", "mass at the end of link 2", 1e-6, 1e6},
      {"L1", 1.0, "m", "length of link 1", 1e-6, 1e3},
      {"L2", 0.8, "m", "length of link 2", 1e-6, 1e3},
      {"g", 9.81, "m/s^2", "gravitational acceleration", 0.0, 100.0},
  });
}

PlantFactory Robot2Dof::factory() {
  PlantFactory f;
  f.type = "robot2dof";
  f.description = "two-link planar arm, point masses (paper eq. (22)-(23), Table 2)";
  f.default_parameters = &Robot2Dof::default_parameters;
  f.make = [](const ParameterTable& p) { return std::make_unique<Robot2Dof>(p); };
  f.default_initial_state = StateVector(4);
  f.default_initial_state << 0.6, 0.2, 0.0, 0.0;
  return f;
}

Robot2Dof::Robot2Dof(const ParameterTable& p)
    : Plant(PlantShape{{"theta1", "theta2", "theta1_dot", "theta2_dot"},
                       {"tau1", "tau2"},
                       {"theta1", "theta2"},
                       {2, 2},
                       {"rad", "rad"},
                       {"N·m", "N·m"}},
            p),
      m1_(p.get("m1")),
      m2_(p.get("m2")),
      L1_(p.get("L1")),
      L2_(p.get("L2")),
      g_(p.get("g")) {}

PlantLimits Robot2Dof::default_limits() const {
  PlantLimits limits = Plant::default_limits();
  // Divergence bounds, not physical stops: 1000 rad, 1e4 rad/s, 1e6 N·m.
  limits.state_bound << 1e3, 1e3, 1e4, 1e4;
  limits.input_hard_bound = 1e6;
  return limits;
}

Robot2Dof::Terms Robot2Dof::terms(const StateVector& x) const {
  const double s1 = std::sin(x[0]), c1 = std::cos(x[0]);
  const double s2 = std::sin(x[1]), c2 = std::cos(x[1]);
  const double c12 = c1 * c2 - s1 * s2;  // cos(θ1 + θ2)
  const double w1 = x[2], w2 = x[3];
  const double m2l1l2 = m2_ * L1_ * L2_;
  const double m2l2l2 = m2_ * L2_ * L2_;
  Terms T;
  T.D11 = (m1_ + m2_) * L1_ * L1_ + m2l2l2 + 2.0 * m2l1l2 * c2;
  T.D12 = m2l2l2 + m2l1l2 * c2;
  T.D22 = m2l2l2;
  T.h1 = -m2l1l2 * s2 * (w2 * w2 + 2.0 * w1 * w2) + g_ * ((m1_ + m2_) * L1_ * c1 + m2_ * L2_ * c12);
  T.h2 = m2l1l2 * s2 * w1 * w1 + g_ * m2_ * L2_ * c12;
  return T;
}

void Robot2Dof::dynamics(double, const StateVector& x, const ChannelVector& u,
                         const ChannelVector& d, StateVector& xdot) const {
  const Terms T = terms(x);
  const double r1 = u[0] - T.h1, r2 = u[1] - T.h2;
  const double inv_det = 1.0 / (T.D11 * T.D22 - T.D12 * T.D12);
  xdot.resize(4);
  xdot[0] = x[2];
  xdot[1] = x[3];
  xdot[2] = (T.D22 * r1 - T.D12 * r2) * inv_det + d[0];
  xdot[3] = (T.D11 * r2 - T.D12 * r1) * inv_det + d[1];
}

void Robot2Dof::output_derivatives(const StateVector& x, OutputDerivatives& y) const {
  y.y[0][0] = x[0];
  y.y[0][1] = x[2];
  y.y[1][0] = x[1];
  y.y[1][1] = x[3];
}

void Robot2Dof::normal_form(double, const StateVector& x, NormalForm& nf) const {
  const Terms T = terms(x);
  const double inv_det = 1.0 / (T.D11 * T.D22 - T.D12 * T.D12);
  nf.B.resize(2, 2);
  nf.B << T.D22 * inv_det, -T.D12 * inv_det, -T.D12 * inv_det, T.D11 * inv_det;
  nf.f = -(nf.B * Eigen::Vector2d(T.h1, T.h2));
}

void Robot2Dof::inverse_input(double, const StateVector& x, const ChannelVector& v,
                              ChannelVector& u) const {
  const Terms T = terms(x);
  u.resize(2);
  u[0] = T.D11 * v[0] + T.D12 * v[1] + T.h1;
  u[1] = T.D12 * v[0] + T.D22 * v[1] + T.h2;
}

double Robot2Dof::energy(const StateVector& x) const {
  const Terms T = terms(x);
  const double w1 = x[2], w2 = x[3];
  const double kinetic = 0.5 * (T.D11 * w1 * w1 + 2.0 * T.D12 * w1 * w2 + T.D22 * w2 * w2);
  const double potential =
      (m1_ + m2_) * g_ * L1_ * std::sin(x[0]) + m2_ * g_ * L2_ * std::sin(x[0] + x[1]);
  return kinetic + potential;
}

}  // namespace syntune
