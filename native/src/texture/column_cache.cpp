#include "depict/texture/column_cache.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace depict::texture {

void ColumnCache::reset(Eigen::Index rows) {
  rows_ = rows;
  pool_.resize(rows, 0);
  key_of_slot_.clear();
  used_.clear();
  slot_of_.clear();
  free_.clear();
}

int ColumnCache::capacity() const {
  const std::size_t column_bytes = sizeof(double) * static_cast<std::size_t>(std::max<Eigen::Index>(rows_, 1));
  return static_cast<int>(std::clamp<std::size_t>(budget_bytes_ / column_bytes, 1, 1 << 30));
}

void ColumnCache::evict(int slot) {
  slot_of_.erase(key_of_slot_[slot]);
  key_of_slot_[slot] = -1;
  free_.push_back(slot);
  ++evictions_;
}

int ColumnCache::least_recent(std::uint64_t before) const {
  int oldest = -1;
  for (int s = 0; s < static_cast<int>(key_of_slot_.size()); ++s)
    if (key_of_slot_[s] >= 0 && used_[s] < before && (oldest < 0 || used_[s] < used_[oldest])) oldest = s;
  return oldest;
}

int ColumnCache::free_slot(int limit, std::uint64_t now) {
  if (size() >= limit) {
    const int oldest = least_recent(now);
    if (oldest < 0) throw std::logic_error("ColumnCache: no column to evict");
    evict(oldest);
  }
  if (!free_.empty()) {
    const int slot = free_.back();
    free_.pop_back();
    return slot;
  }
  const int slot = static_cast<int>(key_of_slot_.size());
  if (slot >= pool_.cols()) {
    const Eigen::Index grown = std::min<Eigen::Index>(limit, std::max<Eigen::Index>(4, 2 * pool_.cols()));
    pool_.conservativeResize(rows_, std::max<Eigen::Index>(grown, slot + 1));
  }
  key_of_slot_.push_back(-1);
  used_.push_back(0);
  return slot;
}

std::vector<int> ColumnCache::fetch(const std::vector<int>& keys,
                                    const std::function<Eigen::MatrixXd(const std::vector<int>&)>& compute) {
  const std::uint64_t now = ++clock_;
  std::vector<int> missing;
  int distinct = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (std::find(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(i), keys[i]) !=
        keys.begin() + static_cast<std::ptrdiff_t>(i))
      continue;
    ++distinct;
    const auto it = slot_of_.find(keys[i]);
    if (it == slot_of_.end()) {
      missing.push_back(keys[i]);
    } else {
      used_[it->second] = now;
      ++hits_;
    }
  }
  const int limit = std::max(capacity(), distinct);
  if (!missing.empty()) {
    const Eigen::MatrixXd computed = compute(missing);
    if (computed.rows() != rows_ || computed.cols() != static_cast<Eigen::Index>(missing.size()))
      throw std::logic_error("ColumnCache::fetch: computed " + std::to_string(computed.rows()) + " x " +
                             std::to_string(computed.cols()) + " columns, expected " + std::to_string(rows_) +
                             " x " + std::to_string(missing.size()));
    for (std::size_t i = 0; i < missing.size(); ++i) {
      const int slot = free_slot(limit, now);
      pool_.col(slot) = computed.col(static_cast<Eigen::Index>(i));
      key_of_slot_[slot] = missing[i];
      used_[slot] = now;
      slot_of_[missing[i]] = slot;
    }
    misses_ += static_cast<std::int64_t>(missing.size());
    // Back within the budget after a fetch larger than it.
    while (size() > limit) evict(least_recent(now));
  }
  std::vector<int> slots;
  slots.reserve(keys.size());
  for (int key : keys) slots.push_back(slot_of_.at(key));
  return slots;
}

void ColumnCache::set_budget(std::size_t bytes) {
  budget_bytes_ = bytes;
  while (size() > capacity()) evict(least_recent(clock_ + 1));
  // Give the memory back: keep only the occupied slots.
  if (pool_.cols() > capacity()) {
    Eigen::MatrixXd kept(rows_, size());
    std::vector<int> keys;
    std::vector<std::uint64_t> used;
    for (int s = 0; s < static_cast<int>(key_of_slot_.size()); ++s) {
      if (key_of_slot_[s] < 0) continue;
      const int slot = static_cast<int>(keys.size());
      kept.col(slot) = pool_.col(s);
      keys.push_back(key_of_slot_[s]);
      used.push_back(used_[s]);
      slot_of_[key_of_slot_[s]] = slot;
    }
    pool_.swap(kept);
    key_of_slot_.swap(keys);
    used_.swap(used);
    free_.clear();
  }
}

}  // namespace depict::texture
