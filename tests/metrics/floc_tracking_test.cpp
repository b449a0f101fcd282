// Floc tracking on planted sequences whose events are known by construction.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "metrics/floc_tracking.h"

namespace flocsim {
namespace {

// Frame labels from floc memberships (fibers not listed are isolated). Labels are ranks by size,
// as find_flocs() gives them: they change with the ranking, never meaning identity.
std::vector<int> labels_of(int fibers, std::vector<std::vector<int>> flocs) {
  std::stable_sort(flocs.begin(), flocs.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  std::vector<int> labels(static_cast<std::size_t>(fibers), -1);
  for (std::size_t i = 0; i < flocs.size(); ++i)
    for (int f : flocs[i]) labels[static_cast<std::size_t>(f)] = static_cast<int>(i);
  return labels;
}

// 12 fibers. Frame 0: A = {0..3}, B = {4, 5}, C = {6, 7, 8}; 9..11 isolated.
// Frame 1: A and B merge; D = {9, 10} is born. Frame 2: the merged floc splits into {0..3} and
// {4, 5}; C falls apart (death). Frame 3: nothing changes but fiber 11 joins D.
std::vector<std::vector<int>> planted() {
  return {labels_of(12, {{0, 1, 2, 3}, {4, 5}, {6, 7, 8}}),
          labels_of(12, {{0, 1, 2, 3, 4, 5}, {6, 7, 8}, {9, 10}}),
          labels_of(12, {{0, 1, 2, 3}, {4, 5}, {9, 10}}),
          labels_of(12, {{0, 1, 2, 3}, {4, 5}, {9, 10, 11}})};
}
const std::vector<double> strains{0.0, 0.5, 1.0, 1.5};

TEST(FlocTracking, PlantedMergeSplitBirthDeath) {
  const FlocTracking t = track_flocs(planted(), strains);
  // Ids in order of appearance; frame 0 by size: A 0, C 1, B 2. D is 3, the split-off piece 4.
  const std::vector<std::vector<int>> expected_ids{
      {0, 0, 0, 0, 2, 2, 1, 1, 1, -1, -1, -1},
      {0, 0, 0, 0, 0, 0, 1, 1, 1, 3, 3, -1},
      {0, 0, 0, 0, 4, 4, -1, -1, -1, 3, 3, -1},
      {0, 0, 0, 0, 4, 4, -1, -1, -1, 3, 3, 3}};
  EXPECT_EQ(t.floc_id, expected_ids);

  ASSERT_EQ(t.events.size(), 4u);
  const auto& birth = t.events[0];
  EXPECT_EQ(birth.kind, FlocEventKind::birth);
  EXPECT_EQ(birth.frame, 1);
  EXPECT_DOUBLE_EQ(birth.strain, 0.5);
  EXPECT_TRUE(birth.from.empty());
  EXPECT_EQ(birth.to, std::vector<int>{3});
  const auto& merge = t.events[1];
  EXPECT_EQ(merge.kind, FlocEventKind::merge);
  EXPECT_EQ(merge.frame, 1);
  EXPECT_EQ(merge.from, (std::vector<int>{0, 2}));
  EXPECT_EQ(merge.to, std::vector<int>{0});  // the larger contributor keeps its id
  const auto& death = t.events[2];
  EXPECT_EQ(death.kind, FlocEventKind::death);
  EXPECT_EQ(death.frame, 2);
  EXPECT_EQ(death.from, std::vector<int>{1});
  const auto& split = t.events[3];
  EXPECT_EQ(split.kind, FlocEventKind::split);
  EXPECT_EQ(split.frame, 2);
  EXPECT_DOUBLE_EQ(split.strain, 1.0);
  EXPECT_EQ(split.from, std::vector<int>{0});
  EXPECT_EQ(split.to, (std::vector<int>{0, 4}));  // heir first, keeping the id

  ASSERT_EQ(t.lifetimes.size(), 5u);
  EXPECT_TRUE(t.lifetimes[0].alive_at_end);
  EXPECT_DOUBLE_EQ(t.lifetimes[0].lifetime(), 1.5);
  EXPECT_EQ(t.lifetimes[0].max_size, 6);
  EXPECT_FALSE(t.lifetimes[1].alive_at_end);  // C: seen in frames 0 and 1
  EXPECT_DOUBLE_EQ(t.lifetimes[1].lifetime(), 0.5);
  EXPECT_FALSE(t.lifetimes[2].alive_at_end);  // B: merged away after frame 0
  EXPECT_DOUBLE_EQ(t.lifetimes[2].lifetime(), 0.0);
  EXPECT_EQ(t.lifetimes[3].first_frame, 1);
  EXPECT_EQ(t.lifetimes[3].max_size, 3);
  EXPECT_EQ(t.lifetimes[4].first_frame, 2);
}

TEST(FlocTracking, IdsDoNotDependOnFiberOrderOrLabels) {
  const auto labels = planted();
  const FlocTracking reference = track_flocs(labels, strains);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    // Fiber f becomes fiber perm[f]; each frame's labels are renamed at random.
    std::vector<int> perm(12);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<std::vector<int>> shuffled(labels.size(), std::vector<int>(12));
    for (std::size_t k = 0; k < labels.size(); ++k) {
      std::vector<int> rename(12);
      std::iota(rename.begin(), rename.end(), 0);
      std::shuffle(rename.begin(), rename.end(), rng);
      for (std::size_t f = 0; f < 12; ++f) {
        const int l = labels[k][f];
        shuffled[k][static_cast<std::size_t>(perm[f])] = l < 0 ? -1 : rename[static_cast<std::size_t>(l)];
      }
    }
    const FlocTracking t = track_flocs(shuffled, strains);
    for (std::size_t k = 0; k < labels.size(); ++k)
      for (std::size_t f = 0; f < 12; ++f)
        ASSERT_EQ(t.floc_id[k][static_cast<std::size_t>(perm[f])], reference.floc_id[k][f])
            << "trial " << trial << ", frame " << k << ", fiber " << f;
    ASSERT_EQ(t.events.size(), reference.events.size());
    for (std::size_t e = 0; e < t.events.size(); ++e) {
      EXPECT_EQ(t.events[e].kind, reference.events[e].kind);
      EXPECT_EQ(t.events[e].from, reference.events[e].from);
      EXPECT_EQ(t.events[e].to, reference.events[e].to);
    }
  }
}

TEST(FlocTracking, RankSwapsAndFiberExchangeKeepIds) {
  // P = {0, 1, 2} and Q = {3, 4}; then Q grows past P (the size ranks swap) and fiber 2 hops
  // from P to Q. Neither floc loses the majority of its fibers: no event, the same two ids.
  const std::vector<std::vector<int>> labels{labels_of(8, {{0, 1, 2}, {3, 4}}),
                                             labels_of(8, {{0, 1, 2}, {3, 4, 5, 6}}),
                                             labels_of(8, {{0, 1}, {2, 3, 4, 5, 6}})};
  const FlocTracking t = track_flocs(labels, std::vector<double>{0, 1, 2});
  EXPECT_TRUE(t.events.empty());
  EXPECT_EQ(t.floc_id[2], (std::vector<int>{0, 0, 1, 1, 1, 1, 1, -1}));
  EXPECT_EQ(t.lifetimes.size(), 2u);
}

TEST(FlocTracking, RejectsFramesOfDifferentFiberCounts) {
  const std::vector<std::vector<int>> labels{{0, 0, -1}, {0, 0}};
  EXPECT_THROW(track_flocs(labels, std::vector<double>{0, 1}), std::invalid_argument);
  EXPECT_THROW(track_flocs(labels, std::vector<double>{0}), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim
