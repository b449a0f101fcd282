// Shared by the trajectory tests: a small system, deterministic frames and exact comparisons.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "io/h5md.h"
#include "model/params.h"

namespace flocsim::test {

// 4 fibers of 3 segments in a box of side 1.5 L.
inline Params small_params() {
  ModelSpec spec;
  spec.segments = 3;
  spec.aspect_ratio = 30.0;
  spec.fibers = 4;
  return make_params(spec);
}

// 30 fibers of 5 segments, as in scenes/quick.toml: frames of several HDF5 chunks and pages.
inline Params medium_params() {
  ModelSpec spec;
  spec.fibers = 30;
  return make_params(spec);
}

// Frame k of a made-up run: values with full 52-bit mantissas, so that any rounding shows.
inline State frame_state(const Params& p, std::int64_t k) {
  State s;
  s.segments_per_fiber = p.N_seg;
  const int n = p.N_fib * p.N_seg;
  for (int i = 0; i < n; ++i) {
    const double a = 0.1 * static_cast<double>(k) + 0.37 * i;
    s.r.emplace_back(p.box_side * std::sin(a) + 1.0 / 3.0, std::cos(a) / 7.0, std::exp(-a));
    s.q.push_back(
        Quat(std::cos(a), std::sin(a) / 3.0, std::sin(2 * a) / 5.0, 1.0 / (3.0 + a)).normalized());
  }
  s.strain = 0.25 * static_cast<double>(k) + 1e-13;
  s.step = 1250 * k;
  return s;
}

inline LeesEdwardsBox frame_box(const Params& p, const State& s) {
  return LeesEdwardsBox::at_strain(p.box_side, s.strain);
}

inline CheckpointExtras frame_extras(std::int64_t k) {
  CheckpointExtras e;
  e.doubles["nc_sum"] = {1.0 / 3.0 * static_cast<double>(k), -0.0, 1e-310};
  e.integers["rng"] = {static_cast<std::int64_t>(0x9e3779b97f4a7c15ull) ^ k, -1, k};
  return e;
}

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

inline void expect_same_state(const State& expected, const State& actual) {
  ASSERT_EQ(expected.r.size(), actual.r.size());
  ASSERT_EQ(expected.q.size(), actual.q.size());
  EXPECT_EQ(expected.segments_per_fiber, actual.segments_per_fiber);
  EXPECT_TRUE(same_bits(expected.strain, actual.strain));
  EXPECT_EQ(expected.step, actual.step);
  for (std::size_t i = 0; i < expected.r.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(same_bits(expected.r[i][c], actual.r[i][c])) << "r[" << i << "][" << c << "]";
    }
    ASSERT_TRUE(same_bits(expected.q[i].w(), actual.q[i].w())) << "q[" << i << "].w";
    ASSERT_TRUE(same_bits(expected.q[i].x(), actual.q[i].x())) << "q[" << i << "].x";
    ASSERT_TRUE(same_bits(expected.q[i].y(), actual.q[i].y())) << "q[" << i << "].y";
    ASSERT_TRUE(same_bits(expected.q[i].z(), actual.q[i].z())) << "q[" << i << "].z";
  }
}

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("flocsim_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace flocsim::test
