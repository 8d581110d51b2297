#pragma once
// Roots of real polynomials and the Hurwitz test (all roots in the open left half
// plane), used to check a surface's linearised sliding dynamics.
//
// Roots are the eigenvalues of the companion matrix (Eigen's EigenSolver).
#include <complex>
#include <string>
#include <vector>

namespace syntune {

/// A law's design polynomials (coefficients, highest power first), checked by
/// check_polynomial: the paper's r^n + c1 r^(n−1) + … + cn, and the linearised sliding
/// dynamics Ṡ = 0 of the surface the law actually uses.
struct DesignPolynomials {
  std::vector<double> paper;     ///< r^n + c1 r^(n−1) + … + cn
  std::vector<double> manifold;  ///< linearised Ṡ = 0 of the chosen surface form
};

struct PolynomialCheck {
  std::vector<double> coefficients;  ///< highest power first
  std::vector<std::complex<double>> roots;
  bool hurwitz = false;
  double slowest_real_part = 0.0;  ///< max Re(root): the slowest pole, 1/s
};

/// @throws InputError if the leading coefficient is 0 or a coefficient is not finite.
PolynomialCheck check_polynomial(const std::vector<double>& coefficients);

}  // namespace syntune
