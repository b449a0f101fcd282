// Pair distribution function g(r) of fiber centres of mass (DESIGN §5, paper Sec. 3.1, Fig. 4a).
//
//   g(r_k) = n_k / (N (N - 1)/2 * V_k / V),   V_k = 4/3 pi (r_{k+1}^3 - r_k^3),   V = side^3
//
// n_k is the number of centre pairs whose Lees–Edwards minimum-image separation falls in shell
// k, so an ideal gas gives g = 1 in every bin. The shells stop at side/2: the shortest vector
// of the sheared image lattice has length `side`, so every separation below side/2 has exactly
// one image and every shell is whole. g is angle averaged and averaged over frames.
//
// The paper's floc criterion: a suspension is flocculated iff g(r = 0.01 L) >= 3, where
// g(0.01 L) is the first bin of width 0.02 L.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "dynamics/box.h"
#include "model/state.h"

namespace flocsim {

inline constexpr double kDefaultBinWidthOverL = 0.02;   // Delta r / L (paper Fig. 4a)
inline constexpr double kFlocculatedThreshold = 3.0;    // g(0.01 L) at and above: flocculated

// Fiber centres of mass, one per fiber, in fiber order [b].
std::vector<Vec3> fiber_centers(const State& s);

// Frame-averaged g(r), one entry per shell [r_k, r_k + Delta r).
struct PairDistribution {
  double fiber_length = 0.0;     // L [b]
  double bin_width = 0.0;        // Delta r [b]
  std::int64_t frames = 0;       // frames averaged
  std::vector<double> r_over_L;  // bin centres r/L
  std::vector<double> g;         // mean over frames
  // Standard error of g: the spread of the per-frame values over sqrt(frames), which treats
  // frames as independent (space them beyond the correlation strain, or read it as a lower
  // bound). With a single frame: the counting estimate sqrt(n_k) / (ideal-gas count).
  std::vector<double> g_error;
  // The counts behind g, summed over frames: centre pairs found in each shell, and the number
  // an ideal gas of the same N would put there. A bin fed by a handful of pairs (the first bin
  // holds ~0.05 ideal pairs per frame at N = 160) resolves g only to about sqrt(pairs)/ideal.
  std::vector<std::int64_t> pairs;
  std::vector<double> ideal_pairs;
};

// Accumulates per-frame g(r) over frames of one box side.
class PairDistributionAccumulator {
 public:
  // side: box side [b]; fiber_length: L [b]; bin_width_over_L: Delta r / L. Throws
  // std::invalid_argument unless all are positive and at least one shell fits below side/2.
  PairDistributionAccumulator(double side, double fiber_length,
                              double bin_width_over_L = kDefaultBinWidthOverL);

  // Adds one frame: centres [b] (any periodic image) and the box at that frame's strain. Throws
  // std::invalid_argument for a box of a different side or fewer than two centres.
  void add_frame(std::span<const Vec3> centers, const LeesEdwardsBox& box);

  PairDistribution result() const;

  int bins() const { return static_cast<int>(g_mean_.size()); }
  std::int64_t frames() const { return frames_; }

 private:
  double side_, fiber_length_, bin_width_;
  std::int64_t frames_ = 0;
  std::vector<std::int64_t> counts_;  // n_k summed over frames
  std::vector<double> ideal_counts_;  // ideal-gas n_k summed over frames
  std::vector<double> g_mean_, g_m2_; // running mean and sum of squared deviations (Welford)
  std::vector<std::int64_t> frame_counts_;  // scratch: n_k of the frame being added
};

// g(r) of independent realisations of one suspension (runs that differ only in their seed),
// pooled: g_k = sum of the runs' pairs_k / sum of their ideal_pairs_k, so every frame of every
// run weighs the same. A floc frozen in a small box holds the same few pairs in every frame, so
// one run's first bin is one sample however long the run; realisations are what average it.
// g_error is then the spread between the realisations, sqrt(sum_i w_i^2 (g_i - g)^2 R/(R-1))
// with w_i = ideal_i / sum ideal (s/sqrt(R) for equal weights): a frozen run's frames all give
// the same g, and the frame-to-frame error would call it exact. With one part, the part itself.
// Throws std::invalid_argument for no parts or parts with different bins.
PairDistribution pool_realisations(std::span<const PairDistribution> parts);

// How much of the close structure a window keeps: of the centre pairs closer than `radius` [b]
// in the first frame, the share still closer than it in the last (each frame with its own box,
// fibers by index). A structure that keeps nearly all of them (a floc frozen in the box) gives
// g(r) at small r from one arrangement, however many frames are averaged; a suspension that
// rearranges keeps few. kept is 0 when there are no close pairs. Throws std::invalid_argument
// when the frames hold different numbers of centres or their boxes differ in side.
inline constexpr double kClosePairRadiusOverL = 0.1;
struct ClosePairsKept {
  std::int64_t pairs = 0;  // pairs closer than radius in the first frame
  double kept = 0.0;       // share of them closer than radius in the last frame
};
ClosePairsKept close_pairs_kept(std::span<const Vec3> first, const LeesEdwardsBox& first_box,
                                std::span<const Vec3> last, const LeesEdwardsBox& last_box,
                                double radius);

// Centre pairs of one frame whose minimum-image separation lies in [r_lo, r_hi) [b], and the
// number an ideal gas of the same N puts there, N (N - 1)/2 * V_band / V: their ratio is g(r)
// averaged over the band. Throws std::invalid_argument unless 0 <= r_lo < r_hi <= side/2 (every
// separation below side/2 has one image) and there are two centres.
struct BandPairs {
  std::int64_t pairs = 0;
  double ideal = 0.0;
};
BandPairs centre_pairs_in_band(std::span<const Vec3> centers, const LeesEdwardsBox& box,
                               double r_lo, double r_hi);

// Band counts of frames 0..k pooled over the trailing window: the frames j <= k whose strain
// lies within `window` of frame k's (frame k itself always). pooled.pairs / pooled.ideal is g
// over the band in that window. Throws std::invalid_argument for k out of range or spans of
// different lengths.
struct TrailingBand {
  BandPairs pooled;
  double from_strain = 0.0;  // strain of the earliest frame pooled
  int frames = 0;
};
TrailingBand trailing_band(std::span<const double> strain, std::span<const BandPairs> per_frame,
                           std::size_t k, double window);

// g(r = Delta r / 2): g(0.01 L) with the default bins. Throws std::invalid_argument when empty.
double g_first_bin(const PairDistribution& g);

// The paper's verdict: g(0.01 L) >= 3.
bool is_flocculated(const PairDistribution& g, double threshold = kFlocculatedThreshold);

}  // namespace flocsim
