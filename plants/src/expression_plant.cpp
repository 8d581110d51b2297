#include "syntune/plants/expression_plant.hpp"

#include <muParser.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <memory>
#include <unordered_map>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

namespace {

std::atomic<std::uint64_t> next_id{1};

PlantShape make_shape(const std::vector<ExpressionChannel>& channels) {
  PlantShape s;
  for (const ExpressionChannel& c : channels) {
    if (!c.states.empty()) {
      s.state_names.insert(s.state_names.end(), c.states.begin(), c.states.end());
    } else {
      s.state_names.push_back(c.output);
      for (int k = 1; k < c.order; ++k)
        s.state_names.push_back(c.output + "_d" + std::to_string(k));
    }
    s.input_names.push_back(c.input);
    s.output_names.push_back(c.output);
    s.channel_orders.push_back(c.order);
    s.output_units.push_back(c.output_unit);
    s.input_units.push_back(c.input_unit);
  }
  return s;
}

}  // namespace

// One thread's compiled expressions and the variables they read.
struct ExpressionPlant::Compiled {
  std::vector<double> vars;  // t, then the states
  std::vector<mu::Parser> f;
  std::vector<std::vector<mu::Parser>> b;
};

namespace {

// At most 80 characters of an expression, with its length when cut (a message quotes a
// bounded excerpt, whatever the file holds).
std::string bounded(const std::string& expr) {
  constexpr std::size_t kMax = 80;
  if (expr.size() <= kMax) return expr;
  return expr.substr(0, kMax) + "... (" + std::to_string(expr.size()) + " characters)";
}

mu::Parser make_parser(const std::string& expr, std::vector<double>& vars,
                       const std::vector<std::string>& state_names, const ParameterTable& params,
                       const Location& where) {
  mu::Parser p;
  try {
    p.DefineVar("t", &vars[0]);
    for (std::size_t i = 0; i < state_names.size(); ++i) p.DefineVar(state_names[i], &vars[i + 1]);
    for (const Parameter& q : params.entries()) p.DefineConst(q.name, q.value);
    p.SetExpr(expr);
    p.Eval();  // parse now, so syntax errors and unknown symbols surface here
  } catch (const mu::Parser::exception_type& e) {
    std::string known;  // an unknown symbol: say which ones there are
    if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN) {
      known = "; the symbols are t";
      for (const std::string& s : state_names) known += ", " + s;
      for (const Parameter& q : params.entries()) known += ", " + q.name;
    }
    throw InputError(where,
                     "\"" + bounded(expr) + "\": " + bounded(e.GetMsg()) + " (position " +
                         std::to_string(e.GetPos()) + ")" + known,
                     InputError::Form::equals);
  }
  return p;
}

}  // namespace

ExpressionPlant::ExpressionPlant(std::string name, std::vector<ExpressionChannel> channels,
                                 const ParameterTable& parameters, const Location& context)
    : Plant(make_shape(channels), parameters),
      name_(std::move(name)),
      context_(context),
      channels_(std::move(channels)),
      id_(next_id++) {
  const int m = static_cast<int>(channels_.size());
  if (m < 1 || m > kMaxChannels) {
    throw InputError(context.key("channels"),
                     "between 1 and " + std::to_string(kMaxChannels) + " channels are supported");
  }
  int offset = 0;
  for (int j = 0; j < m; ++j) {
    const ExpressionChannel& c = channels_[j];
    const Location where = context.key("channels").index(static_cast<std::size_t>(j));
    if (c.order < 1 || c.order > kMaxOrder) {
      throw InputError(
          where.key("order"),
          std::to_string(c.order) + " is outside [1, " + std::to_string(kMaxOrder) + "]",
          InputError::Form::equals);
    }
    if (!c.states.empty() && static_cast<int>(c.states.size()) != c.order) {
      throw InputError(where.key("states"),
                       "expected " + std::to_string(c.order) +
                           " names (the output and its derivatives up to order " +
                           std::to_string(c.order - 1) + ")");
    }
    if (c.b.size() != 1 && static_cast<int>(c.b.size()) != m) {
      throw InputError(where.key("b"),
                       "one expression (diagonal) or " + std::to_string(m) + " (a row of B)");
    }
    offset_.push_back(offset);
    offset += c.order;
  }
  if (state_dim() > kMaxStates / 2) {
    throw InputError(context, "at most " + std::to_string(kMaxStates / 2) + " states");
  }
  // names are muParser identifiers: letters, digits and _, not starting with a digit
  const auto valid = [](const std::string& id) {
    return !id.empty() && !std::isdigit(static_cast<unsigned char>(id[0])) &&
           std::all_of(id.begin(), id.end(), [](char ch) {
             return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
           });
  };
  const char* rule = " is not a valid name (letters, digits and _, not starting with a digit)";
  for (const Parameter& q : parameters.entries()) {
    if (!valid(q.name)) throw InputError(context.key("parameters"), "'" + q.name + "'" + rule);
    if (q.name == "t") throw InputError(context.key("parameters"), "'t' is the time; rename it");
  }
  for (int j = 0; j < m; ++j) {
    const ExpressionChannel& c = channels_[j];
    const Location where = context.key("channels").index(static_cast<std::size_t>(j));
    for (const std::string& id : c.states.empty() ? std::vector<std::string>{c.output} : c.states) {
      if (!valid(id)) {
        throw InputError(where.key(c.states.empty() ? "output" : "states"), "'" + id + "'" + rule);
      }
    }
  }
  // names must not collide with each other, with t or with parameters
  const auto& names = shape().state_names;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "t" || parameters.contains(names[i])) {
      throw InputError(context, "state name '" + names[i] + "' collides with t or a parameter");
    }
    for (std::size_t k = 0; k < i; ++k) {
      if (names[k] == names[i]) throw InputError(context, "state name '" + names[i] + "' twice");
    }
  }
  compiled();  // compiles on this thread: reports every expression error now
}

namespace {
// This thread's compiled copies, by plant id, and the last one used.
struct ThreadCache {
  std::unordered_map<std::uint64_t, std::shared_ptr<void>> by_id;
  std::uint64_t last_id = 0;
  const void* last = nullptr;
};
ThreadCache& thread_cache() {
  thread_local ThreadCache cache;
  return cache;
}
}  // namespace

ExpressionPlant::~ExpressionPlant() {
  // other threads' copies are freed when those threads end
  ThreadCache& tc = thread_cache();
  tc.by_id.erase(id_);
  if (tc.last_id == id_) {
    tc.last_id = 0;
    tc.last = nullptr;
  }
}

const ExpressionPlant::Compiled& ExpressionPlant::compiled() const {
  ThreadCache& tc = thread_cache();
  if (tc.last_id == id_) return *static_cast<const Compiled*>(tc.last);
  auto& cache = tc.by_id;
  auto it = cache.find(id_);
  if (it == cache.end()) {
    auto c = std::make_unique<Compiled>();
    c->vars.assign(1 + state_dim(), 0.0);
    const auto& names = shape().state_names;
    for (std::size_t j = 0; j < channels_.size(); ++j) {
      const Location where = context_.key("channels").index(j);
      c->f.push_back(make_parser(channels_[j].f, c->vars, names, parameters(), where.key("f")));
      std::vector<mu::Parser> row;
      for (std::size_t k = 0; k < channels_[j].b.size(); ++k) {
        row.push_back(
            make_parser(channels_[j].b[k], c->vars, names, parameters(),
                        channels_[j].b.size() > 1 ? where.key("b").index(k) : where.key("b")));
      }
      c->b.push_back(std::move(row));
    }
    it = cache.emplace(id_, std::shared_ptr<void>(std::move(c))).first;
  }
  tc.last_id = id_;
  tc.last = it->second.get();
  return *static_cast<const Compiled*>(tc.last);
}

std::set<std::string> ExpressionPlant::parameters_read() const {
  // parameters are compiled as constants (folded away), so each expression is parsed again
  // with them as variables, which muParser lists when they are read
  std::set<std::string> read;
  double slot = 0.0;
  const auto scan = [&](const std::string& expr) {
    mu::Parser p;
    p.DefineVar("t", &slot);
    for (const std::string& s : shape().state_names) p.DefineVar(s, &slot);
    for (const Parameter& q : parameters().entries()) p.DefineVar(q.name, &slot);
    p.SetExpr(expr);
    for (const auto& [name, address] : p.GetUsedVar()) {
      if (parameters().contains(name)) read.insert(name);
    }
  };
  for (const ExpressionChannel& c : channels_) {
    scan(c.f);
    for (const std::string& b : c.b) scan(b);
  }
  return read;
}

void ExpressionPlant::evaluate(double t, const StateVector& x, NormalForm& nf) const {
  const Compiled& c = compiled();
  double* vars = const_cast<double*>(c.vars.data());  // this thread's private copy
  vars[0] = t;
  for (int i = 0; i < state_dim(); ++i) vars[i + 1] = x[i];
  const int m = channel_count();
  nf.f.resize(m);
  nf.B.setZero(m, m);
  for (int j = 0; j < m; ++j) {
    nf.f[j] = c.f[j].Eval();
    if (c.b[j].size() == 1) {
      nf.B(j, j) = c.b[j][0].Eval();
    } else {
      for (int k = 0; k < m; ++k) nf.B(j, k) = c.b[j][k].Eval();
    }
  }
}

PlantLimits ExpressionPlant::default_limits() const {
  PlantLimits limits = Plant::default_limits();
  for (int i = 0; i < state_dim(); ++i) limits.state_bound[i] = 1e9;
  return limits;
}

void ExpressionPlant::dynamics(double t, const StateVector& x, const ChannelVector& u,
                               const ChannelVector& d, StateVector& xdot) const {
  NormalForm nf;
  evaluate(t, x, nf);
  xdot.resize(state_dim());
  for (int j = 0; j < channel_count(); ++j) {
    const int o = offset_[j], n = channels_[j].order;
    for (int k = 0; k + 1 < n; ++k) xdot[o + k] = x[o + k + 1];
    xdot[o + n - 1] = nf.f[j] + nf.B.row(j).dot(u) + d[j];
  }
}

void ExpressionPlant::output_derivatives(const StateVector& x, OutputDerivatives& y) const {
  for (int j = 0; j < channel_count(); ++j) {
    for (int k = 0; k < channels_[j].order; ++k) y.y[j][k] = x[offset_[j] + k];
  }
}

void ExpressionPlant::normal_form(double t, const StateVector& x, NormalForm& nf) const {
  evaluate(t, x, nf);
}

void ExpressionPlant::check_finite(double t, const StateVector& x) const {
  NormalForm nf;
  evaluate(t, x, nf);
  for (int j = 0; j < channel_count(); ++j) {
    const Location where = context_.key("channels").index(static_cast<std::size_t>(j));
    if (!std::isfinite(nf.f[j])) {
      throw InputError(where.key("f"),
                       "\"" + bounded(channels_[j].f) + "\" is " + message_number(nf.f[j]) +
                           " at the initial state (division by zero?)",
                       InputError::Form::equals);
    }
    for (int k = 0; k < channel_count(); ++k) {
      if (!std::isfinite(nf.B(j, k))) {
        throw InputError(where.key("b"), "is not finite at the initial state (division by zero?)",
                         InputError::Form::phrase);
      }
    }
    if (nf.B(j, j) == 0.0 && channel_count() == 1) {
      throw InputError(where.key("b"), "is 0 at the initial state: the input has no effect",
                       InputError::Form::phrase);
    }
  }
}

}  // namespace syntune
