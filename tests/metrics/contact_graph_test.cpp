// Flocs and <n_c> of a hand-built contact graph: two chains, a triangle, isolated fibers and
// self-contacts that must link nothing. Every expected value is exact (integer graph results).
#include "metrics/contact_graph.h"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace flocsim {
namespace {

constexpr int kSegmentsPerFiber = 3;  // segment s belongs to fiber s / 3
constexpr int kFibers = 13;

int seg(int fiber, int i) { return fiber * kSegmentsPerFiber + i; }

// chain {0, 1, 2, 3} (4 fibers), chain {5, 6, 7} and triangle {9, 10, 11} (3 fibers each: the
// tie goes to the smaller first fiber, 5), isolated 4 and 8 with self-contacts, 12 untouched.
std::vector<SegmentPair> graph_contacts() {
  return {
      {seg(2, 0), seg(3, 2)}, {seg(3, 1), seg(0, 0)}, {seg(0, 2), seg(1, 1)},
      {seg(1, 0), seg(0, 1)},                          // a second contact between 0 and 1
      {seg(6, 0), seg(5, 2)}, {seg(6, 2), seg(7, 0)},  // chain 5-6-7; first pair listed with i > j
      {seg(9, 1), seg(10, 1)}, {seg(10, 2), seg(11, 0)}, {seg(11, 2), seg(9, 0)},
      {seg(4, 0), seg(4, 2)}, {seg(8, 0), seg(8, 2)},  // self-contacts
  };
}
constexpr int kInterFiberContacts = 9;

TEST(ContactGraph, ContactsPerFiberCountsOnlyContactsBetweenDifferentFibers) {
  const auto contacts = graph_contacts();
  EXPECT_EQ(inter_fiber_contacts(contacts, kSegmentsPerFiber), kInterFiberContacts);
  EXPECT_DOUBLE_EQ(contacts_per_fiber(contacts, kSegmentsPerFiber, kFibers),
                   2.0 * kInterFiberContacts / kFibers);
  EXPECT_DOUBLE_EQ(contacts_per_fiber({}, kSegmentsPerFiber, kFibers), 0.0);
  EXPECT_THROW(contacts_per_fiber(contacts, kSegmentsPerFiber, 0), std::invalid_argument);
  EXPECT_THROW(contacts_per_fiber(contacts, 0, kFibers), std::invalid_argument);
}

TEST(ContactGraph, FiberPairsAreDistinctOrderedAndSkipSelfContacts) {
  const std::vector<FiberPair> pairs = fibers_in_contact(graph_contacts(), kSegmentsPerFiber);
  const std::vector<std::pair<int, int>> expected = {{0, 1}, {0, 3},  {2, 3},   {5, 6},
                                                     {6, 7}, {9, 10}, {9, 11}, {10, 11}};
  ASSERT_EQ(pairs.size(), expected.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(pairs[k].a, expected[k].first) << k;
    EXPECT_EQ(pairs[k].b, expected[k].second) << k;
  }
}

TEST(ContactGraph, FlocsAreComponentsNumberedBySizeThenSmallestFiber) {
  const Flocs flocs = find_flocs(kFibers, fibers_in_contact(graph_contacts(), kSegmentsPerFiber));
  EXPECT_EQ(flocs.fibers, kFibers);
  EXPECT_EQ(flocs.sizes, (std::vector<int>{4, 3, 3}));
  EXPECT_EQ(flocs.count(), 3);
  //                                 0  1  2  3   4  5  6  7   8  9 10 11  12
  EXPECT_EQ(flocs.floc_of_fiber, (std::vector<int>{0, 0, 0, 0, -1, 1, 1, 1, -1, 2, 2, 2, -1}));
  EXPECT_DOUBLE_EQ(flocs.largest_share(), 4.0 / kFibers);
}

TEST(ContactGraph, FlocNumberingDoesNotDependOnContactOrder) {
  const Flocs reference =
      find_flocs(kFibers, fibers_in_contact(graph_contacts(), kSegmentsPerFiber));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<SegmentPair> contacts = graph_contacts();
    std::shuffle(contacts.begin(), contacts.end(), rng);
    for (SegmentPair& c : contacts) {
      if (rng() % 2) std::swap(c.i, c.j);
    }
    std::vector<FiberPair> pairs;  // raw, with duplicates and self pairs, unsorted
    for (const SegmentPair c : contacts) {
      pairs.push_back({c.i / kSegmentsPerFiber, c.j / kSegmentsPerFiber});
    }
    const Flocs flocs = find_flocs(kFibers, pairs);
    EXPECT_EQ(flocs.sizes, reference.sizes);
    EXPECT_EQ(flocs.floc_of_fiber, reference.floc_of_fiber);
  }
}

TEST(ContactGraph, NoContactsMeansNoFlocs) {
  const Flocs flocs = find_flocs(4, {});
  EXPECT_TRUE(flocs.sizes.empty());
  EXPECT_EQ(flocs.floc_of_fiber, (std::vector<int>{-1, -1, -1, -1}));
  EXPECT_EQ(flocs.largest_share(), 0.0);
  EXPECT_EQ(find_flocs(0, {}).count(), 0);
}

TEST(ContactGraph, OneFlocOfEveryFiberHasShareOne) {
  std::vector<FiberPair> chain;
  for (int f = 0; f + 1 < 100; ++f) chain.push_back({f + 1, f});
  const Flocs flocs = find_flocs(100, chain);
  EXPECT_EQ(flocs.sizes, (std::vector<int>{100}));
  EXPECT_DOUBLE_EQ(flocs.largest_share(), 1.0);
  EXPECT_TRUE(std::all_of(flocs.floc_of_fiber.begin(), flocs.floc_of_fiber.end(),
                          [](int id) { return id == 0; }));
}

TEST(ContactGraph, RejectsFibersOutOfRange) {
  const std::vector<FiberPair> bad = {{0, 4}};
  EXPECT_THROW(find_flocs(4, bad), std::out_of_range);
  const std::vector<FiberPair> negative = {{-1, 2}};
  EXPECT_THROW(find_flocs(4, negative), std::out_of_range);
}

}  // namespace
}  // namespace flocsim
