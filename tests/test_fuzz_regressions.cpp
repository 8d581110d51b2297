// Regression tests for what the fuzz targets (tests/fuzz, run by .ci/fuzz) and the stress
// test (test_stress.cpp) found. Each test restates one input that once escaped the
// loaders' contract (bad input is an InputError naming the file and the key) and checks
// the fixed behaviour.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/json_reader.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "test_support.hpp"

using namespace syntune;
using nlohmann::json;

namespace {

// The InputError's message, or "" when the document loads.
std::string refusal(const json& doc) {
  try {
    (void)load_experiment(doc, "regression.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

json hydraulic(const json& controller) {
  return {{"plant", {{"type", "servo_hydraulic"}, {"initial_outputs", {0.3, 0.78, 0.0}}}},
          {"controller", controller}};
}

}  // namespace

// Stress: FINTSC's c1..cn given as keys were checked as FintscNGains::c, so the message
// named "controller.c[0]", a key the file does not have.
TEST(FuzzRegressions, FintscCoefficientKeysAreNamedAsWritten) {
  json doc = syntune::testing::default_document();
  doc["controller"]["c1"] = -1.0;
  std::string msg = refusal(doc);
  EXPECT_NE(msg.find("regression.json: controller.c1 = -1"), std::string::npos) << msg;
  doc = hydraulic({{"type", "fintsc"}, {"c3", 0.0}});
  msg = refusal(doc);
  EXPECT_NE(msg.find("controller.c3 = 0"), std::string::npos) << msg;
  // as an array, the index is the right name
  doc = hydraulic({{"type", "fintsc"}, {"c", {2.72, -0.24, 0.10}}});
  msg = refusal(doc);
  EXPECT_NE(msg.find("controller.c[1] = -0.24"), std::string::npos) << msg;
}

// Stress: third-order NTSMC's beta2 and p2_over_q2 fill NtsmcGains' beta and p_over_q,
// and their errors named those keys instead.
TEST(FuzzRegressions, ThirdOrderNtsmcKeysAreNamedAsWritten) {
  std::string msg = refusal(hydraulic({{"type", "ntsmc"}, {"beta2", 0.0}}));
  EXPECT_NE(msg.find("controller.beta2 = 0"), std::string::npos) << msg;
  msg = refusal(hydraulic({{"type", "ntsmc"}, {"p2_over_q2", 2.0}}));
  EXPECT_NE(msg.find("controller.p2_over_q2 = 2"), std::string::npos) << msg;
}

// Stress: a fuzzy µ with the smallest positive gamma (allowed: > 0) was refused as
// "controller.mu.fallback = 0", a key the file did not set: gamma·fallback underflowed.
TEST(FuzzRegressions, UnderflowingGammaIsNamedNotFallback) {
  json doc = syntune::testing::default_document();
  doc["controller"]["mu"] = {{"type", "it2"}, {"gamma", std::numeric_limits<double>::denorm_min()}};
  std::string msg = refusal(doc);
  EXPECT_NE(msg.find("controller.mu.gamma = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("gamma * fallback"), std::string::npos) << msg;
  doc["controller"]["mu"] = {{"type", "type1"}, {"fallback", -1.0}};
  msg = refusal(doc);
  EXPECT_NE(msg.find("controller.mu.fallback = -1"), std::string::npos) << msg;
}
