#include "syntune/core/fuzzy/membership.hpp"

#include <algorithm>
#include <cmath>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

namespace {
double gauss(double x, double m, double sigma) {
  const double d = (x - m) / sigma;
  return std::exp(-0.5 * d * d);
}
// rising edge from a to b: 0 → 1 (a shoulder if a == b)
double rise(double x, double a, double b) {
  if (x >= b) return 1.0;
  if (x <= a) return 0.0;
  return (x - a) / (b - a);
}
double fall(double x, double c, double d) {
  if (x <= c) return 1.0;
  if (x >= d) return 0.0;
  return (d - x) / (d - c);
}
void check_height(double h, const Location& context) {
  require_in(h, Range{0.0, 1.0, true, false}, context, "height");
}
void check_ordered(const std::array<double, 4>& p, int n, const Location& context) {
  for (int i = 0; i < n; ++i) require_in(p[i], Range{}, context, "points");
  for (int i = 1; i < n; ++i) {
    if (p[i] < p[i - 1])
      throw InputError(context.key("points"), "must be non-decreasing", InputError::Form::phrase);
  }
  if (p[n - 1] <= p[0])
    throw InputError(context.key("points"), "must span a non-empty interval",
                     InputError::Form::phrase);
}
}  // namespace

Type1Membership Type1Membership::gaussian(double mean, double sigma, double height) {
  Type1Membership m;
  m.shape_ = MembershipShape::gaussian;
  m.p_ = {mean, sigma, 0, 0};
  m.height_ = height;
  return m;
}
Type1Membership Type1Membership::triangular(double a, double b, double c, double height) {
  Type1Membership m;
  m.shape_ = MembershipShape::triangular;
  m.p_ = {a, b, b, c};
  m.height_ = height;
  return m;
}
Type1Membership Type1Membership::trapezoidal(double a, double b, double c, double d,
                                             double height) {
  Type1Membership m;
  m.shape_ = MembershipShape::trapezoidal;
  m.p_ = {a, b, c, d};
  m.height_ = height;
  return m;
}

double Type1Membership::unit(double x) const {
  if (shape_ == MembershipShape::gaussian) return gauss(x, p_[0], p_[1]);
  return std::min(rise(x, p_[0], p_[1]), fall(x, p_[2], p_[3]));
}

double Type1Membership::operator()(double x) const {
  return height_ * unit(x);
}

IntervalMembership IntervalMembership::gaussian_uncertain_sigma(double mean, double sigma_lo,
                                                                double sigma_hi, double height,
                                                                const Location& context) {
  require_in(mean, Range{}, context, "mean");
  require_in(sigma_lo, Range::positive(), context, "sigma[0]");
  require_in(sigma_hi, Range::at_least(sigma_lo), context, "sigma[1]");
  check_height(height, context);
  IntervalMembership m;
  m.shape_ = IntervalShape::gaussian_uncertain_sigma;
  m.p_ = {mean, 0, 0, 0};
  m.sigma_lo_ = sigma_lo;
  m.sigma_hi_ = sigma_hi;
  m.half_inv_var_lo_ = 0.5 / (sigma_lo * sigma_lo);
  m.half_inv_var_hi_ = 0.5 / (sigma_hi * sigma_hi);
  m.height_ = height;
  return m;
}

IntervalMembership IntervalMembership::gaussian_uncertain_mean(double mean_lo, double mean_hi,
                                                               double sigma, double height,
                                                               const Location& context) {
  require_in(mean_lo, Range{}, context, "mean[0]");
  require_in(mean_hi, Range::at_least(mean_lo), context, "mean[1]");
  require_in(sigma, Range::positive(), context, "sigma");
  check_height(height, context);
  IntervalMembership m;
  m.shape_ = IntervalShape::gaussian_uncertain_mean;
  m.p_ = {mean_lo, mean_hi, 0, 0};
  m.sigma_lo_ = m.sigma_hi_ = sigma;
  m.height_ = height;
  return m;
}

namespace {
void check_lower(double scale, double lag_left, double lag_right, const Location& context) {
  require_in(scale, Range{0.0, 1.0, true, false}, context, "lower_scale");
  require_in(lag_left, Range{0.0, 1.0, false, true}, context, "lower_lag[0]");
  require_in(lag_right, Range{0.0, 1.0, false, true}, context, "lower_lag[1]");
}
}  // namespace

IntervalMembership IntervalMembership::triangular(double a, double b, double c, double lower_scale,
                                                  double lag_left, double lag_right, double height,
                                                  const Location& context) {
  check_ordered({a, b, c, 0}, 3, context);
  check_lower(lower_scale, lag_left, lag_right, context);
  check_height(height, context);
  IntervalMembership m;
  m.shape_ = IntervalShape::triangular;
  m.upper_ = Type1Membership::triangular(a, b, c, height);
  m.height_ = height;
  m.scale_ = lower_scale;
  m.lag_left_ = lag_left;
  m.lag_right_ = lag_right;
  return m;
}

IntervalMembership IntervalMembership::trapezoidal(double a, double b, double c, double d,
                                                   double lower_scale, double lag_left,
                                                   double lag_right, double height,
                                                   const Location& context) {
  check_ordered({a, b, c, d}, 4, context);
  check_lower(lower_scale, lag_left, lag_right, context);
  check_height(height, context);
  IntervalMembership m;
  m.shape_ = IntervalShape::trapezoidal;
  m.upper_ = Type1Membership::trapezoidal(a, b, c, d, height);
  m.height_ = height;
  m.scale_ = lower_scale;
  m.lag_left_ = lag_left;
  m.lag_right_ = lag_right;
  return m;
}

MembershipInterval IntervalMembership::operator()(double x) const {
  switch (shape_) {
    case IntervalShape::gaussian_uncertain_sigma: {
      const double d2 = (x - p_[0]) * (x - p_[0]);
      return {height_ * std::exp(-d2 * half_inv_var_lo_),
              height_ * std::exp(-d2 * half_inv_var_hi_)};
    }
    case IntervalShape::gaussian_uncertain_mean: {
      const double m1 = p_[0], m2 = p_[1], s = sigma_lo_;
      const double g1 = gauss(x, m1, s), g2 = gauss(x, m2, s);
      const double upper = x < m1 ? g1 : (x > m2 ? g2 : 1.0);
      const double lower = x <= 0.5 * (m1 + m2) ? g2 : g1;
      return {height_ * lower, height_ * upper};
    }
    case IntervalShape::triangular:
    case IntervalShape::trapezoidal: {
      const auto& p = upper_.points();
      const double r = rise(x, p[0], p[1]), f = fall(x, p[2], p[3]);
      const double lower_r = std::max(0.0, (r - lag_left_) / (1.0 - lag_left_));
      const double lower_f = std::max(0.0, (f - lag_right_) / (1.0 - lag_right_));
      return {height_ * scale_ * std::min(lower_r, lower_f), height_ * std::min(r, f)};
    }
  }
  return {0.0, 0.0};
}

Type1Membership IntervalMembership::principal() const {
  switch (shape_) {
    case IntervalShape::gaussian_uncertain_sigma:
      return Type1Membership::gaussian(p_[0], 0.5 * (sigma_lo_ + sigma_hi_), height_);
    case IntervalShape::gaussian_uncertain_mean:
      return Type1Membership::gaussian(0.5 * (p_[0] + p_[1]), sigma_lo_, height_);
    case IntervalShape::triangular:
    case IntervalShape::trapezoidal:
      return upper_;
  }
  return upper_;
}

}  // namespace syntune
