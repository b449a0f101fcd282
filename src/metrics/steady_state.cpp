#include "metrics/steady_state.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace flocsim {

namespace {

void check_nondecreasing(std::span<const double> strain) {
  const auto it = std::adjacent_find(strain.begin(), strain.end(),
                                     [](double a, double b) { return b < a; });
  if (it != strain.end()) {
    throw std::invalid_argument(fmt::format(
        "steady state: strain decreases from {} to {} at frame {}", *it, *(it + 1),
        it - strain.begin() + 1));
  }
}

}  // namespace

double default_window_start(std::span<const double> strain) {
  if (strain.empty()) throw std::invalid_argument("steady state: no frames");
  return strain.front() + 2.0 / 3.0 * (strain.back() - strain.front());
}

FrameWindow steady_state_window(std::span<const double> strain) {
  return steady_state_window(strain, default_window_start(strain));
}

FrameWindow steady_state_window(std::span<const double> strain, double from_strain) {
  check_nondecreasing(strain);
  FrameWindow w;
  w.begin = static_cast<std::size_t>(
      std::lower_bound(strain.begin(), strain.end(), from_strain) - strain.begin());
  w.end = strain.size();
  if (!w.empty()) {
    w.strain_begin = strain[w.begin];
    w.strain_end = strain[w.end - 1];
  }
  return w;
}

PlateauTest test_plateau(std::span<const double> strain, std::span<const double> x,
                         const PlateauCriterion& criterion) {
  return test_plateau(strain, x, steady_state_window(strain), criterion);
}

PlateauTest test_plateau(std::span<const double> strain, std::span<const double> x,
                         const FrameWindow& window, const PlateauCriterion& criterion) {
  if (strain.size() != x.size()) {
    throw std::invalid_argument(fmt::format(
        "steady state: {} strains but {} values", strain.size(), x.size()));
  }
  if (window.end > x.size() || window.begin > window.end) {
    throw std::invalid_argument(fmt::format(
        "steady state: window [{}, {}) outside the {} frames", window.begin, window.end,
        x.size()));
  }

  PlateauTest t;
  t.samples = window.size();
  if (t.samples == 0) return t;
  const auto g = strain.subspan(window.begin, t.samples);
  const auto v = x.subspan(window.begin, t.samples);
  const auto n = static_cast<double>(t.samples);
  t.strain_begin = g.front();
  t.strain_end = g.back();

  double g_mean = 0.0;
  for (std::size_t k = 0; k < t.samples; ++k) {
    g_mean += g[k];
    t.mean += v[k];
  }
  g_mean /= n;
  t.mean /= n;

  // Least squares about the centroid: slope = S_gx / S_gg.
  double S_gg = 0.0, S_gx = 0.0;
  for (std::size_t k = 0; k < t.samples; ++k) {
    S_gg += (g[k] - g_mean) * (g[k] - g_mean);
    S_gx += (g[k] - g_mean) * (v[k] - t.mean);
  }
  const double span = t.strain_end - t.strain_begin;
  if (!(S_gg > 0.0) || t.samples < 3) {
    t.noise = t.change_error = std::numeric_limits<double>::infinity();
    return t;
  }
  t.slope = S_gx / S_gg;
  double ssr = 0.0;
  for (std::size_t k = 0; k < t.samples; ++k) {
    const double r = v[k] - t.mean - t.slope * (g[k] - g_mean);
    ssr += r * r;
  }
  t.noise = std::sqrt(ssr / (n - 2.0));
  t.change = t.slope * span;
  t.change_error = t.noise / std::sqrt(S_gg) * span;
  const double level = std::abs(t.mean);
  if (level > 0.0) {
    t.relative_change = t.change / level;
  } else if (t.change != 0.0) {
    t.relative_change = std::copysign(std::numeric_limits<double>::infinity(), t.change);
  }

  const double allowed =
      std::max(criterion.relative_tolerance * level, criterion.noise_z * t.change_error);
  t.steady = t.samples >= std::max<std::size_t>(criterion.min_samples, 3) &&
             std::abs(t.change) <= allowed;
  return t;
}

}  // namespace flocsim
