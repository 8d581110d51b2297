#pragma once
// Pareto fronts of minimisation problems with 2 or 3 objectives: dominance, the
// non-dominated subset, the hypervolume and the knee.
//
//   a dominates b   ⇔  a_k ≤ b_k for every k and a_k < b_k for some k
//   front(P)        =  the points of P that no point of P dominates (duplicates kept once,
//                      the first in P's order)
//   HV(F, r)        =  the Lebesgue measure of { y : f ≤ y ≤ r for some f ∈ F }, the
//                      region F dominates up to the reference point r (computed by pagmo2's
//                      exact algorithms); points that do not strictly dominate r add nothing
//   knee(F)         =  argmin_f ‖(f − ideal) ⊘ (nadir − ideal)‖₂ over F, ideal and nadir
//                      the front's per-objective minimum and maximum (an objective on which
//                      every point agrees counts 0): the point closest to the ideal once
//                      every objective is scaled to [0, 1]; ties go to the lowest index
#include <cstddef>
#include <vector>

namespace syntune::optimisers {

using ObjectiveVector = std::vector<double>;

bool dominates(const ObjectiveVector& a, const ObjectiveVector& b);

/// The indices (ascending) of the non-dominated points of `points`.
std::vector<std::size_t> non_dominated(const std::vector<ObjectiveVector>& points);

/// HV(points, reference); every vector has reference.size() ∈ {2, 3} finite entries.
/// @throws std::invalid_argument for another size or a non-finite entry.
double hypervolume(const std::vector<ObjectiveVector>& points, const ObjectiveVector& reference);

/// The knee of a non-empty front (its index in `front`).
std::size_t knee_index(const std::vector<ObjectiveVector>& front);

/// A reference point for `points`: per objective, max + margin·(max − min) (max + margin·|max|,
/// or + margin when that is 0, if every point agrees).
ObjectiveVector reference_point(const std::vector<ObjectiveVector>& points, double margin = 0.1);

}  // namespace syntune::optimisers
