#include "syntune/optimisers/pareto_front.hpp"

#include <pagmo/utils/hypervolume.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace syntune::optimisers {

bool dominates(const ObjectiveVector& a, const ObjectiveVector& b) {
  bool better = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k] > b[k]) return false;
    better |= a[k] < b[k];
  }
  return better;
}

std::vector<std::size_t> non_dominated(const std::vector<ObjectiveVector>& points) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    bool keep = true;
    for (std::size_t j = 0; j < points.size() && keep; ++j) {
      if (j == i) continue;
      // dominated, or an equal point earlier in the list
      keep = !dominates(points[j], points[i]) && !(j < i && points[j] == points[i]);
    }
    if (keep) out.push_back(i);
  }
  return out;
}

double hypervolume(const std::vector<ObjectiveVector>& points, const ObjectiveVector& reference) {
  const std::size_t m = reference.size();
  if (m != 2 && m != 3) throw std::invalid_argument("hypervolume: 2 or 3 objectives");
  for (double r : reference) {
    if (!std::isfinite(r)) throw std::invalid_argument("hypervolume: a reference is not finite");
  }
  std::vector<ObjectiveVector> inside;
  for (const ObjectiveVector& p : points) {
    if (p.size() != m) throw std::invalid_argument("hypervolume: points of another size");
    bool strictly = true;
    for (std::size_t k = 0; k < m; ++k) {
      if (!std::isfinite(p[k])) throw std::invalid_argument("hypervolume: a value is not finite");
      strictly &= p[k] < reference[k];
    }
    if (strictly) inside.push_back(p);
  }
  if (inside.empty()) return 0.0;
  const pagmo::hypervolume hv(inside, false);
  return hv.compute(reference);
}

std::size_t knee_index(const std::vector<ObjectiveVector>& front) {
  if (front.empty()) throw std::invalid_argument("knee_index: an empty front");
  const std::size_t m = front.front().size();
  ObjectiveVector lo(m, std::numeric_limits<double>::infinity()), hi(m, -lo[0]);
  for (const ObjectiveVector& f : front) {
    for (std::size_t k = 0; k < m; ++k) {
      lo[k] = std::min(lo[k], f[k]);
      hi[k] = std::max(hi[k], f[k]);
    }
  }
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < front.size(); ++i) {
    double d = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const double span = hi[k] - lo[k];
      const double s = span > 0 ? (front[i][k] - lo[k]) / span : 0.0;
      d += s * s;
    }
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

ObjectiveVector reference_point(const std::vector<ObjectiveVector>& points, double margin) {
  if (points.empty()) return {};
  const std::size_t m = points.front().size();
  ObjectiveVector out(m);
  for (std::size_t k = 0; k < m; ++k) {
    double lo = points.front()[k], hi = lo;
    for (const ObjectiveVector& p : points) {
      lo = std::min(lo, p[k]);
      hi = std::max(hi, p[k]);
    }
    const double span = hi - lo;
    out[k] = hi + margin * (span > 0 ? span : (hi != 0 ? std::abs(hi) : 1.0));
  }
  return out;
}

}  // namespace syntune::optimisers
