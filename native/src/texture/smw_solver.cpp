#include "depict/texture/smw_solver.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>

#include "depict/texture/errors.h"

namespace depict::texture {

using Kind = TextureError::Kind;

namespace {

std::string shape(Eigen::Index r, Eigen::Index c) { return std::to_string(r) + " x " + std::to_string(c); }

}  // namespace

SmwConstraintSolver::SmwConstraintSolver(solver::FactorizationBackend backend) : factor_(backend) {}

void SmwConstraintSolver::check_row(const ConstraintRow& c, const char* what) const {
  if (c.index.size() != c.weight.size() || c.index.empty())
    throw TextureError(Kind::kInvalidArgument, std::string(what) + ": a constraint row needs as many weights (" +
                                                   std::to_string(c.weight.size()) + ") as indices (" +
                                                   std::to_string(c.index.size()) + "), at least one");
  bool nonzero = false;
  for (std::size_t i = 0; i < c.index.size(); ++i) {
    if (c.index[i] < 0 || c.index[i] >= size())
      throw TextureError(Kind::kInvalidArgument, std::string(what) + ": constraint index " +
                                                     std::to_string(c.index[i]) + " is outside [0, " +
                                                     std::to_string(size()) + ")");
    if (!std::isfinite(c.weight[i]))
      throw TextureError(Kind::kInvalidArgument, std::string(what) + ": constraint weight is not finite");
    nonzero = nonzero || c.weight[i] != 0.0;
  }
  if (!nonzero) throw TextureError(Kind::kInvalidArgument, std::string(what) + ": constraint row is zero");
}

double SmwConstraintSolver::dot(const ConstraintRow& c, const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double s = 0.0;
  for (std::size_t i = 0; i < c.index.size(); ++i) s += c.weight[i] * x(c.index[i]);
  return s;
}

Eigen::MatrixXd SmwConstraintSolver::factor_schur(const Eigen::MatrixXd& S, const Eigen::MatrixXd& L,
                                                  Eigen::Index first, double tolerance) {
  const Eigen::Index m = S.rows(), p = first, q = m - first;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(m, m);
  out.topLeftCorner(p, p) = L.topLeftCorner(p, p);
  if (q > 0) {
    // [L11 0; L21 L22]: L21 = S21 L11^-T, L22 L22^T = S22 - L21 L21^T. Pivot
    // k is the part of row k's A^-1 norm^2 that the rows before it do not
    // explain.
    if (p > 0)
      out.bottomLeftCorner(q, p) =
          out.topLeftCorner(p, p).triangularView<Eigen::Lower>().solve(S.topRightCorner(p, q)).transpose();
    Eigen::MatrixXd rest = S.bottomRightCorner(q, q);
    rest.noalias() -= out.bottomLeftCorner(q, p) * out.bottomLeftCorner(q, p).transpose();
    Eigen::LLT<Eigen::MatrixXd> llt(rest);
    double worst = llt.info() == Eigen::Success ? 1.0 : -1.0;
    if (llt.info() == Eigen::Success) {
      out.bottomRightCorner(q, q) = llt.matrixL();
      for (Eigen::Index k = p; k < m; ++k) {
        const double ratio = S(k, k) > 0.0 ? out(k, k) * out(k, k) / S(k, k) : -1.0;
        worst = std::min(worst, std::isfinite(ratio) ? ratio : -1.0);
      }
    }
    if (!(worst >= tolerance) || worst <= 0.0) {
      std::ostringstream s;
      s << "more constraints than the patch can satisfy: the " << m
        << " constraints are linearly dependent (singular Schur complement, relative pivot " << worst << " < "
        << tolerance << ")";
      throw TextureError(Kind::kTooManyConstraints, s.str());
    }
  }
  return out;
}

Eigen::MatrixXd SmwConstraintSolver::solve_schur(const Eigen::MatrixXd& R) const {
  const auto L = S_factor_.triangularView<Eigen::Lower>();
  return L.transpose().solve(L.solve(R));
}

Eigen::MatrixXd SmwConstraintSolver::apply_inverse(const Eigen::Ref<const Eigen::MatrixXd>& R) const {
  if (!product_) return factor_.solve(R);
  Eigen::MatrixXd X = factor_.solve(R);
  X = d_.asDiagonal() * X;
  return factor_.solve(X);
}

Eigen::MatrixXd SmwConstraintSolver::apply_inverse(const SparseMatrix& R) const {
  if (!product_) return factor_.solve_sparse(R);
  Eigen::MatrixXd X = factor_.solve_sparse(R);
  X = d_.asDiagonal() * X;
  return factor_.solve(X);
}

namespace {

bool same_unknowns(const ConstraintRow& a, const ConstraintRow& b) {
  std::vector<int> x = a.index, y = b.index;
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  return x == y;
}

}  // namespace

Eigen::MatrixXd SmwConstraintSolver::row_columns(const std::vector<ConstraintRow>& rows,
                                                 const std::vector<const ConstraintRow*>& before) {
  const auto r = static_cast<Eigen::Index>(rows.size());
  // Which rows are built from unit columns, and which are solved directly
  // (more than one unit missing, and the row just arrived on these unknowns:
  // one solve now instead of two or three, which a fast drag would not use
  // again).
  std::vector<int> keys, direct;
  std::vector<char> from_units(rows.size(), 0);
  for (std::size_t j = 0; j < rows.size(); ++j) {
    int missing = 0;
    for (int i : rows[j].index) missing += unit_columns_.contains(i) ? 0 : 1;
    const bool stays = j < before.size() && before[j] != nullptr && same_unknowns(*before[j], rows[j]);
    if (missing <= 1 || stays) {
      from_units[j] = 1;
      keys.insert(keys.end(), rows[j].index.begin(), rows[j].index.end());
    } else {
      direct.push_back(static_cast<int>(j));
    }
  }
  // All solves of the call in one sparse multi-column solve: the missing
  // unit columns e_i, then the direct rows.
  Eigen::MatrixXd direct_columns;
  auto solve_with_direct = [&](const std::vector<int>& missing) {
    const auto u = static_cast<Eigen::Index>(missing.size());
    std::vector<Eigen::Triplet<double>> entries;
    for (Eigen::Index k = 0; k < u; ++k) entries.emplace_back(missing[static_cast<std::size_t>(k)], k, 1.0);
    for (std::size_t k = 0; k < direct.size(); ++k)
      for (std::size_t i = 0; i < rows[direct[k]].index.size(); ++i)
        entries.emplace_back(rows[direct[k]].index[i], u + static_cast<Eigen::Index>(k), rows[direct[k]].weight[i]);
    SparseMatrix E(size(), u + static_cast<Eigen::Index>(direct.size()));
    E.setFromTriplets(entries.begin(), entries.end());
    Eigen::MatrixXd X = apply_inverse(E);
    factor_solves_ += E.cols();
    direct_columns = X.rightCols(static_cast<Eigen::Index>(direct.size()));
    return Eigen::MatrixXd(X.leftCols(u));
  };
  const std::vector<int> slots = unit_columns_.fetch(keys, solve_with_direct);
  if (!direct.empty() && direct_columns.cols() == 0) solve_with_direct({});

  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(size(), r);
  std::size_t k = 0, d = 0;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    if (!from_units[j]) {
      W.col(static_cast<Eigen::Index>(j)) = direct_columns.col(static_cast<Eigen::Index>(d++));
      continue;
    }
    for (double weight : rows[j].weight) W.col(static_cast<Eigen::Index>(j)) += weight * unit_columns_.column(slots[k++]);
  }
  column_solves_ += r;
  return W;
}

void SmwConstraintSolver::factor(const SparseMatrix& M) {
  unit_columns_.reset(M.rows());  // columns of the old factor
  if (factor_.analyzed() && factor_.size() == M.rows()) {
    try {
      factor_.factorize(M);
    } catch (const solver::FactorizationError& e) {
      if (e.kind() != solver::FactorizationError::Kind::kPatternMismatch) throw;
      factor_.compute(M);
    }
  } else {
    factor_.compute(M);
  }
  ++factorizations_;
}

void SmwConstraintSolver::precompute(const SparseMatrix& A, const Eigen::Ref<const Eigen::MatrixXd>& B) {
  refactorize(A, B, {}, Eigen::MatrixXd(0, B.cols()));
}

void SmwConstraintSolver::precompute_product(const SparseMatrix& F, const Eigen::Ref<const Eigen::VectorXd>& d,
                                             const Eigen::Ref<const Eigen::MatrixXd>& B) {
  refactorize_product(F, d, B, {}, Eigen::MatrixXd(0, B.cols()));
}

void SmwConstraintSolver::refactorize(const SparseMatrix& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                      const std::vector<ConstraintRow>& rows,
                                      const Eigen::Ref<const Eigen::MatrixXd>& values) {
  if (A.rows() != A.cols() || B.rows() != A.rows())
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver: A is " + shape(A.rows(), A.cols()) +
                                                   ", B is " + shape(B.rows(), B.cols()) +
                                                   " (need n x n and n x k)");
  clear();
  Y_.resize(0, B.cols());
  factor(A);
  product_ = false;
  d_.resize(0);
  refactor_columns(B, rows, values);
}

void SmwConstraintSolver::refactorize_product(const SparseMatrix& F, const Eigen::Ref<const Eigen::VectorXd>& d,
                                              const Eigen::Ref<const Eigen::MatrixXd>& B,
                                              const std::vector<ConstraintRow>& rows,
                                              const Eigen::Ref<const Eigen::MatrixXd>& values) {
  if (F.rows() != F.cols() || B.rows() != F.rows() || d.size() != F.rows())
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver: F is " + shape(F.rows(), F.cols()) +
                                                   ", d has " + std::to_string(d.size()) + " entries, B is " +
                                                   shape(B.rows(), B.cols()) + " (need n x n, n and n x k)");
  if (d.size() > 0 && !(d.minCoeff() > 0.0 && d.allFinite()))
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver: the diagonal d must be positive and finite");
  clear();
  Y_.resize(0, B.cols());
  factor(F);
  product_ = true;
  d_ = d;
  refactor_columns(B, rows, values);
}

void SmwConstraintSolver::refactor_columns(const Eigen::Ref<const Eigen::MatrixXd>& B,
                                           const std::vector<ConstraintRow>& rows,
                                           const Eigen::Ref<const Eigen::MatrixXd>& values) {
  const Eigen::Index n = factor_.size();
  const int m = static_cast<int>(rows.size());
  if (values.rows() != m || (m > 0 && values.cols() != B.cols()))
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver: values are " +
                                                   shape(values.rows(), values.cols()) + " for " +
                                                   std::to_string(m) + " rows and " + std::to_string(B.cols()) +
                                                   " columns");
  Y_.resize(n, B.cols());
  for (const auto& r : rows) check_row(r, "SmwConstraintSolver::refactorize");
  // The rows as sparse right-hand sides, solved directly: after a
  // refactorization their m columns are cheaper than 3m unit columns.
  SparseMatrix C_t(n, m);
  std::vector<Eigen::Triplet<double>> entries;
  for (int j = 0; j < m; ++j)
    for (std::size_t i = 0; i < rows[j].index.size(); ++i) entries.emplace_back(rows[j].index[i], j, rows[j].weight[i]);
  C_t.setFromTriplets(entries.begin(), entries.end());
  Y_ = apply_inverse(B);
  Eigen::MatrixXd W = apply_inverse(C_t);
  column_solves_ += m;
  factor_solves_ += m;
  Eigen::MatrixXd S(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j <= i; ++j) S(i, j) = S(j, i) = dot(rows[i], W.col(j));
  S_factor_ = factor_schur(S, Eigen::MatrixXd(), 0);
  W_ = std::move(W);
  S_ = std::move(S);
  D_ = values;
  rows_ = rows;
}

int SmwConstraintSolver::add(const ConstraintRow& c, const Eigen::Ref<const Eigen::RowVectorXd>& d) {
  check_row(c, "SmwConstraintSolver::add");
  if (d.size() != columns())
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver::add: value has " + std::to_string(d.size()) +
                                                   " columns, the right-hand side " + std::to_string(columns()));
  const int m = num_constraints();
  const double bytes = 8.0 * static_cast<double>(size()) * (m + 1);
  if (bytes > static_cast<double>(column_budget_bytes_)) {
    std::ostringstream s;
    s << "the texture holds " << m << " constraints on " << size() << " unknowns: each keeps a column of "
      << size() << " values, and one more would pass the " << std::setprecision(3)
      << static_cast<double>(column_budget_bytes_) / (1 << 30)
      << " GiB kept for them; remove pins or glue, or place a smaller texture";
    throw TextureError(Kind::kTooManyConstraints, s.str());
  }
  const Eigen::VectorXd w = row_columns({c}, {});
  Eigen::MatrixXd S(m + 1, m + 1);
  S.topLeftCorner(m, m) = S_;
  for (int j = 0; j < m; ++j) S(m, j) = S(j, m) = dot(c, W_.col(j));
  S(m, m) = dot(c, w);
  Eigen::MatrixXd L = factor_schur(S, S_factor_, m);

  if (W_.cols() <= m) {
    const auto most = static_cast<Eigen::Index>(column_budget_bytes_ / (8 * std::max<Eigen::Index>(1, size())));
    Eigen::MatrixXd grown(size(), std::max<Eigen::Index>(m + 1, std::min<Eigen::Index>(std::max(4, 2 * m), most)));
    grown.leftCols(m) = W_.leftCols(m);
    W_.swap(grown);
  }
  W_.col(m) = w;
  S_ = std::move(S);
  S_factor_ = std::move(L);
  D_.conservativeResize(m + 1, columns());
  D_.row(m) = d;
  rows_.push_back(c);
  return m;
}

void SmwConstraintSolver::replace(const std::vector<int>& which, const std::vector<ConstraintRow>& rows,
                                  const Eigen::Ref<const Eigen::MatrixXd>& values) {
  const int m = num_constraints();
  const int r = static_cast<int>(which.size());
  if (rows.size() != which.size() || values.rows() != r || (r > 0 && values.cols() != columns()))
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver::replace: " + std::to_string(r) +
                                                   " indices, " + std::to_string(rows.size()) + " rows, values " +
                                                   shape(values.rows(), values.cols()));
  std::vector<int> slot_of(static_cast<std::size_t>(m), -1);
  for (int i = 0; i < r; ++i) {
    if (which[i] < 0 || which[i] >= m)
      throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver::replace: index " +
                                                     std::to_string(which[i]) + " is outside [0, " +
                                                     std::to_string(m) + ")");
    if (slot_of[which[i]] >= 0)
      throw TextureError(Kind::kInvalidArgument,
                         "SmwConstraintSolver::replace: index " + std::to_string(which[i]) + " given twice");
    slot_of[which[i]] = i;
    check_row(rows[i], "SmwConstraintSolver::replace");
  }
  if (r == 0) return;
  std::vector<const ConstraintRow*> before;
  for (int j : which) before.push_back(&rows_[j]);
  const Eigen::MatrixXd Wnew = row_columns(rows, before);

  auto row_of = [&](int j) -> const ConstraintRow& { return slot_of[j] >= 0 ? rows[slot_of[j]] : rows_[j]; };
  Eigen::MatrixXd S = S_;
  for (int i = 0; i < r; ++i) {
    const int j = which[i];
    for (int k = 0; k < m; ++k) S(k, j) = S(j, k) = dot(row_of(k), Wnew.col(i));
  }
  Eigen::MatrixXd L = factor_schur(S, S_factor_, *std::min_element(which.begin(), which.end()));

  for (int i = 0; i < r; ++i) {
    W_.col(which[i]) = Wnew.col(i);
    rows_[which[i]] = rows[i];
    D_.row(which[i]) = values.row(i);
  }
  S_ = std::move(S);
  S_factor_ = std::move(L);
}

void SmwConstraintSolver::set_value(int j, const Eigen::Ref<const Eigen::RowVectorXd>& d) {
  if (j < 0 || j >= num_constraints() || d.size() != columns())
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver::set_value: index " + std::to_string(j) +
                                                   " of " + std::to_string(num_constraints()) + ", value with " +
                                                   std::to_string(d.size()) + " columns");
  D_.row(j) = d;
}

void SmwConstraintSolver::remove(int j) {
  const int m = num_constraints();
  if (j < 0 || j >= m)
    throw TextureError(Kind::kInvalidArgument, "SmwConstraintSolver::remove: index " + std::to_string(j) +
                                                   " is outside [0, " + std::to_string(m) + ")");
  const int last = m - 1;
  // The last row moves into the hole. A reordered principal submatrix of an
  // accepted S is SPD: it is factored (from j on) with no dependence
  // threshold, before anything changes.
  std::vector<int> order(static_cast<std::size_t>(last));
  for (int k = 0; k < last; ++k) order[k] = k == j ? last : k;
  Eigen::MatrixXd S = S_(order, order);
  Eigen::MatrixXd L = factor_schur(S, S_factor_, j, 0.0);
  if (j != last) {
    W_.col(j) = W_.col(last);
    rows_[j] = std::move(rows_[last]);
    D_.row(j) = D_.row(last);
  }
  rows_.pop_back();
  Eigen::MatrixXd D = D_.topRows(last);
  S_ = std::move(S);
  D_ = std::move(D);
  S_factor_ = std::move(L);
}

void SmwConstraintSolver::clear() {
  rows_.clear();
  S_.resize(0, 0);
  D_.resize(0, columns());
  S_factor_.resize(0, 0);
}

Eigen::MatrixXd SmwConstraintSolver::solve() const {
  const int m = num_constraints();
  if (m == 0) return Y_;
  Eigen::MatrixXd R = D_;
  for (int j = 0; j < m; ++j)
    for (int c = 0; c < columns(); ++c) R(j, c) -= dot(rows_[j], Y_.col(c));
  Eigen::MatrixXd mu = solve_schur(R);
  const Eigen::MatrixXd correction = R - S_ * mu;
  mu += solve_schur(correction);
  Eigen::MatrixXd X = Y_;
  // One matrix-vector product per column: a matrix product would copy all
  // of W (n by m, hundreds of MB at a thousand pins) into its packing buffer.
  for (Eigen::Index c = 0; c < X.cols(); ++c) X.col(c).noalias() += W_.leftCols(m) * mu.col(c);
  return X;
}

double SmwConstraintSolver::residual(const Eigen::Ref<const Eigen::MatrixXd>& X) const {
  double worst = 0.0;
  for (int j = 0; j < num_constraints(); ++j)
    for (int c = 0; c < columns(); ++c) worst = std::max(worst, std::abs(dot(rows_[j], X.col(c)) - D_(j, c)));
  return worst;
}

}  // namespace depict::texture
