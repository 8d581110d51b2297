#include "syntune/core/fuzzy/fuzzy_system.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

// ---------------------------------------------------------------- rule base
double FuzzyInput::normalise(double value) const {
  const double x = std::abs(value) / scale;
  return std::isnan(x) ? 0.0 : std::clamp(x, 0.0, universe_max);
}

int FuzzyRuleBase::rule_count() const {
  return static_cast<int>(inputs[0].sets.size() * inputs[1].sets.size());
}

void FuzzyRuleBase::validate(const Location& context) const {
  for (int k = 0; k < 2; ++k) {
    const FuzzyInput& in = inputs[k];
    const Location where = context.key("inputs").key(in.name);
    require_in(in.scale, Range::positive(), where, "scale");
    require_in(in.universe_max, Range::positive(), where, "universe_max");
    if (in.sets.empty()) throw InputError(where.key("sets"), "at least one set is required");
    if (in.set_names.size() != in.sets.size())
      throw InputError(where.key("sets"), "names and sets differ");
  }
  if (rule_count() > kMaxRules) {
    throw InputError(context, std::to_string(rule_count()) + " rules exceed the maximum " +
                                  std::to_string(kMaxRules));
  }
  if (consequents.empty()) throw InputError(context.key("consequents"), "at least one is required");
  for (const ConsequentSet& c : consequents) {
    require_in(c.lower, Range{}, context.key("consequents").key(c.name), "lower");
    require_in(c.upper, Range::at_least(c.lower), context.key("consequents").key(c.name), "upper");
  }
  if (table.size() != inputs[0].sets.size()) {
    throw InputError(context.key("rules"), "expected " + std::to_string(inputs[0].sets.size()) +
                                               " rows (one per set of " + inputs[0].name +
                                               "), got " + std::to_string(table.size()));
  }
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i].size() != inputs[1].sets.size()) {
      throw InputError(context.key("rules").index(i),
                       "expected " + std::to_string(inputs[1].sets.size()) +
                           " entries (one per set of " + inputs[1].name + ")");
    }
    for (int c : table[i]) {
      if (c < 0 || c >= static_cast<int>(consequents.size())) {
        throw InputError(context.key("rules").index(i), "unknown consequent index");
      }
    }
  }
  require_in(fallback, Range{}, context, "fallback");
}

FuzzyRuleBase FuzzyRuleBase::paper_default(double gamma) {
  FuzzyRuleBase rb;
  const char* names[] = {"S", "M", "B"};
  const double centres[] = {0.0, 0.5, 1.0};
  const char* input_names[] = {"e", "de"};
  for (int k = 0; k < 2; ++k) {
    rb.inputs[k].name = input_names[k];
    for (int s = 0; s < 3; ++s) {
      rb.inputs[k].set_names.push_back(names[s]);
      rb.inputs[k].sets.push_back(
          IntervalMembership::gaussian_uncertain_sigma(centres[s], 0.15, 0.25));
    }
  }
  rb.inputs[0].scale = 0.5;  // |e| of 0.5 rad is "big"
  rb.inputs[1].scale = 2.0;  // |ė| of 2 rad/s is "big"
  rb.consequents = {{"S", 0.05 * gamma, 0.15 * gamma},
                    {"M", 0.45 * gamma, 0.55 * gamma},
                    {"B", 0.85 * gamma, 0.95 * gamma}};
  const int S = 0, M = 1, B = 2;
  rb.table = {{B, B, M}, {B, M, S}, {M, S, S}};
  rb.fallback = 0.5 * gamma;
  return rb;
}

double FuzzySystem::output_min() const {
  double m = rule_base().fallback;
  for (const auto& c : rule_base().consequents) m = std::min(m, c.lower);
  return m;
}
double FuzzySystem::output_max() const {
  double m = rule_base().fallback;
  for (const auto& c : rule_base().consequents) m = std::max(m, c.upper);
  return m;
}

namespace {
inline double t_norm(TNorm t, double a, double b) {
  return t == TNorm::product ? a * b : std::min(a, b);
}
}  // namespace

// ---------------------------------------------------------------- IT2
IntervalType2FuzzySystem::IntervalType2FuzzySystem(FuzzyRuleBase rules,
                                                   std::shared_ptr<const TypeReducer> reducer)
    : rules_(std::move(rules)), reducer_(std::move(reducer)) {
  rules_.validate("fuzzy");
  if (!reducer_) throw InputError("fuzzy: a type reducer is required");
  n_ = rules_.rule_count();
  const std::size_t n2 = rules_.inputs[1].sets.size();
  for (int r = 0; r < n_; ++r) {
    const ConsequentSet& c = rules_.consequents[rules_.table[r / n2][r % n2]];
    y_left_[r] = c.lower;
    y_right_[r] = c.upper;
  }
  std::iota(order_left_.begin(), order_left_.begin() + n_, 0);
  std::iota(order_right_.begin(), order_right_.begin() + n_, 0);
  std::stable_sort(order_left_.begin(), order_left_.begin() + n_,
                   [&](int a, int b) { return y_left_[a] < y_left_[b]; });
  std::stable_sort(order_right_.begin(), order_right_.begin() + n_,
                   [&](int a, int b) { return y_right_[a] < y_right_[b]; });
}

void IntervalType2FuzzySystem::fire(double x1, double x2, double* lower, double* upper) const {
  double lo1[kMaxRules], hi1[kMaxRules], lo2[kMaxRules], hi2[kMaxRules];  // no zero-fill
  const auto& s1 = rules_.inputs[0].sets;
  const auto& s2 = rules_.inputs[1].sets;
  for (std::size_t i = 0; i < s1.size(); ++i) {
    const MembershipInterval m = s1[i](x1);
    lo1[i] = m.lower;
    hi1[i] = m.upper;
  }
  for (std::size_t j = 0; j < s2.size(); ++j) {
    const MembershipInterval m = s2[j](x2);
    lo2[j] = m.lower;
    hi2[j] = m.upper;
  }
  int r = 0;
  for (std::size_t i = 0; i < s1.size(); ++i) {
    for (std::size_t j = 0; j < s2.size(); ++j, ++r) {
      lower[r] = t_norm(rules_.t_norm, lo1[i], lo2[j]);
      upper[r] = t_norm(rules_.t_norm, hi1[i], hi2[j]);
    }
  }
}

TypeReduced IntervalType2FuzzySystem::reduce(const double* lower, const double* upper) const {
  std::array<double, kMaxRules> yl, lo_l, hi_l, yr, lo_r, hi_r;
  int nl = 0, nr = 0;
  for (int q = 0; q < n_; ++q) {
    const int a = order_left_[q];
    if (upper[a] > 0.0) {
      yl[nl] = y_left_[a];
      lo_l[nl] = lower[a];
      hi_l[nl++] = upper[a];
    }
    const int b = order_right_[q];
    if (upper[b] > 0.0) {
      yr[nr] = y_right_[b];
      lo_r[nr] = lower[b];
      hi_r[nr++] = upper[b];
    }
  }
  if (nl == 0) return {rules_.fallback, rules_.fallback, false};
  return reducer_->reduce_sorted(
      {nl, yl.data(), lo_l.data(), hi_l.data(), yr.data(), lo_r.data(), hi_r.data()});
}

double IntervalType2FuzzySystem::evaluate(double input1, double input2, bool& fallback) const {
  std::array<double, kMaxRules> lower, upper;
  fire(rules_.inputs[0].normalise(input1), rules_.inputs[1].normalise(input2), lower.data(),
       upper.data());
  const TypeReduced t = reduce(lower.data(), upper.data());
  fallback = !t.fired;
  return t.fired ? t.y() : rules_.fallback;
}

FuzzyEvaluation IntervalType2FuzzySystem::evaluate_detail(double input1, double input2) const {
  FuzzyEvaluation ev;
  ev.x1 = rules_.inputs[0].normalise(input1);
  ev.x2 = rules_.inputs[1].normalise(input2);
  ev.rules = n_;
  fire(ev.x1, ev.x2, ev.lower.data(), ev.upper.data());
  ev.reduced = reduce(ev.lower.data(), ev.upper.data());
  ev.fallback = !ev.reduced.fired;
  ev.output = ev.fallback ? rules_.fallback : ev.reduced.y();
  return ev;
}

// ---------------------------------------------------------------- type-1
Type1FuzzySystem::Type1FuzzySystem(FuzzyRuleBase rules) : rules_(std::move(rules)) {
  rules_.validate("fuzzy");
  n_ = rules_.rule_count();
  for (int k = 0; k < 2; ++k) {
    for (const IntervalMembership& m : rules_.inputs[k].sets)
      principal_[k].push_back(m.principal());
  }
  const std::size_t n2 = rules_.inputs[1].sets.size();
  for (int r = 0; r < n_; ++r) {
    const ConsequentSet& c = rules_.consequents[rules_.table[r / n2][r % n2]];
    centre_[r] = 0.5 * (c.lower + c.upper);
  }
}

double Type1FuzzySystem::evaluate(double input1, double input2, bool& fallback) const {
  const FuzzyEvaluation ev = evaluate_detail(input1, input2);
  fallback = ev.fallback;
  return ev.output;
}

FuzzyEvaluation Type1FuzzySystem::evaluate_detail(double input1, double input2) const {
  FuzzyEvaluation ev;
  ev.x1 = rules_.inputs[0].normalise(input1);
  ev.x2 = rules_.inputs[1].normalise(input2);
  ev.rules = n_;
  std::array<double, kMaxRules> m1, m2;
  for (std::size_t i = 0; i < principal_[0].size(); ++i) m1[i] = principal_[0][i](ev.x1);
  for (std::size_t j = 0; j < principal_[1].size(); ++j) m2[j] = principal_[1][j](ev.x2);
  double a = 0.0, b = 0.0;
  int r = 0;
  for (std::size_t i = 0; i < principal_[0].size(); ++i) {
    for (std::size_t j = 0; j < principal_[1].size(); ++j, ++r) {
      const double f = t_norm(rules_.t_norm, m1[i], m2[j]);
      ev.lower[r] = ev.upper[r] = f;
      a += f * centre_[r];
      b += f;
    }
  }
  ev.fallback = !(b > 0.0);
  ev.output = ev.fallback ? rules_.fallback : a / b;
  ev.reduced = {ev.output, ev.output, !ev.fallback};
  return ev;
}

}  // namespace syntune
