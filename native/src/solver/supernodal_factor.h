// Internal to the solver core: the supernodal form of a simplicial
// L D L^T and its triangular solves, on one thread or two
// (SparseFactorization::set_two_thread_entries). Used by the Eigen backend.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <system_error>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "sparse_substitution.h"

namespace depict::solver::substitution {

// Supernodal substitution. Runs of columns j, j + 1, ... of L where each
// column's pattern is the next column's plus that column itself (the
// fundamental supernodes: parent(j) = j + 1 and one more entry) are stored
// as one dense column-major block: the strictly lower triangle of its
// diagonal part, then the rows below it, which all columns of the run share
// and whose indices are stored once. A triangular solve then reads 8 bytes
// per entry instead of 12, contiguously, and its inner loops are dense
// axpys and dot products over several columns at once instead of one
// indirect update per entry: on the Laplacians of the texture patches
// 74% (10k vertices) to 82% (100k) of the entries are in runs of 4 or
// more columns (docs/performance.md). The same additions in another order: results
// differ from the simplicial substitution by rounding only.
class SupernodalFactor {
 public:
  // From a simplicial L D L^T (L strictly lower, any row order per column);
  // passes split over two threads from split_entries stored doubles on.
  void build(Eigen::Index n, const LowerColumns& L, const double* D, std::size_t split_entries) {
    first_.assign(1, 0);
    for (Eigen::Index j = 0; j + 1 < n; ++j) {
      // j + 1 continues j's run if it is j's parent (row j + 1 is in
      // column j, whose rows are all > j) and has one entry less.
      const bool chain = L.end[j] - L.begin[j] == L.end[j + 1] - L.begin[j + 1] + 1 &&
                         std::find(L.rows + L.begin[j], L.rows + L.end[j], static_cast<int>(j + 1)) != L.rows + L.end[j];
      if (!chain) first_.push_back(static_cast<int>(j + 1));
    }
    first_.push_back(static_cast<int>(n));
    const std::size_t count = first_.size() - 1;
    block_start_.assign(count + 1, 0);
    rows_start_.assign(count + 1, 0);
    below_rows_.clear();
    std::vector<int> position(static_cast<std::size_t>(n), -1);
    for (std::size_t s = 0; s < count; ++s) {
      const int f = first_[s], last = first_[s + 1] - 1;
      const auto width = static_cast<std::size_t>(last - f + 1);
      // Rows below the run: the pattern of its last column, in the order
      // stored there.
      for (int p = L.begin[last]; p < L.end[last]; ++p) below_rows_.push_back(L.rows[p]);
      rows_start_[s + 1] = static_cast<int>(below_rows_.size());
      const auto height = width + static_cast<std::size_t>(rows_start_[s + 1] - rows_start_[s]);
      block_start_[s + 1] = block_start_[s] + height * width;
    }
    values_.assign(block_start_[count], 0.0);
    for (std::size_t s = 0; s < count; ++s) {
      const int f = first_[s], last = first_[s + 1] - 1;
      const int width = last - f + 1;
      const auto height = static_cast<std::size_t>(width + rows_start_[s + 1] - rows_start_[s]);
      for (int r = f; r <= last; ++r) position[static_cast<std::size_t>(r)] = r - f;
      for (int q = rows_start_[s]; q < rows_start_[s + 1]; ++q)
        position[static_cast<std::size_t>(below_rows_[static_cast<std::size_t>(q)])] = width + q - rows_start_[s];
      double* block = values_.data() + block_start_[s];
      for (int j = f; j <= last; ++j)
        for (int p = L.begin[j]; p < L.end[j]; ++p)
          block[static_cast<std::size_t>(j - f) * height + static_cast<std::size_t>(position[static_cast<std::size_t>(L.rows[p])])] =
              L.values[p];
      for (int r = f; r <= last; ++r) position[static_cast<std::size_t>(r)] = -1;
      for (int q = rows_start_[s]; q < rows_start_[s + 1]; ++q)
        position[static_cast<std::size_t>(below_rows_[static_cast<std::size_t>(q)])] = -1;
    }
    // The tree of runs: a run's parent holds the smallest row below it.
    run_of_.resize(static_cast<std::size_t>(n));
    for (std::size_t s = 0; s < count; ++s)
      for (int j = first_[s]; j < first_[s + 1]; ++j) run_of_[static_cast<std::size_t>(j)] = static_cast<int>(s);
    parent_.assign(count, -1);
    for (std::size_t s = 0; s < count; ++s)
      if (rows_start_[s + 1] > rows_start_[s])
        parent_[s] = run_of_[static_cast<std::size_t>(*std::min_element(below_rows_.begin() + rows_start_[s],
                                                                         below_rows_.begin() + rows_start_[s + 1]))];
    in_reach_.assign(count, 0);
    inverse_d_.resize(static_cast<std::size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j) inverse_d_[static_cast<std::size_t>(j)] = 1.0 / D[j];
    std::size_t widest = 0;
    for (std::size_t s = 0; s < count; ++s)
      widest = std::max(widest, static_cast<std::size_t>(rows_start_[s + 1] - rows_start_[s]));
    below_.assign(kMaxColumns * widest, 0.0);
    split_tree(n, split_entries);
    below_second_.assign(split() ? below_.size() : 0, 0.0);
  }

  // Y = (L D L^T)^-1 Y for W right-hand sides stored column after column
  // (column k at y + k * n); with forward_done, L Y = Y has been done
  // already (sparse right-hand sides).
  template <int W>
  void solve(double* y, bool forward_done) {
    const std::size_t n = inverse_d_.size();
    if (!forward_done) forward<W>(y);
    for (int k = 0; k < W; ++k)
      for (std::size_t j = 0; j < n; ++j) y[k * n + j] *= inverse_d_[j];
    backward<W>(y);
  }

  // L Y = Y for a Y that is zero outside `nonzero_rows` (of any of its W
  // columns): only the runs in the elimination-tree reach of those rows,
  // in increasing order (a parent comes after its children). Returns the
  // number of columns of L visited, per right-hand side.
  template <int W>
  Eigen::Index forward_reach(double* y, const std::vector<int>& nonzero_rows) {
    reach_.clear();
    for (int r : nonzero_rows)
      for (int s = run_of_[static_cast<std::size_t>(r)]; s >= 0 && !in_reach_[static_cast<std::size_t>(s)];
           s = parent_[static_cast<std::size_t>(s)]) {
        in_reach_[static_cast<std::size_t>(s)] = 1;
        reach_.push_back(s);
      }
    std::sort(reach_.begin(), reach_.end());
    Eigen::Index columns = 0;
    for (int s : reach_) {
      in_reach_[static_cast<std::size_t>(s)] = 0;
      forward_block<W>(static_cast<std::size_t>(s), y, below_.data(), nullptr);
      columns += first_[static_cast<std::size_t>(s) + 1] - first_[static_cast<std::size_t>(s)];
    }
    return columns;
  }

  // Whether the passes run on two threads (see split_tree).
  bool split() const { return !group_[0].empty() && !group_[1].empty(); }

  // Right-hand sides solved in one pass.
  static constexpr int kMaxColumns = 4;
  // How much the two groups' entries may differ, as a fraction of both.
  static constexpr double kSplitImbalance = 0.05;

 private:
  struct Block {
    int first, width, below;
    std::size_t height;    // width + below
    const double* values;  // height by width, column-major
    const int* rows;       // the `below` rows under the diagonal part
    const double* column(int c) const { return values + static_cast<std::size_t>(c) * height; }
  };
  Block block(std::size_t s) const {
    const int width = first_[s + 1] - first_[s], below = rows_start_[s + 1] - rows_start_[s];
    return {first_[s], width, below, static_cast<std::size_t>(width + below), values_.data() + block_start_[s],
            below_rows_.data() + rows_start_[s]};
  }

  // L Y = Y. Split: the two groups of subtrees at once (the second one's
  // updates of the top rows deferred into deferred_), then the top.
  template <int W>
  void forward(double* y) const {
    if (!split()) {
      for (std::size_t s = 0; s + 1 < first_.size(); ++s) forward_block<W>(s, y, below_.data(), nullptr);
      return;
    }
    const std::size_t n = inverse_d_.size(), top = top_rows_.size();
    deferred_.assign(W * top, 0.0);
    in_parallel([&] { for (int s : group_[1]) forward_block<W>(static_cast<std::size_t>(s), y, below_second_.data(), deferred_.data()); },
                [&] { for (int s : group_[0]) forward_block<W>(static_cast<std::size_t>(s), y, below_.data(), nullptr); });
    for (int k = 0; k < W; ++k)
      for (std::size_t t = 0; t < top; ++t) y[k * n + static_cast<std::size_t>(top_rows_[t])] += deferred_[k * top + t];
    for (int s : top_) forward_block<W>(static_cast<std::size_t>(s), y, below_.data(), nullptr);
  }

  // D^-1 has been applied; L^T Y = Y. Split: the top, then the two groups
  // of subtrees at once (each writes only its own rows).
  template <int W>
  void backward(double* y) const {
    if (!split()) {
      for (std::size_t s = first_.size() - 1; s-- > 0;) backward_block<W>(s, y, below_.data());
      return;
    }
    for (auto s = top_.rbegin(); s != top_.rend(); ++s) backward_block<W>(static_cast<std::size_t>(*s), y, below_.data());
    in_parallel(
        [&] {
          for (auto s = group_[1].rbegin(); s != group_[1].rend(); ++s)
            backward_block<W>(static_cast<std::size_t>(*s), y, below_second_.data());
        },
        [&] {
          for (auto s = group_[0].rbegin(); s != group_[0].rend(); ++s)
            backward_block<W>(static_cast<std::size_t>(*s), y, below_.data());
        });
  }

  // The back substitution of run s (the rows below it are final).
  template <int W>
  void backward_block(std::size_t s, double* y, double* workspace) const {
    const std::size_t n = inverse_d_.size();
    const Block b = block(s);
    double* run[W];
    for (int k = 0; k < W; ++k) run[k] = y + k * n + b.first;
    const double* l = b.column(0) + b.width;
    if (b.width == 1) {
      double a[W] = {};
      for (int i = 0; i < b.below; ++i)
        for (int k = 0; k < W; ++k) a[k] += l[i] * y[k * n + b.rows[i]];
      for (int k = 0; k < W; ++k) run[k][0] -= a[k];
      return;
    }
    if (b.below > 0) {
      // y_run -= L_below^T y_below: gathered once, then four dot
      // products per pass over it.
      const double* t[W];
      for (int k = 0; k < W; ++k) {
        double* gathered = workspace + k * static_cast<std::size_t>(b.below);
        for (int i = 0; i < b.below; ++i) gathered[i] = y[k * n + b.rows[i]];
        t[k] = gathered;
      }
      int c = 0;
      for (; c + 4 <= b.width; c += 4) subtract_four_dots<W>(l + c * b.height, b.height, t, 0, b.below, run, c);
      for (; c < b.width; ++c) subtract_dot<W>(l + c * b.height, t, 0, b.below, run, c);
    }
    // Inside the run, last column first.
    for (int c = b.width - 2; c >= 0; --c) subtract_dot<W>(b.column(c) + c + 1, run, c + 1, b.width - c - 1, run, c);
  }

  // The forward substitution of run s (its columns' y are final). With
  // `deferred`, the updates of top rows go there instead (slot top_slot_).
  template <int W>
  void forward_block(std::size_t s, double* y, double* workspace, double* deferred) const {
    const std::size_t n = inverse_d_.size();
    const Block b = block(s);
    double* run[W];
    for (int k = 0; k < W; ++k) run[k] = y + k * n + b.first;
    // Inside the run: a small dense forward substitution.
    for (int c = 0; c + 1 < b.width; ++c) {
      double x[W];
      for (int k = 0; k < W; ++k) x[k] = run[k][c];
      subtract_outer<W>(b.column(c) + c + 1, b.width - c - 1, x, run, c + 1);
    }
    if (b.below == 0) return;
    const double* l = b.column(0) + b.width;
    double* t[W];
    for (int k = 0; k < W; ++k) t[k] = workspace + k * static_cast<std::size_t>(b.below);
    if (b.width == 1) {  // most runs: t = l y_run
      for (int i = 0; i < b.below; ++i)
        for (int k = 0; k < W; ++k) t[k][i] = l[i] * run[k][0];
    } else {
      // t = L_below y_run, four columns per pass over t.
      for (int k = 0; k < W; ++k) std::fill(t[k], t[k] + b.below, 0.0);
      int c = 0;
      for (; c + 4 <= b.width; c += 4) add_four_columns<W>(l + c * b.height, b.height, run, c, b.below, t);
      for (; c < b.width; ++c) {
        double x[W];
        for (int k = 0; k < W; ++k) x[k] = -run[k][c];
        subtract_outer<W>(l + c * b.height, b.below, x, t, 0);
      }
    }
    // Subtracted from the rows (or the deferred top rows).
    const std::size_t top = top_rows_.size();
    for (int i = 0; i < b.below; ++i) {
      const int slot = deferred != nullptr ? top_slot_[static_cast<std::size_t>(b.rows[i])] : -1;
      for (int k = 0; k < W; ++k) {
        if (slot >= 0)
          deferred[k * top + static_cast<std::size_t>(slot)] -= t[k][i];
        else
          y[k * n + b.rows[i]] -= t[k][i];
      }
    }
  }

  // For factors of split_entries stored doubles or more, two groups of whole subtrees of
  // the tree of runs with about the same number of entries, and the runs
  // above them (top_): their passes can run at once on two cores, which
  // together read memory faster than one (docs/performance.md). The top is
  // found by splitting the heaviest subtree at its root until the subtrees
  // share out evenly.
  void split_tree(Eigen::Index n, std::size_t split_entries) {
    group_[0].clear();
    group_[1].clear();
    top_.clear();
    top_rows_.clear();
    top_slot_.assign(static_cast<std::size_t>(n), -1);
    const std::size_t count = first_.size() - 1;
    if (values_.size() < split_entries) return;
    std::vector<double> weight(count, 0.0);
    std::vector<std::vector<int>> children(count);
    std::vector<int> subtrees;
    for (std::size_t s = 0; s < count; ++s) {
      weight[s] += static_cast<double>(block_start_[s + 1] - block_start_[s]);
      if (parent_[s] >= 0) {
        weight[static_cast<std::size_t>(parent_[s])] += weight[s];
        children[static_cast<std::size_t>(parent_[s])].push_back(static_cast<int>(s));
      } else {
        subtrees.push_back(static_cast<int>(s));
      }
    }
    std::vector<int> group(count, -1);
    for (int round = 0; round < 256 && !subtrees.empty(); ++round) {
      // Heaviest first into the lighter group.
      std::sort(subtrees.begin(), subtrees.end(), [&](int a, int b) { return weight[a] > weight[b]; });
      double load[2] = {0.0, 0.0};
      for (int r : subtrees) {
        const int g = load[0] <= load[1] ? 0 : 1;
        load[g] += weight[static_cast<std::size_t>(r)];
        group[static_cast<std::size_t>(r)] = g;
      }
      if (std::abs(load[0] - load[1]) <= kSplitImbalance * (load[0] + load[1])) break;
      const int heaviest = subtrees.front();
      group[static_cast<std::size_t>(heaviest)] = -1;
      top_.push_back(heaviest);
      subtrees.erase(subtrees.begin());
      subtrees.insert(subtrees.end(), children[static_cast<std::size_t>(heaviest)].begin(),
                      children[static_cast<std::size_t>(heaviest)].end());
    }
    if (subtrees.empty()) {
      top_.clear();
      return;
    }
    // Every run below a subtree's root belongs to its group.
    std::vector<char> is_top(count, 0);
    for (int t : top_) is_top[static_cast<std::size_t>(t)] = 1;
    for (std::size_t s = count; s-- > 0;)
      if (!is_top[s] && group[s] < 0) group[s] = group[static_cast<std::size_t>(parent_[s])];
    for (std::size_t s = 0; s < count; ++s)
      if (!is_top[s]) group_[group[s]].push_back(static_cast<int>(s));
    std::sort(top_.begin(), top_.end());
    for (int t : top_)
      for (int j = first_[static_cast<std::size_t>(t)]; j < first_[static_cast<std::size_t>(t) + 1]; ++j) {
        top_slot_[static_cast<std::size_t>(j)] = static_cast<int>(top_rows_.size());
        top_rows_.push_back(j);
      }
  }

  // second() on another thread while first() runs on this one; both on
  // this one if no thread can be started.
  template <typename Second, typename First>
  static void in_parallel(Second&& second, First&& first) {
    std::thread helper;
    try {
      helper = std::thread(second);
    } catch (const std::system_error&) {
      second();
    }
    try {
      first();
    } catch (...) {
      if (helper.joinable()) helper.join();  // a joinable thread's destructor would terminate
      throw;
    }
    if (helper.joinable()) helper.join();
  }

  // Two doubles per SIMD register (SSE2, which every x86-64 has); partial
  // sums in registers keep the dot products from waiting on each add.
  using Pair = double __attribute__((vector_size(16)));
  static Pair load(const double* p) {
    Pair v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static double sum(Pair a) { return a[0] + a[1]; }

  // out[k][from + i] -= l[i] * x[k] for i < count.
  template <int W>
  static void subtract_outer(const double* l, int count, const double* x, double* const* out, int from) {
    for (int k = 0; k < W; ++k) {
      double* __restrict o = out[k] + from;
      const double xk = x[k];
      for (int i = 0; i < count; ++i) o[i] -= l[i] * xk;
    }
  }

  // t[k][i] += sum over four columns c of l_c[i] * run[k][from + c]
  // (columns `stride` apart).
  template <int W>
  static void add_four_columns(const double* l0, std::size_t stride, double* const* run, int from, int count,
                               double* const* t) {
    const double* l1 = l0 + stride;
    const double* l2 = l1 + stride;
    const double* l3 = l2 + stride;
    double x[4][W];
    for (int k = 0; k < W; ++k)
      for (int c = 0; c < 4; ++c) x[c][k] = run[k][from + c];
    for (int i = 0; i < count; ++i)
      for (int k = 0; k < W; ++k) t[k][i] += (l0[i] * x[0][k] + l1[i] * x[1][k]) + (l2[i] * x[2][k] + l3[i] * x[3][k]);
  }

  // out[k][at] -= sum_i l[i] * x[k][from + i] for i < count.
  template <int W>
  static void subtract_dot(const double* l, const double* const* x, int from, int count, double* const* out, int at) {
    Pair a[W], b[W];
    for (int k = 0; k < W; ++k) a[k] = b[k] = Pair{0.0, 0.0};
    int i = 0;
    for (; i + 4 <= count; i += 4) {
      const Pair l_a = load(l + i), l_b = load(l + i + 2);
      for (int k = 0; k < W; ++k) {
        a[k] += l_a * load(x[k] + from + i);
        b[k] += l_b * load(x[k] + from + i + 2);
      }
    }
    for (; i + 2 <= count; i += 2)
      for (int k = 0; k < W; ++k) a[k] += load(l + i) * load(x[k] + from + i);
    for (int k = 0; k < W; ++k) {
      double total = sum(a[k] + b[k]);
      if (i < count) total += l[i] * x[k][from + i];
      out[k][at] -= total;
    }
  }

  // out[k][at + c] -= l_c^T x[k][from...] for four columns c (`stride`
  // apart).
  template <int W>
  static void subtract_four_dots(const double* l0, std::size_t stride, const double* const* x, int from, int count,
                                 double* const* out, int at) {
    const double* l[4] = {l0, l0 + stride, l0 + 2 * stride, l0 + 3 * stride};
    Pair a[4][W];
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < W; ++k) a[c][k] = Pair{0.0, 0.0};
    int i = 0;
    for (; i + 2 <= count; i += 2)
      for (int k = 0; k < W; ++k) {
        const Pair xi = load(x[k] + from + i);
        for (int c = 0; c < 4; ++c) a[c][k] += load(l[c] + i) * xi;
      }
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < W; ++k) {
        double total = sum(a[c][k]);
        if (i < count) total += l[c][i] * x[k][from + i];
        out[k][at + c] -= total;
      }
  }

  std::vector<int> first_;                // first column of each run; n at the end
  std::vector<std::size_t> block_start_;  // offset of each run's block in values_
  std::vector<int> rows_start_;           // offset of each run's rows in below_rows_
  std::vector<int> below_rows_;
  std::vector<double> values_;
  std::vector<int> run_of_;     // per column
  std::vector<int> parent_;     // per run, -1 for a root
  std::vector<char> in_reach_;  // per run, all zero between calls
  std::vector<int> reach_;
  // The split for two threads (split_tree).
  std::vector<int> group_[2];  // runs of each group, ascending
  std::vector<int> top_;       // runs above both groups, ascending
  std::vector<int> top_rows_;  // their columns
  std::vector<int> top_slot_;  // per column: its index in top_rows_, or -1
  mutable std::vector<double> deferred_;      // the second group's updates of top rows
  mutable std::vector<double> below_second_;  // the second thread's workspace
  std::vector<double> inverse_d_;
  mutable std::vector<double> below_;  // workspace: one run's below rows, per right-hand side
};

}  // namespace depict::solver::substitution
