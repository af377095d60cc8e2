// A bounded least-recently-used store of dense n-vectors keyed by an
// integer, for SmwConstraintSolver's unit columns A^-1 e_v (one per patch
// vertex v): a point constraint in triangle (a, b, c) with barycentric
// weights alpha has the Schur column A^-1 c = sum_i alpha_i A^-1 e_{v_i}, so
// with the three columns of its triangle cached, moving a constraint inside
// the triangle costs no solve, and entering a neighbouring triangle solves
// only the vertex it does not share.
//
// The budget is in bytes (a column is 8 n bytes: 800 KB at 100k vertices)
// and bounds the columns kept between calls; one fetch() may hold more when
// it asks for more keys at once. Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace depict::texture {

class ColumnCache {
 public:
  static constexpr std::size_t kDefaultBudgetBytes = std::size_t{64} << 20;  // 64 MiB

  explicit ColumnCache(std::size_t budget_bytes = kDefaultBudgetBytes) : budget_bytes_(budget_bytes) {}

  // Drops every column; later columns have `rows` entries.
  void reset(Eigen::Index rows);
  // New budget; evicts the least recently used columns beyond it.
  void set_budget(std::size_t bytes);
  std::size_t budget() const { return budget_bytes_; }

  // Computes the columns of `keys` that are missing, all in ONE call
  // compute(missing) -> rows by missing.size() matrix, stores them, and
  // returns the slot of each key (for column()). Keys may repeat. The
  // columns of these keys become the most recently used; older ones are
  // evicted to stay within the budget (never one of these keys). If compute
  // throws, the cache is as before.
  std::vector<int> fetch(const std::vector<int>& keys,
                         const std::function<Eigen::MatrixXd(const std::vector<int>&)>& compute);

  Eigen::Ref<const Eigen::VectorXd> column(int slot) const { return pool_.col(slot); }
  bool contains(int key) const { return slot_of_.count(key) > 0; }
  int size() const { return static_cast<int>(slot_of_.size()); }
  // Columns kept between calls: budget / (8 rows), at least 1.
  int capacity() const;

  // Counters since construction: keys found, keys computed, columns evicted.
  std::int64_t hits() const { return hits_; }
  std::int64_t misses() const { return misses_; }
  std::int64_t evictions() const { return evictions_; }

 private:
  // A slot for a new column; when `limit` columns are held, evicts the
  // least recently used one last used before `now` first.
  int free_slot(int limit, std::uint64_t now);
  // The occupied slot least recently used before `before`, or -1.
  int least_recent(std::uint64_t before) const;
  void evict(int slot);

  std::size_t budget_bytes_;
  Eigen::Index rows_ = 0;
  Eigen::MatrixXd pool_;            // rows by allocated slots
  std::vector<int> key_of_slot_;    // -1 for a free slot
  std::vector<std::uint64_t> used_;  // last use of each slot
  std::unordered_map<int, int> slot_of_;
  std::vector<int> free_;            // unoccupied slots below key_of_slot_.size()
  std::uint64_t clock_ = 0;
  std::int64_t hits_ = 0, misses_ = 0, evictions_ = 0;
};

}  // namespace depict::texture
