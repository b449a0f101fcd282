// Frame -> capsules: validation, colours, and the Lees–Edwards periodic images.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "render/scene.h"

namespace flocsim::render {
namespace {

// One straight fiber of `segments` segments along `axis`, centred at `centre`.
void add_straight_fiber(Frame& frame, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis,
                        int segments) {
  const int fiber = frame.fiber_index.empty() ? 0 : frame.fiber_index.back() + 1;
  const Eigen::Vector3d p = axis.normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), p);
  for (int s = 0; s < segments; ++s) {
    frame.position.push_back(centre +
                             (2.0 * frame.segment_half_length * (s - 0.5 * (segments - 1))) * p);
    frame.orientation.push_back(q);
    frame.fiber_index.push_back(fiber);
  }
}

Frame small_box() {
  Frame frame;
  frame.box_edges = Eigen::Vector3d(20, 20, 20);
  frame.segment_half_length = 2.0;
  return frame;
}

TEST(CapsuleScene, SegmentEndsFollowTheQuaternion) {
  Frame frame = small_box();
  add_straight_fiber(frame, {10, 10, 10}, {1, 0, 0}, 1);
  const std::vector<Capsule> capsules = fiber_capsules(frame, ColorMode::single, {1, 0, 0}, false);
  ASSERT_EQ(capsules.size(), 1u);
  EXPECT_LT((capsules[0].a - Eigen::Vector3f(8, 10, 10)).norm(), 1e-5f);
  EXPECT_LT((capsules[0].b - Eigen::Vector3f(12, 10, 10)).norm(), 1e-5f);
  EXPECT_FLOAT_EQ(capsules[0].radius, 1.0f);
}

TEST(CapsuleScene, MalformedFramesAreRejected) {
  Frame frame = small_box();
  add_straight_fiber(frame, {10, 10, 10}, {1, 0, 0}, 2);
  Frame gap = frame;
  gap.fiber_index = {1, 1};  // fibers must be numbered from 0
  EXPECT_THROW(validate_frame(gap), std::invalid_argument);
  Frame sizes = frame;
  sizes.orientation.pop_back();
  EXPECT_THROW(validate_frame(sizes), std::invalid_argument);
  Frame flocs = frame;
  flocs.floc_id = {0, 1};  // one fiber, two ids
  EXPECT_THROW(validate_frame(flocs), std::invalid_argument);
  EXPECT_THROW(fiber_capsules(frame, ColorMode::per_floc, {}, false), std::invalid_argument);
  EXPECT_EQ(validate_frame(frame), 1);
}

TEST(CapsuleScene, PaletteKeepsNeighboursApart) {
  // Consecutive indices (and those two apart) differ clearly in colour.
  for (int i = 0; i < 200; ++i) {
    EXPECT_GT((palette_color(i) - palette_color(i + 1)).norm(), 0.2f) << i;
    EXPECT_GT((palette_color(i) - palette_color(i + 2)).norm(), 0.1f) << i;
  }
}

TEST(CapsuleScene, FlocColoursShareWithinAFlocAndIsolatedIsGrey) {
  Frame frame = small_box();
  for (double y : {4.0, 8.0, 12.0}) add_straight_fiber(frame, {10, y, 10}, {1, 0, 0}, 1);
  frame.floc_id = {3, 3, -1};
  const std::vector<Capsule> capsules = fiber_capsules(frame, ColorMode::per_floc, {}, false);
  EXPECT_EQ(capsules[0].color, capsules[1].color);
  EXPECT_EQ(capsules[2].color, isolated_color);
}

TEST(CapsuleScene, ClassColoursFollowEachFibersClassOverAllItsSegments) {
  // Fibers of 1, 3 and 2 segments in classes 0, 1, 0 (a polydisperse frame).
  Frame frame = small_box();
  add_straight_fiber(frame, {10, 4, 10}, {1, 0, 0}, 1);
  add_straight_fiber(frame, {10, 8, 10}, {1, 0, 0}, 3);
  add_straight_fiber(frame, {10, 12, 10}, {1, 0, 0}, 2);
  frame.fiber_class = {0, 1, 0};
  const std::vector<Capsule> capsules = fiber_capsules(frame, ColorMode::per_class, {}, false);
  ASSERT_EQ(capsules.size(), 6u);
  const std::vector<int> class_of_segment = {0, 1, 1, 1, 0, 0};
  for (std::size_t i = 0; i < capsules.size(); ++i)
    EXPECT_EQ(capsules[i].color, class_color(class_of_segment[i])) << i;
  EXPECT_GT((class_color(0) - class_color(1)).norm(), 0.5f);
  EXPECT_STREQ(class_color_name(1), "blue");
  Frame wrong = frame;
  wrong.fiber_class = {0, 1};  // three fibers, two classes given
  EXPECT_THROW(validate_frame(wrong), std::invalid_argument);
  frame.fiber_class.clear();  // a monodisperse frame: every fiber in class 0
  EXPECT_EQ(fiber_capsules(frame, ColorMode::per_class, {}, false)[2].color, class_color(0));
}

TEST(CapsuleScene, FiberAcrossTheTopFaceHasALeesEdwardsShiftedImage) {
  Frame frame = small_box();
  frame.le_offset = 5.0;
  // Segment axes z in [14, 18] and [18, 22] (radius 1): the second crosses z = 20.
  add_straight_fiber(frame, {10, 10, 18}, {0, 0, 1}, 2);
  const std::vector<Capsule> capsules = fiber_capsules(frame, ColorMode::per_fiber, {}, true);
  // The only image reaching into the box is the z- one, shifted by (-le_offset, 0, -Lz); of it
  // only the second segment reaches into the box (axis z in [-2, 2]), trimmed to z >= -1 (the
  // box grown by the radius).
  ASSERT_EQ(capsules.size(), 3u);
  EXPECT_FALSE(capsules[0].clip_to_box);
  EXPECT_FALSE(capsules[1].clip_to_box);
  EXPECT_TRUE(capsules[2].clip_to_box);
  EXPECT_LT((capsules[2].a - Eigen::Vector3f(5, 10, -1)).norm(), 1e-5f);
  EXPECT_LT((capsules[2].b - capsules[1].b - Eigen::Vector3f(-5, 0, -20)).norm(), 1e-5f);
  EXPECT_EQ(capsules[2].color, capsules[1].color);
}

TEST(CapsuleScene, FiberInsideTheBoxHasNoImages) {
  Frame frame = small_box();
  add_straight_fiber(frame, {10, 10, 10}, {1, 1, 0}, 2);
  EXPECT_EQ(fiber_capsules(frame, ColorMode::per_fiber, {}, true).size(), 2u);
}

TEST(CapsuleScene, BoxEdgesAreTheTwelveEdges) {
  const std::vector<Capsule> edges = box_edge_capsules({1, 2, 3}, 0.1f, {0, 0, 0});
  ASSERT_EQ(edges.size(), 12u);
  float total_length = 0;
  for (const Capsule& e : edges) total_length += (e.b - e.a).norm();
  EXPECT_FLOAT_EQ(total_length, 4.0f * (1 + 2 + 3));
  const Eigen::AlignedBox3f box = bounds(edges);
  EXPECT_LT((box.min() - Eigen::Vector3f::Constant(-0.1f)).norm(), 1e-6f);
  EXPECT_LT((box.max() - Eigen::Vector3f(1.1f, 2.1f, 3.1f)).norm(), 1e-6f);
}

}  // namespace
}  // namespace flocsim::render
