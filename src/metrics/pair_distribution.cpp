#include "metrics/pair_distribution.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace flocsim {

std::vector<Vec3> fiber_centers(const State& s) {
  std::vector<Vec3> c(static_cast<std::size_t>(s.fibers()));
  for (int f = 0; f < s.fibers(); ++f) c[f] = fiber_center(s, f);
  return c;
}

PairDistributionAccumulator::PairDistributionAccumulator(double side, double fiber_length,
                                                         double bin_width_over_L)
    : side_(side), fiber_length_(fiber_length), bin_width_(bin_width_over_L * fiber_length) {
  if (!(side > 0.0) || !(fiber_length > 0.0) || !(bin_width_over_L > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "pair distribution: side = {}, fiber_length = {}, bin_width_over_L = {}: all must be > 0",
        side, fiber_length, bin_width_over_L));
  }
  // Relative slack so that side/2 an exact multiple of the bin width keeps its last shell.
  const double shells = std::floor(0.5 * side / bin_width_ * (1.0 + 1e-12));
  if (shells < 1.0) {
    throw std::invalid_argument(fmt::format(
        "pair distribution: bin width {} b exceeds side/2 = {} b", bin_width_, 0.5 * side));
  }
  const auto n = static_cast<std::size_t>(shells);
  counts_.assign(n, 0);
  ideal_counts_.assign(n, 0.0);
  g_mean_.assign(n, 0.0);
  g_m2_.assign(n, 0.0);
  frame_counts_.assign(n, 0);
}

void PairDistributionAccumulator::add_frame(std::span<const Vec3> centers,
                                            const LeesEdwardsBox& box) {
  if (std::abs(box.side - side_) > 1e-12 * side_) {
    throw std::invalid_argument(fmt::format(
        "pair distribution: frame box side {} b differs from the accumulator's {} b", box.side,
        side_));
  }
  const std::size_t N = centers.size();
  if (N < 2) {
    throw std::invalid_argument(
        fmt::format("pair distribution: {} centres in a frame; need at least 2", N));
  }

  std::fill(frame_counts_.begin(), frame_counts_.end(), 0);
  const double r_max = bin_width_ * static_cast<double>(bins());
  const double r_max2 = r_max * r_max;
  for (std::size_t i = 0; i + 1 < N; ++i) {
    for (std::size_t j = i + 1; j < N; ++j) {
      const Vec3 d = box.minimum_image(centers[j] - centers[i]);
      const double r2 = d.squaredNorm();
      if (r2 >= r_max2) continue;
      // min(): r just below r_max may round to r/Delta r == bins.
      const auto k = std::min(static_cast<std::size_t>(std::sqrt(r2) / bin_width_),
                              frame_counts_.size() - 1);
      ++frame_counts_[k];
    }
  }

  // Ideal-gas count in shell k: pairs * V_k / V.
  const double pairs = 0.5 * static_cast<double>(N) * static_cast<double>(N - 1);
  const double V = side_ * side_ * side_;
  ++frames_;
  for (std::size_t k = 0; k < frame_counts_.size(); ++k) {
    const double r_in = bin_width_ * static_cast<double>(k);
    const double r_out = r_in + bin_width_;
    const double V_k = 4.0 / 3.0 * std::numbers::pi * (r_out * r_out * r_out - r_in * r_in * r_in);
    const double ideal = pairs * V_k / V;
    const double g_frame = static_cast<double>(frame_counts_[k]) / ideal;

    counts_[k] += frame_counts_[k];
    ideal_counts_[k] += ideal;
    const double delta = g_frame - g_mean_[k];
    g_mean_[k] += delta / static_cast<double>(frames_);
    g_m2_[k] += delta * (g_frame - g_mean_[k]);
  }
}

PairDistribution PairDistributionAccumulator::result() const {
  PairDistribution out;
  out.fiber_length = fiber_length_;
  out.bin_width = bin_width_;
  out.frames = frames_;
  const std::size_t n = g_mean_.size();
  out.r_over_L.resize(n);
  out.g.assign(n, 0.0);
  out.g_error.assign(n, 0.0);
  out.pairs = counts_;
  out.ideal_pairs = ideal_counts_;
  for (std::size_t k = 0; k < n; ++k) {
    out.r_over_L[k] = (static_cast<double>(k) + 0.5) * bin_width_ / fiber_length_;
  }
  if (frames_ == 0) return out;

  const auto frames = static_cast<double>(frames_);
  for (std::size_t k = 0; k < n; ++k) {
    out.g[k] = g_mean_[k];
    if (frames_ >= 2) {
      out.g_error[k] = std::sqrt(g_m2_[k] / (frames - 1.0) / frames);
    } else {
      out.g_error[k] = std::sqrt(static_cast<double>(counts_[k])) / ideal_counts_[k];
    }
  }
  return out;
}

PairDistribution pool_realisations(std::span<const PairDistribution> parts) {
  if (parts.empty()) throw std::invalid_argument("pair distribution: no realisations to pool");
  const PairDistribution& first = parts.front();
  for (const PairDistribution& p : parts) {
    if (p.r_over_L.size() != first.r_over_L.size() || p.pairs.size() != first.r_over_L.size() ||
        p.ideal_pairs.size() != first.r_over_L.size() ||
        std::abs(p.bin_width - first.bin_width) > 1e-12 * first.bin_width ||
        std::abs(p.fiber_length - first.fiber_length) > 1e-12 * first.fiber_length) {
      throw std::invalid_argument(fmt::format(
          "pair distribution: cannot pool {} bins of {} b with {} bins of {} b", p.r_over_L.size(),
          p.bin_width, first.r_over_L.size(), first.bin_width));
    }
  }
  if (parts.size() == 1) return first;

  PairDistribution out;
  out.fiber_length = first.fiber_length;
  out.bin_width = first.bin_width;
  out.r_over_L = first.r_over_L;
  const std::size_t n = first.r_over_L.size();
  out.g.assign(n, 0.0);
  out.g_error.assign(n, 0.0);
  out.pairs.assign(n, 0);
  out.ideal_pairs.assign(n, 0.0);
  for (const PairDistribution& p : parts) {
    out.frames += p.frames;
    for (std::size_t k = 0; k < n; ++k) {
      out.pairs[k] += p.pairs[k];
      out.ideal_pairs[k] += p.ideal_pairs[k];
    }
  }
  const auto R = static_cast<double>(parts.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (!(out.ideal_pairs[k] > 0.0)) continue;
    out.g[k] = static_cast<double>(out.pairs[k]) / out.ideal_pairs[k];
    double spread = 0.0;
    for (const PairDistribution& p : parts) {
      const double w = p.ideal_pairs[k] / out.ideal_pairs[k];
      const double g_i = p.ideal_pairs[k] > 0.0 ? static_cast<double>(p.pairs[k]) / p.ideal_pairs[k] : 0.0;
      spread += w * w * (g_i - out.g[k]) * (g_i - out.g[k]);
    }
    out.g_error[k] = std::sqrt(spread * R / (R - 1.0));
  }
  return out;
}

ClosePairsKept close_pairs_kept(std::span<const Vec3> first, const LeesEdwardsBox& first_box,
                                std::span<const Vec3> last, const LeesEdwardsBox& last_box,
                                double radius) {
  if (first.size() != last.size()) {
    throw std::invalid_argument(fmt::format(
        "close pairs: {} centres in the first frame, {} in the last", first.size(), last.size()));
  }
  if (std::abs(first_box.side - last_box.side) > 1e-12 * first_box.side) {
    throw std::invalid_argument(fmt::format("close pairs: box sides {} b and {} b differ",
                                            first_box.side, last_box.side));
  }
  const double r2 = radius * radius;
  ClosePairsKept out;
  std::int64_t kept = 0;
  for (std::size_t i = 0; i + 1 < first.size(); ++i)
    for (std::size_t j = i + 1; j < first.size(); ++j) {
      if (first_box.minimum_image(first[j] - first[i]).squaredNorm() >= r2) continue;
      ++out.pairs;
      if (last_box.minimum_image(last[j] - last[i]).squaredNorm() < r2) ++kept;
    }
  if (out.pairs > 0) out.kept = static_cast<double>(kept) / static_cast<double>(out.pairs);
  return out;
}

double g_first_bin(const PairDistribution& g) {
  if (g.g.empty()) throw std::invalid_argument("pair distribution: no bins");
  return g.g.front();
}

bool is_flocculated(const PairDistribution& g, double threshold) {
  return g_first_bin(g) >= threshold;
}

BandPairs centre_pairs_in_band(std::span<const Vec3> centers, const LeesEdwardsBox& box,
                               double r_lo, double r_hi) {
  if (!(r_lo >= 0.0 && r_lo < r_hi && r_hi <= 0.5 * box.side))
    throw std::invalid_argument("centre_pairs_in_band: needs 0 <= r_lo < r_hi <= side/2");
  if (centers.size() < 2) throw std::invalid_argument("centre_pairs_in_band: fewer than two centres");
  const std::size_t n = centers.size();
  BandPairs b;
  const double lo2 = r_lo * r_lo, hi2 = r_hi * r_hi;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d2 = box.minimum_image(centers[j] - centers[i]).squaredNorm();
      b.pairs += (d2 >= lo2 && d2 < hi2) ? 1 : 0;
    }
  const double shell = 4.0 / 3.0 * std::numbers::pi * (r_hi * r_hi * r_hi - r_lo * r_lo * r_lo);
  b.ideal = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1) * shell /
            (box.side * box.side * box.side);
  return b;
}

TrailingBand trailing_band(std::span<const double> strain, std::span<const BandPairs> per_frame,
                           std::size_t k, double window) {
  if (strain.size() != per_frame.size() || k >= strain.size())
    throw std::invalid_argument("trailing_band: frame out of range or spans of different lengths");
  TrailingBand t;
  const double from = strain[k] - window;
  for (std::size_t j = k + 1; j-- > 0;) {
    if (j < k && strain[j] < from - 1e-9 * std::max(1.0, std::abs(from))) break;
    t.pooled.pairs += per_frame[j].pairs;
    t.pooled.ideal += per_frame[j].ideal;
    t.from_strain = strain[j];
    ++t.frames;
  }
  return t;
}

}  // namespace flocsim
