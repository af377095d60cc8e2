// Tests for depict/texture/column_cache.h: hits and misses, one compute call
// per fetch, least-recently-used eviction within the byte budget.
#include "depict/texture/column_cache.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace depict::texture {
namespace {

constexpr Eigen::Index kRows = 8;
constexpr std::size_t kColumnBytes = sizeof(double) * kRows;

// Column of key k: every entry k + row / 10, so a slot's content names its key.
Eigen::MatrixXd columns_of(const std::vector<int>& keys) {
  Eigen::MatrixXd X(kRows, static_cast<Eigen::Index>(keys.size()));
  for (std::size_t j = 0; j < keys.size(); ++j)
    for (Eigen::Index i = 0; i < kRows; ++i) X(i, static_cast<Eigen::Index>(j)) = keys[j] + 0.1 * static_cast<double>(i);
  return X;
}

struct Counting {
  std::vector<std::vector<int>> calls;
  std::vector<int> slots(ColumnCache& cache, const std::vector<int>& keys) {
    return cache.fetch(keys, [&](const std::vector<int>& missing) {
      calls.push_back(missing);
      return columns_of(missing);
    });
  }
};

void expect_holds(const ColumnCache& cache, const std::vector<int>& keys, const std::vector<int>& slots) {
  ASSERT_EQ(keys.size(), slots.size());
  for (std::size_t j = 0; j < keys.size(); ++j)
    EXPECT_EQ(Eigen::VectorXd(cache.column(slots[j])), columns_of({keys[j]}).col(0)) << "key " << keys[j];
}

TEST(ColumnCache, ComputesOnlyMissingKeysInOneCall) {
  ColumnCache cache(100 * kColumnBytes);
  cache.reset(kRows);
  Counting c;
  std::vector<int> keys = {3, 5, 3, 9};
  expect_holds(cache, keys, c.slots(cache, keys));
  ASSERT_EQ(c.calls.size(), 1u);
  EXPECT_EQ(c.calls[0], (std::vector<int>{3, 5, 9}));  // a repeated key is computed once
  keys = {5, 9, 11};
  expect_holds(cache, keys, c.slots(cache, keys));
  ASSERT_EQ(c.calls.size(), 2u);
  EXPECT_EQ(c.calls[1], (std::vector<int>{11}));
  keys = {9, 3};
  expect_holds(cache, keys, c.slots(cache, keys));
  EXPECT_EQ(c.calls.size(), 2u);  // all hits: no call
  EXPECT_EQ(cache.misses(), 4);
  EXPECT_EQ(cache.hits(), 4);
  EXPECT_EQ(cache.size(), 4);
}

TEST(ColumnCache, EvictsTheLeastRecentlyUsedWithinTheBudget) {
  ColumnCache cache(3 * kColumnBytes);
  cache.reset(kRows);
  EXPECT_EQ(cache.capacity(), 3);
  Counting c;
  c.slots(cache, {1});
  c.slots(cache, {2});
  c.slots(cache, {3});
  c.slots(cache, {1});  // 1 is now more recent than 2 and 3
  std::vector<int> keys = {4};
  expect_holds(cache, keys, c.slots(cache, keys));  // evicts 2
  EXPECT_TRUE(cache.contains(1));
  EXPECT_FALSE(cache.contains(2));
  EXPECT_TRUE(cache.contains(3));
  EXPECT_TRUE(cache.contains(4));
  EXPECT_EQ(cache.evictions(), 1);
  // Every kept column still holds its own key's values after the reuse of a slot.
  keys = {1, 3, 4};
  expect_holds(cache, keys, c.slots(cache, keys));
  EXPECT_EQ(c.calls.size(), 4u);
  // A fetch larger than the budget holds all its keys (never evicting one
  // of them), and the next fetch that computes shrinks back to the budget.
  keys = {10, 11, 12, 13, 14};
  expect_holds(cache, keys, c.slots(cache, keys));
  EXPECT_EQ(cache.size(), 5);
  for (int k : {1, 3, 4}) EXPECT_FALSE(cache.contains(k));
  keys = {14, 20};
  expect_holds(cache, keys, c.slots(cache, keys));
  EXPECT_EQ(cache.size(), 3);
  EXPECT_TRUE(cache.contains(14));
  EXPECT_TRUE(cache.contains(20));
}

TEST(ColumnCache, SmallerBudgetAndResetDropColumns) {
  ColumnCache cache(10 * kColumnBytes);
  cache.reset(kRows);
  Counting c;
  c.slots(cache, {1, 2, 3, 4, 5});
  c.slots(cache, {5, 1});  // 1 and 5 most recent
  cache.set_budget(2 * kColumnBytes);
  EXPECT_EQ(cache.size(), 2);
  EXPECT_TRUE(cache.contains(1));
  EXPECT_TRUE(cache.contains(5));
  std::vector<int> keys = {5, 1, 6};
  expect_holds(cache, keys, c.slots(cache, keys));
  cache.reset(kRows);
  EXPECT_EQ(cache.size(), 0);
  EXPECT_FALSE(cache.contains(5));
}

TEST(ColumnCache, AFailedComputeChangesNothing) {
  ColumnCache cache(10 * kColumnBytes);
  cache.reset(kRows);
  Counting c;
  c.slots(cache, {1, 2});
  EXPECT_THROW(cache.fetch({2, 3}, [](const std::vector<int>&) -> Eigen::MatrixXd { throw std::runtime_error("x"); }),
               std::runtime_error);
  EXPECT_EQ(cache.size(), 2);
  EXPECT_FALSE(cache.contains(3));
  // A compute of the wrong shape is a programming error, reported as such.
  EXPECT_THROW(cache.fetch({4}, [](const std::vector<int>&) { return Eigen::MatrixXd(kRows, 2); }), std::logic_error);
  EXPECT_FALSE(cache.contains(4));
}

}  // namespace
}  // namespace depict::texture
