// Whole flocs: a planted floc across the top face of a Lees–Edwards box comes out contiguous,
// each fiber moved by a lattice vector; a floc closed through the boundary stays wrapped. A floc
// extracted into a box of its own is contiguous, centred, and cut open if it spanned.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "metrics/floc_unwrap.h"

namespace flocsim {
namespace {

// Fibers of two segments along x, half-length 2 b: centres at com -+ (2, 0, 0).
State rods(const std::vector<Vec3>& centres) {
  State s;
  s.segments_per_fiber = 2;
  for (const Vec3& c : centres)
    for (double dx : {-2.0, 2.0}) {
      s.r.push_back(c + Vec3(dx, 0, 0));
      s.q.push_back(Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX()));
    }
  return s;
}

Contact touching(int seg_a, int seg_b) {
  Contact c;
  c.n = c.G_a = c.G_b = Vec3::Zero();  // geometry unused here
  c.seg_a = seg_a;
  c.seg_b = seg_b;
  return c;
}

TEST(FlocUnwrap, FlocAcrossTheTopFaceComesOutContiguous) {
  const LeesEdwardsBox box{30.0, 9.0, 1.0};
  // A chain of four fibers climbing through z = L, each 1 b further in x and 2.2 b higher than
  // the last; the two above the top face are stored wrapped: z - L, x - delta.
  const Vec3 step(1.0, 0.0, 2.2);
  std::vector<Vec3> unwrapped_truth;
  for (int i = 0; i < 4; ++i) unwrapped_truth.push_back(Vec3(10, 15, 27) + i * step);
  std::vector<Vec3> stored = unwrapped_truth;
  for (Vec3& c : stored) c += box.wrap_shift(c);
  stored.push_back(Vec3(20, 5, 10));  // an isolated fiber
  ASSERT_LT(stored[2].z(), 5.0);      // really cut by the top face
  const State s = rods(stored);
  const FlocUnwrap u = unwrap_flocs(s, box, {touching(1, 2), touching(3, 4), touching(5, 6)});

  ASSERT_EQ(u.floc_of_fiber, (std::vector<int>{0, 0, 0, 0, -1}));
  EXPECT_FALSE(u.floc_spans(0));
  int moved = 0;
  Vec3 centroid = Vec3::Zero();
  for (int f = 0; f < 5; ++f) {
    const auto i = static_cast<std::size_t>(f);
    const auto [mx, my, nz] = u.image[i];
    // Exactly a lattice vector (mx L + nz delta, my L, nz L).
    const Vec3 lattice(mx * box.side + nz * box.offset, my * box.side, nz * box.side);
    EXPECT_EQ(u.shift[i], lattice) << "fiber " << f;
    if (u.shift[i] != Vec3::Zero()) ++moved;
    if (f < 4) centroid += (fiber_center(s, f) + u.shift[i]) / 4.0;
  }
  EXPECT_GE(moved, 2);  // one side of the face has moved to meet the other
  EXPECT_EQ(u.shift[4], Vec3::Zero());
  // Contiguous: consecutive centres differ by the planted step, not by a box length. 1e-12 b:
  // sums of a few numbers of order 30 b.
  for (int f = 0; f + 1 < 4; ++f) {
    const Vec3 d = (fiber_center(s, f + 1) + u.shift[static_cast<std::size_t>(f + 1)]) -
                   (fiber_center(s, f) + u.shift[static_cast<std::size_t>(f)]);
    EXPECT_NEAR((d - step).norm(), 0.0, 1e-12) << "fibers " << f << ", " << f + 1;
  }
  // Centred on itself: the centroid lies inside the box.
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(centroid[a], 0.0);
    EXPECT_LT(centroid[a], box.side);
  }
}

TEST(FlocUnwrap, FlocJoinedToItsOwnImageSpansAndStaysWrapped) {
  const LeesEdwardsBox box{12.0, 0.0, 1.0};
  // Three rods end to end along x around the whole box: the last touches the first through
  // the x face, closing a loop of contacts through the boundary.
  const State s = rods({{2, 6, 6}, {6, 6, 6}, {10, 6, 6}, {6, 1, 1}});
  const FlocUnwrap u = unwrap_flocs(s, box, {touching(1, 2), touching(3, 4), touching(5, 0)});
  ASSERT_EQ(u.floc_of_fiber, (std::vector<int>{0, 0, 0, -1}));
  EXPECT_TRUE(u.floc_spans(0));
  EXPECT_TRUE(u.spans[0][0]);
  EXPECT_FALSE(u.spans[0][1]);
  EXPECT_FALSE(u.spans[0][2]);
  for (const Vec3& shift : u.shift) EXPECT_EQ(shift, Vec3::Zero());
}

// Checks of an extracted floc: each segment moved by the same vector as the rest of its fiber
// (a lattice vector of the source box plus the common translation), every segment end and its
// radius at least `margin` inside the new box, and the box as tight as that allows.
void expect_centred(const ExtractedFloc& e, double half_length, double radius, double margin) {
  double widest = 0.0;
  for (int axis_index = 0; axis_index < 3; ++axis_index) {
    double low = 1e300, high = -1e300;
    for (int i = 0; i < e.state.segments(); ++i) {
      const Vec3 half = half_length * axis(e.state.q[static_cast<std::size_t>(i)]);
      for (double sign : {-1.0, 1.0}) {
        const double x =
            e.state.r[static_cast<std::size_t>(i)][axis_index] + sign * half[axis_index];
        low = std::min(low, x - radius);
        high = std::max(high, x + radius);
      }
    }
    // 1e-9 b: coordinates of order 100 b moved by sums of a few such numbers.
    EXPECT_GE(low, margin - 1e-9) << "axis " << axis_index;
    EXPECT_LE(high, e.box_side - margin + 1e-9) << "axis " << axis_index;
    widest = std::max(widest, high - low);
  }
  EXPECT_NEAR(e.box_side, widest + 2.0 * margin, 1e-9);
}

TEST(ExtractFloc, AFlocAcrossTheTopFaceComesOutWholeAndCentred) {
  const LeesEdwardsBox box{30.0, 9.0, 1.0};
  const Vec3 step(1.0, 0.0, 2.2);
  std::vector<Vec3> stored;
  for (int i = 0; i < 4; ++i) stored.push_back(Vec3(10, 15, 27) + i * step);
  for (Vec3& c : stored) c += box.wrap_shift(c);
  stored.insert(stored.begin(), Vec3(20, 5, 10));  // an isolated fiber first: not extracted
  const State s = rods(stored);
  const ExtractedFloc e = extract_floc(
      s, box, {touching(3, 4), touching(5, 6), touching(7, 8)}, 0, 2.0, 1.0, 6.0);

  EXPECT_FALSE(e.spanned);
  ASSERT_EQ(e.fibers, (std::vector<int>{1, 2, 3, 4}));
  ASSERT_EQ(e.state.fibers(), 4);
  EXPECT_EQ(e.state.strain, 0.0);
  // Contiguous: consecutive centres differ by the planted step (1e-12 b, as above), and each
  // fiber's segments keep their own geometry (a rod of half-length 2 along x).
  for (int f = 0; f + 1 < 4; ++f)
    EXPECT_NEAR((fiber_center(e.state, f + 1) - fiber_center(e.state, f) - step).norm(), 0.0,
                1e-12);
  for (int f = 0; f < 4; ++f)
    EXPECT_NEAR((e.state.r[static_cast<std::size_t>(2 * f + 1)] -
                 e.state.r[static_cast<std::size_t>(2 * f)] - Vec3(4, 0, 0)).norm(), 0.0, 1e-12);
  expect_centred(e, 2.0, 1.0, 6.0);
  // Wrong ids are refused, naming how many flocs there are.
  EXPECT_THROW(extract_floc(s, box, {touching(3, 4)}, 1, 2.0, 1.0, 6.0), std::invalid_argument);
}

TEST(ExtractFloc, AFlocJoinedToItsOwnImageComesOutCutOpen) {
  const LeesEdwardsBox box{12.0, 0.0, 1.0};
  const State s = rods({{2, 6, 6}, {6, 6, 6}, {10, 6, 6}, {6, 1, 1}});
  const ExtractedFloc e =
      extract_floc(s, box, {touching(1, 2), touching(3, 4), touching(5, 0)}, 0, 2.0, 1.0, 3.0);
  EXPECT_TRUE(e.spanned);
  ASSERT_EQ(e.fibers, (std::vector<int>{0, 1, 2}));
  // One copy of each rod, end to end along x as the walk reached them: the three centres are
  // 4 b apart in some order (the ring is cut at one of its three contacts), spanning 8 b.
  std::vector<double> x;
  for (int f = 0; f < 3; ++f) x.push_back(fiber_center(e.state, f).x());
  std::sort(x.begin(), x.end());
  EXPECT_NEAR(x[1] - x[0], 4.0, 1e-12);
  EXPECT_NEAR(x[2] - x[1], 4.0, 1e-12);
  expect_centred(e, 2.0, 1.0, 3.0);
  // Rods 8 b long (two segments of half-length 2) with centres over 8 b: ends 16 b apart, 18 b
  // with the radius, the widest axis; so the box is 18 + 2 * 3.
  EXPECT_NEAR(e.box_side, 24.0, 1e-12);
}

}  // namespace
}  // namespace flocsim
