#pragma once
// Membership functions: type-1, and interval type-2 (an upper and a lower type-1
// function bounding the footprint of uncertainty, FOU). All have height h ∈ (0, 1].
//
// Type-1 shapes (x in the input's normalised units):
//   gaussian     h·exp(−(x − m)²/(2σ²))
//   triangular   h·max(0, min((x − a)/(b − a), (c − x)/(c − b)))         a ≤ b ≤ c
//   trapezoidal  h·max(0, min((x − a)/(b − a), 1, (d − x)/(d − c)))      a ≤ b ≤ c ≤ d
//   (a vertical side, a = b or c = d, is a shoulder: 1 on the flat side)
//
// Interval type-2 shapes:
//   gaussian_uncertain_sigma  mean m, σ ∈ [σ_lo, σ_hi]: upper = gauss(m, σ_hi),
//                             lower = gauss(m, σ_lo)
//   gaussian_uncertain_mean   m ∈ [m1, m2], σ: upper = gauss(m1) left of m1, h between,
//                             gauss(m2) right of m2; lower = gauss(m2) for x ≤ (m1+m2)/2,
//                             else gauss(m1)
//   triangular / trapezoidal  upper = the type-1 shape; lower (as MATLAB's LowerScale and
//                             LowerLag) = scale·h·max(0, (s(x) − lag)/(1 − lag)), s the unit
//                             shape, with lag_left on the rising and lag_right on the
//                             falling side: the lower function starts where the upper one
//                             reaches lag·h, peaks at scale·h. scale ∈ (0, 1], lag ∈ [0, 1).
//
// principal(): the type-1 function of an IT2 set used by the type-1 system: the mean
// σ (uncertain σ), the mean centre (uncertain mean), the upper function (tri/trap).
// With a zero footprint (σ_lo = σ_hi, m1 = m2, scale = 1 and lag = 0) lower = upper =
// principal.
#include <array>
#include <string>

#include "syntune/core/errors.hpp"

namespace syntune {

enum class MembershipShape { gaussian, triangular, trapezoidal };

class Type1Membership {
 public:
  static Type1Membership gaussian(double mean, double sigma, double height = 1.0);
  static Type1Membership triangular(double a, double b, double c, double height = 1.0);
  static Type1Membership trapezoidal(double a, double b, double c, double d, double height = 1.0);

  double operator()(double x) const;
  /// The unit shape s(x) ∈ [0, 1] (height 1).
  double unit(double x) const;
  MembershipShape shape() const { return shape_; }
  double height() const { return height_; }
  const std::array<double, 4>& points() const { return p_; }

 private:
  MembershipShape shape_ = MembershipShape::gaussian;
  std::array<double, 4> p_{};  // gaussian: m, σ; triangle: a, b, c; trapezoid: a, b, c, d
  double height_ = 1.0;
};

enum class IntervalShape {
  gaussian_uncertain_sigma,
  gaussian_uncertain_mean,
  triangular,
  trapezoidal
};

struct MembershipInterval {
  double lower = 0.0;
  double upper = 0.0;
};

class IntervalMembership {
 public:
  /// @throws InputError naming `context` for invalid parameters.
  static IntervalMembership gaussian_uncertain_sigma(double mean, double sigma_lo, double sigma_hi,
                                                     double height = 1.0,
                                                     const Location& context = "mf");
  static IntervalMembership gaussian_uncertain_mean(double mean_lo, double mean_hi, double sigma,
                                                    double height = 1.0,
                                                    const Location& context = "mf");
  static IntervalMembership triangular(double a, double b, double c, double lower_scale,
                                       double lag_left, double lag_right, double height = 1.0,
                                       const Location& context = "mf");
  static IntervalMembership trapezoidal(double a, double b, double c, double d, double lower_scale,
                                        double lag_left, double lag_right, double height = 1.0,
                                        const Location& context = "mf");

  MembershipInterval operator()(double x) const;
  Type1Membership principal() const;
  IntervalShape shape() const { return shape_; }

  /// The parameters it was built from (for writing them back out).
  struct Description {
    IntervalShape shape;
    std::array<double, 4> points;  ///< gaussian σ: mean; gaussian mean: [m1, m2]; tri/trap
    double sigma_lo, sigma_hi;     ///< gaussian σ: [lo, hi]; gaussian mean: σ (both)
    double height, lower_scale, lag_left, lag_right;
  };
  Description describe() const {
    const bool piecewise =
        shape_ == IntervalShape::triangular || shape_ == IntervalShape::trapezoidal;
    return {shape_,    piecewise ? upper_.points() : p_,
            sigma_lo_, sigma_hi_,
            height_,   scale_,
            lag_left_, lag_right_};
  }

 private:
  IntervalShape shape_ = IntervalShape::gaussian_uncertain_sigma;
  std::array<double, 4> p_{};
  double sigma_lo_ = 0, sigma_hi_ = 0;  // gaussian_uncertain_sigma; σ for uncertain mean
  double half_inv_var_lo_ = 0, half_inv_var_hi_ = 0;  // 1/(2σ²), precomputed
  double height_ = 1.0;
  double scale_ = 1.0, lag_left_ = 0.0, lag_right_ = 0.0;
  Type1Membership upper_;  // tri/trap upper function
};

}  // namespace syntune
