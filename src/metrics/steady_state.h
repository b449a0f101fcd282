// Steady state of a sheared suspension: the averaging window and a plateau test on <n_c>(gamma)
// (DESIGN §5, paper Sec. 3.1: "monitoring <n_c(gamma)> ... is an effective way of determining
// when steady state is achieved").
//
// Plateau criterion, over the frames of a window [gamma_0, gamma_1]:
//   fit the least-squares line x(gamma) = mean + slope (gamma - <gamma>) to the samples;
//   change       = slope (gamma_1 - gamma_0), the drift of the fitted line across the window;
//   change_error = its standard error from the scatter about the line, s / sqrt(S_gg) times the
//                  window length (s^2 = residual sum of squares / (n - 2));
//   steady  <=>  n >= min_samples  and  |change| <= max(relative_tolerance |mean|,
//                                                       noise_z change_error).
// That is: the series drifts by less than a fraction of its level across the window, or its
// drift cannot be told from noise. change_error treats the samples as independent; successive
// frames of a run are correlated, which makes it too small, so the noise clause can only err
// towards "not steady".
#pragma once

#include <cstddef>
#include <span>

namespace flocsim {

// Half-open range of frames [begin, end) and the strains of its first and last frame.
struct FrameWindow {
  std::size_t begin = 0;
  std::size_t end = 0;
  double strain_begin = 0.0;
  double strain_end = 0.0;

  std::size_t size() const { return end - begin; }
  bool empty() const { return end <= begin; }
};

// Start of the default averaging window, the last third of the strain the frames cover:
// gamma_first + 2/3 (gamma_last - gamma_first). Throws std::invalid_argument when empty.
double default_window_start(std::span<const double> strain);

// Frames whose strain is >= from_strain (default: default_window_start(strain)). `strain` holds
// each frame's strain and must be nondecreasing (std::invalid_argument otherwise); the window
// is empty when no frame reaches from_strain.
FrameWindow steady_state_window(std::span<const double> strain);
FrameWindow steady_state_window(std::span<const double> strain, double from_strain);

struct PlateauCriterion {
  double relative_tolerance = 0.05;  // allowed |change| / |mean|
  double noise_z = 2.0;              // allowed |change| / change_error
  std::size_t min_samples = 10;      // fewer frames in the window: not steady (at least 3 used)
};

struct PlateauTest {
  bool steady = false;
  std::size_t samples = 0;     // frames in the window
  double strain_begin = 0.0;   // gamma_0
  double strain_end = 0.0;     // gamma_1
  double mean = 0.0;           // mean of the series over the window
  double slope = 0.0;          // fitted d x / d gamma
  double change = 0.0;         // slope (gamma_1 - gamma_0)
  double change_error = 0.0;   // standard error of change (independent samples)
  double relative_change = 0.0;  // change / |mean|; 0 when both vanish, inf when only mean does
  double noise = 0.0;          // s, the scatter about the fitted line
};

// Plateau test of series x (one value per frame, e.g. <n_c>) against strain, over `window`
// (default: steady_state_window(strain)). Throws std::invalid_argument when the lengths differ
// or the window lies outside the series. A window of zero strain span is not steady.
PlateauTest test_plateau(std::span<const double> strain, std::span<const double> x,
                         const PlateauCriterion& criterion = {});
PlateauTest test_plateau(std::span<const double> strain, std::span<const double> x,
                         const FrameWindow& window, const PlateauCriterion& criterion = {});

}  // namespace flocsim
