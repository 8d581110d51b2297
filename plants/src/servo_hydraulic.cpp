#include "syntune/plants/servo_hydraulic.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "syntune/core/errors.hpp"

namespace syntune {

namespace {
double signed_sqrt(double x) {
  return std::copysign(std::sqrt(std::abs(x)), x);
}
double root(double x) {
  return std::sqrt(std::max(0.0, x));
}

std::vector<std::string> state_names(int valve_order) {
  std::vector<std::string> s{"x", "x_dot", "p1", "p2", "F_ext"};
  if (valve_order >= 1) s.push_back("valve");
  if (valve_order >= 2) s.push_back("valve_dot");
  return s;
}
}  // namespace

ParameterTable ServoHydraulic::default_parameters() {
  return ParameterTable({
      {"M", 270.0, "kg", "moving mass (Table 6)", 1e-3, 1e7},
      {"b", 418.33, "N s/m", "viscous friction (Table 6)", 0.0, 1e8},
      {"A1", 8.04e-4, "m^2", "piston area, chamber 1 (Table 6)", 1e-8, 10.0},
      {"A2", 4.24e-4, "m^2", "piston area, chamber 2 (Table 6)", 1e-8, 10.0},
      {"v01", 2.13e-4, "m^3", "pipeline volume, chamber 1 (Table 6)", 1e-9, 10.0},
      {"v02", 1.07e-4, "m^3", "pipeline volume, chamber 2 (Table 6)", 1e-9, 10.0},
      {"Ps", 14e6, "Pa", "supply pressure (Table 6: 14 MPa)", 1.0, 1e9},
      {"Pa", 0.9e6, "Pa", "tank pressure (Table 6: 0.9 MPa)", 0.0, 1e9},
      {"L", 1.0, "m", "stroke (Table 6)", 1e-4, 100.0},
      {"beta_e", 7e8, "Pa", "effective bulk modulus (Table 6)", 1e5, 1e11},
      {"Cs", 3.021e-8, "m^3/(s sqrt(Pa) V)", "valve flow coefficient (notes: LUT rig)", 0.0, 1.0},
      {"Ki", 1.19e-12, "m^3/(s Pa)", "internal leakage (notes)", 0.0, 1e-3},
      {"KE1", 1.038e-13, "m^3/(s Pa)", "external leakage, chamber 1 (notes)", 0.0, 1e-3},
      {"KE2", 8.485e-13, "m^3/(s Pa)", "external leakage, chamber 2 (notes)", 0.0, 1e-3},
      {"p_min", 0.0, "Pa", "cavitation floor", 0.0, 1e9},
      {"p_max", 14e6, "Pa", "pressure ceiling (relief at supply)", 1.0, 1e10},
      {"u_max", 10.0, "V", "valve input range +-u_max (actuator limit)", 1e-6, 1e6},
      {"valve_order", 0, "-", "0: static valve, 1: first-order, 2: second-order spool", 0, 2},
      {"valve_tau", 0.005, "s", "first-order valve time constant", 1e-6, 10.0},
      {"valve_omega", 2 * 3.141592653589793 * 80, "rad/s", "second-order valve natural frequency",
       1e-3, 1e6},
      {"valve_zeta", 0.7, "-", "second-order valve damping ratio", 0.0, 10.0},
  });
}

StateVector ServoHydraulic::state_from_outputs(const ParameterTable& p,
                                               const std::vector<double>& y) {
  if (y.size() != 3) throw InputError("servo_hydraulic: initial_outputs needs x, x_dot, x_ddot");
  const double M = p.get("M"), b = p.get("b"), A1 = p.get("A1"), A2 = p.get("A2");
  const double Ps = p.get("Ps"), Pa = p.get("Pa");
  const double r = (A1 / A2) * (A1 / A2);
  const double F = M * y[2] + b * y[1];  // A1·p1 − A2·p2
  double p1, p2;
  if (y[1] >= 0.0) {  // Ps − p1 = r·(p2 − Pa)
    p2 = (A1 * (Ps + r * Pa) - F) / (A1 * r + A2);
    p1 = Ps - r * (p2 - Pa);
  } else {  // p1 − Pa = r·(Ps − p2)
    p2 = (A1 * (Pa + r * Ps) - F) / (A1 * r + A2);
    p1 = Pa + r * (Ps - p2);
  }
  const int valve = static_cast<int>(p.get("valve_order"));
  StateVector x = StateVector::Zero(5 + valve);  // external force and valve states at rest
  x[0] = y[0];
  x[1] = y[1];
  x[2] = p1;
  x[3] = p2;
  return x;
}

PlantFactory ServoHydraulic::factory() {
  PlantFactory f;
  f.type = "servo_hydraulic";
  f.description = "valve-controlled cylinder (paper eq. (24)-(31), Table 6, corrected chamber 2)";
  f.default_parameters = &ServoHydraulic::default_parameters;
  f.make = [](const ParameterTable& p) { return std::make_unique<ServoHydraulic>(p); };
  f.state_from_outputs = &ServoHydraulic::state_from_outputs;
  // the paper's X0 = (x, ẋ, ẍ) = (0.3, 0.78, 0)
  f.initial_state = [](const ParameterTable& p) { return state_from_outputs(p, {0.3, 0.78, 0.0}); };
  f.default_initial_state = f.initial_state(default_parameters());
  return f;
}

ServoHydraulic::ServoHydraulic(const ParameterTable& p)
    : Plant(
          PlantShape{
              state_names(static_cast<int>(p.get("valve_order"))), {"u"}, {"x"}, {3}, {"m"}, {"V"}},
          p),
      M_(p.get("M")),
      b_(p.get("b")),
      A1_(p.get("A1")),
      A2_(p.get("A2")),
      v01_(p.get("v01")),
      v02_(p.get("v02")),
      Ps_(p.get("Ps")),
      Pa_(p.get("Pa")),
      L_(p.get("L")),
      beta_(p.get("beta_e")),
      Cs_(p.get("Cs")),
      Ki_(p.get("Ki")),
      KE1_(p.get("KE1")),
      KE2_(p.get("KE2")),
      p_min_(p.get("p_min")),
      p_max_(p.get("p_max")),
      u_max_(p.get("u_max")),
      valve_order_(static_cast<int>(p.get("valve_order"))),
      valve_tau_(p.get("valve_tau")),
      valve_omega_(p.get("valve_omega")),
      valve_zeta_(p.get("valve_zeta")) {
  if (p.get("valve_order") != valve_order_) {
    throw InputError("servo_hydraulic: valve_order must be 0, 1 or 2");
  }
  if (!(p_min_ < p_max_)) throw InputError("servo_hydraulic: p_min must be below p_max");
  if (!(Pa_ < Ps_)) throw InputError("servo_hydraulic: Pa must be below Ps");
}

PlantLimits ServoHydraulic::default_limits() const {
  PlantLimits limits = Plant::default_limits();
  limits.input_min[0] = -u_max_;
  limits.input_max[0] = u_max_;
  limits.input_hard_bound = 1e9;
  for (int i = 0; i < state_dim(); ++i) limits.state_bound[i] = 1e12;
  limits.state_bound[1] = 1e3;  // m/s: divergence
  return limits;
}

void ServoHydraulic::dynamics(double, const StateVector& x, const ChannelVector& u,
                              const ChannelVector& d, StateVector& xdot) const {
  const double pos = x[0], vel = x[1], p1 = x[2], p2 = x[3], Fe = x[4];
  const double uv = valve_order_ == 0 ? u[0] : x[5];
  const double V1 = std::max(A1_ * pos + v01_, 1e-3 * v01_);
  const double V2 = std::max(A2_ * (L_ - pos) + v02_, 1e-3 * v02_);
  const double Q1 = uv >= 0.0 ? Cs_ * uv * signed_sqrt(Ps_ - p1) : Cs_ * uv * signed_sqrt(p1 - Pa_);
  const double Q2 = uv >= 0.0 ? Cs_ * uv * signed_sqrt(p2 - Pa_) : Cs_ * uv * signed_sqrt(Ps_ - p2);
  const double QI = Ki_ * (p2 - p1), QE1 = KE1_ * (p1 - Pa_), QE2 = KE2_ * (p2 - Pa_);
  double dp1 = beta_ / V1 * (Q1 - A1_ * vel + QI - QE1);
  double dp2 = beta_ / V2 * (-Q2 + A2_ * vel - QI - QE2);
  // pressure bounds: no further motion past the floor or the ceiling
  if ((p1 <= p_min_ && dp1 < 0.0) || (p1 >= p_max_ && dp1 > 0.0)) dp1 = 0.0;
  if ((p2 <= p_min_ && dp2 < 0.0) || (p2 >= p_max_ && dp2 > 0.0)) dp2 = 0.0;
  double acc = (-b_ * vel + A1_ * p1 - A2_ * p2 - Fe) / M_;
  // end stops: held against a stop, the piston does not accelerate into it
  if ((pos <= 0.0 && vel <= 0.0 && acc < 0.0) || (pos >= L_ && vel >= 0.0 && acc > 0.0)) acc = 0.0;
  xdot.resize(state_dim());
  xdot[0] = vel;
  xdot[1] = acc;
  xdot[2] = dp1;
  xdot[3] = dp2;
  xdot[4] = -M_ * d[0];
  if (valve_order_ == 1) {
    xdot[5] = (u[0] - x[5]) / valve_tau_;
  } else if (valve_order_ == 2) {
    xdot[5] = x[6];
    xdot[6] = valve_omega_ * valve_omega_ * (u[0] - x[5]) - 2 * valve_zeta_ * valve_omega_ * x[6];
  }
}

void ServoHydraulic::output_derivatives(const StateVector& x, OutputDerivatives& y) const {
  y.y[0][0] = x[0];
  y.y[0][1] = x[1];
  y.y[0][2] = (-b_ * x[1] + A1_ * x[2] - A2_ * x[3] - x[4]) / M_;
}

ServoHydraulic::Jerk ServoHydraulic::jerk_terms(const StateVector& x) const {
  const double pos = x[0], vel = x[1], p1 = x[2], p2 = x[3];
  const double acc = (-b_ * vel + A1_ * p1 - A2_ * p2 - x[4]) / M_;
  const double V1 = std::max(A1_ * pos + v01_, 1e-3 * v01_);
  const double V2 = std::max(A2_ * (L_ - pos) + v02_, 1e-3 * v02_);
  const double QI = Ki_ * (p2 - p1), QE1 = KE1_ * (p1 - Pa_), QE2 = KE2_ * (p2 - Pa_);
  const double k1 = A1_ * beta_ / V1, k2 = A2_ * beta_ / V2;
  Jerk j;
  j.f = (-b_ * acc + k1 * (-A1_ * vel + QI - QE1) - k2 * (A2_ * vel - QI - QE2)) / M_;
  j.g_positive = Cs_ * (k1 * root(Ps_ - p1) + k2 * root(p2 - Pa_)) / M_;
  j.g_negative = Cs_ * (k1 * root(p1 - Pa_) + k2 * root(Ps_ - p2)) / M_;
  return j;
}

void ServoHydraulic::normal_form(double, const StateVector& x, NormalForm& nf) const {
  // B depends on the sign of u; report the u ≥ 0 branch (inverse_input picks the branch)
  const Jerk j = jerk_terms(x);
  nf.f.resize(1);
  nf.B.resize(1, 1);
  nf.f[0] = j.f;
  nf.B(0, 0) = j.g_positive;
}

void ServoHydraulic::inverse_input(double, const StateVector& x, const ChannelVector& v,
                                   ChannelVector& u) const {
  const Jerk j = jerk_terms(x);
  const double demand = v[0] - j.f;
  const double g = demand >= 0.0 ? j.g_positive : j.g_negative;
  u.resize(1);
  // g = 0 only with both orifices at zero pressure drop: no flow can be commanded
  u[0] = g > 0.0 ? demand / g : 0.0;
}

std::span<const std::string_view> ServoHydraulic::event_names() const {
  static constexpr std::array<std::string_view, 3> names = {"end_stop", "cavitation",
                                                            "pressure_ceiling"};
  return names;
}

void ServoHydraulic::enforce_constraints(StateVector& x, long* events) const {
  // past or at a stop and moving into it: clamp, and remove the velocity into the stop
  if (x[0] < 0.0 || (x[0] == 0.0 && x[1] < 0.0)) {
    x[0] = 0.0;
    x[1] = std::max(x[1], 0.0);
    ++events[0];
  } else if (x[0] > L_ || (x[0] == L_ && x[1] > 0.0)) {
    x[0] = L_;
    x[1] = std::min(x[1], 0.0);
    ++events[0];
  }
  bool cav = false, ceil = false;
  for (int i : {2, 3}) {
    if (x[i] < p_min_) {
      x[i] = p_min_;
      cav = true;
    } else if (x[i] > p_max_) {
      x[i] = p_max_;
      ceil = true;
    }
  }
  events[1] += cav;
  events[2] += ceil;
}

double ServoHydraulic::energy(const StateVector& x) const {
  const double V1 = A1_ * x[0] + v01_, V2 = A2_ * (L_ - x[0]) + v02_;
  return 0.5 * M_ * x[1] * x[1] - V1 * (x[2] + beta_) - V2 * (x[3] + beta_) + x[4] * x[0];
}

}  // namespace syntune
