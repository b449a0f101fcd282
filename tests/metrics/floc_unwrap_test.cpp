// Whole flocs: a planted floc across the top face of a Lees–Edwards box comes out contiguous,
// each fiber moved by a lattice vector; a floc closed through the boundary stays wrapped.
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace flocsim
