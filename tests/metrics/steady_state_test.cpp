// Averaging window and plateau test on <n_c>(gamma)-like series with a known trend.
#include "metrics/steady_state.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace flocsim {
namespace {

// Frames every 0.1 strain from 0 to gamma_end.
std::vector<double> strains(double gamma_end) {
  std::vector<double> g;
  for (int k = 0; k <= static_cast<int>(std::lround(gamma_end * 10)); ++k) g.push_back(0.1 * k);
  return g;
}

template <class F>
std::vector<double> series(const std::vector<double>& strain, F trend, double noise,
                           std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<double> x;
  for (double g : strain) x.push_back(trend(g) + n(rng));
  return x;
}

TEST(SteadyStateWindow, DefaultIsTheLastThirdOfTheStrain) {
  std::vector<double> strain;
  for (int k = 0; k <= 30; ++k) strain.push_back(k);
  EXPECT_DOUBLE_EQ(default_window_start(strain), 20.0);
  const FrameWindow w = steady_state_window(strain);
  EXPECT_EQ(w.begin, 20u);
  EXPECT_EQ(w.end, 31u);
  EXPECT_EQ(w.size(), 11u);
  EXPECT_DOUBLE_EQ(w.strain_begin, 20.0);
  EXPECT_DOUBLE_EQ(w.strain_end, 30.0);

  // A run resumed at strain 30 and taken to 60: the last third starts at 50.
  for (double& g : strain) g = 30.0 + g;
  EXPECT_DOUBLE_EQ(default_window_start(strain), 50.0);
}

TEST(SteadyStateWindow, FromAGivenStrain) {
  std::vector<double> strain;
  for (int k = 0; k <= 30; ++k) strain.push_back(k);
  const FrameWindow w = steady_state_window(strain, 25.5);
  EXPECT_EQ(w.begin, 26u);
  EXPECT_DOUBLE_EQ(w.strain_begin, 26.0);
  EXPECT_EQ(steady_state_window(strain, 0.0).begin, 0u);
  EXPECT_TRUE(steady_state_window(strain, 31.0).empty());
}

TEST(SteadyStateWindow, RejectsDecreasingStrainAndNoFrames) {
  const std::vector<double> strain = {0.0, 1.0, 0.5, 2.0};
  EXPECT_THROW(steady_state_window(strain, 0.0), std::invalid_argument);
  EXPECT_THROW(default_window_start({}), std::invalid_argument);
}

// gamma in [0, 300], noise sd 0.3 on a level of 3 (about <n_c> of Fig. 4b). Over the last third
// (1001 frames) change_error = 0.3 sqrt(12/1001) = 0.033, while 5% of the level is 0.15 (4.5
// standard errors): a constant series passes, a ramp of 1 per 100 strain fails by 6 times that.
TEST(Plateau, NoisyConstantIsSteady) {
  const auto strain = strains(300.0);
  const auto x = series(strain, [](double) { return 3.0; }, 0.3, 11);
  const PlateauTest t = test_plateau(strain, x);
  EXPECT_TRUE(t.steady);
  EXPECT_EQ(t.samples, 1001u);
  EXPECT_DOUBLE_EQ(t.strain_begin, 200.0);
  EXPECT_DOUBLE_EQ(t.strain_end, 300.0);
  EXPECT_NEAR(t.mean, 3.0, 4 * 0.3 / std::sqrt(1001.0));
  EXPECT_NEAR(t.noise, 0.3, 0.03);  // sd of a sample sd of 1001 values: 0.3/sqrt(2000) = 0.007
  EXPECT_NEAR(t.change_error, 0.3 * std::sqrt(12.0 / 1001), 0.005);
  EXPECT_LT(std::abs(t.relative_change), 0.05);
}

TEST(Plateau, NoisyRampIsNotSteady) {
  const auto strain = strains(300.0);
  const auto x = series(strain, [](double g) { return 1.0 + 0.01 * g; }, 0.3, 12);
  const PlateauTest t = test_plateau(strain, x);
  EXPECT_FALSE(t.steady);
  // Fitted slope within 4 standard errors (0.3 sqrt(12/1001)/100 = 3.3e-4) of the true 0.01.
  EXPECT_NEAR(t.slope, 0.01, 4 * 3.3e-4);
  EXPECT_NEAR(t.change, 1.0, 4 * 0.033);
  EXPECT_NEAR(t.relative_change, 1.0 / 3.5, 0.05);
}

TEST(Plateau, FlocculatingRiseIsSteadyOnlyOnceItLevelsOff) {
  // <n_c> rising to 3 over a few hundred strain, as for the flocculated run of Fig. 4b.
  const auto strain = strains(1500.0);
  const auto x = series(strain, [](double g) { return 3.0 * (1.0 - std::exp(-g / 100.0)); },
                        0.2, 13);
  EXPECT_TRUE(test_plateau(strain, x).steady);  // last third, from 1000: drift 3 e^-10
  EXPECT_FALSE(test_plateau(strain, x, steady_state_window(strain, 0.0)).steady);
  EXPECT_FALSE(test_plateau(strain, x, steady_state_window(strain, 100.0)).steady);
}

TEST(Plateau, SingleFiberWithNoContactsIsSteady) {
  const auto strain = strains(30.0);
  const std::vector<double> x(strain.size(), 0.0);
  const PlateauTest t = test_plateau(strain, x);
  EXPECT_TRUE(t.steady);
  EXPECT_EQ(t.mean, 0.0);
  EXPECT_EQ(t.relative_change, 0.0);
}

TEST(Plateau, TooFewFramesOrNoStrainSpanIsNotSteady) {
  const std::vector<double> strain = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<double> x(strain.size(), 2.0);
  const PlateauTest few = test_plateau(strain, x, steady_state_window(strain, 0.0));
  EXPECT_EQ(few.samples, 9u);
  EXPECT_FALSE(few.steady);  // below min_samples = 10
  PlateauCriterion loose;
  loose.min_samples = 5;
  EXPECT_TRUE(test_plateau(strain, x, steady_state_window(strain, 0.0), loose).steady);

  const std::vector<double> same(12, 4.0);
  const PlateauTest flat = test_plateau(same, std::vector<double>(12, 1.0));
  EXPECT_FALSE(flat.steady);
  EXPECT_EQ(flat.change_error, std::numeric_limits<double>::infinity());
}

TEST(Plateau, RejectsMismatchedInputs) {
  const std::vector<double> strain = {0, 1, 2};
  const std::vector<double> x = {1, 2};
  EXPECT_THROW(test_plateau(strain, x), std::invalid_argument);
  const std::vector<double> y = {1, 2, 3};
  FrameWindow outside;
  outside.begin = 1;
  outside.end = 5;
  EXPECT_THROW(test_plateau(strain, y, outside), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim
