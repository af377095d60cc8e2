#include "depict/annotate/curve_editing.h"

#include <algorithm>

#include <Eigen/Dense>

#include "common.h"

namespace depict::annotate {

using detail::invalid;

namespace {

// Residual rows G_i (2 by 6, acting on X_{i-1}, X_i, X_{i+1} as
// (x, y, x, y, x, y)) of vertex i: L(X)_i - T_i(X) delta_i.
Eigen::Matrix<double, 2, 6> residual_rows(const Points2& P, Eigen::Index i) {
  Eigen::Matrix<double, 2, 6> L = Eigen::Matrix<double, 2, 6>::Zero();
  L(0, 0) = L(1, 1) = L(0, 4) = L(1, 5) = -0.5;
  L(0, 2) = L(1, 3) = 1.0;
  // Least-squares similarity (a, b, tx, ty) from the original neighbourhood
  // (relative to P_i for conditioning) to the new one.
  Eigen::Matrix<double, 6, 4> A;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector2d p = (P.row(i - 1 + j) - P.row(i)).transpose();
    A.row(2 * j) << p.x(), -p.y(), 1.0, 0.0;
    A.row(2 * j + 1) << p.y(), p.x(), 0.0, 1.0;
  }
  const Eigen::Matrix4d AtA = A.transpose() * A;
  const Eigen::Matrix<double, 4, 6> pinv = AtA.ldlt().solve(A.transpose());
  const Eigen::Vector2d delta = (P.row(i) - 0.5 * (P.row(i - 1) + P.row(i + 1))).transpose();
  Eigen::Matrix2d D;
  D << delta.x(), -delta.y(), delta.y(), delta.x();
  return L - D * pinv.topRows<2>();
}

}  // namespace

CurveEditData curve_edit_precompute(const Points2& P, const std::vector<int>& fixed,
                                    const std::vector<int>& handles) {
  const int n = detail::to_int(P.rows());
  if (n < 3) invalid("curve_edit_precompute: the curve needs >= 3 points, got " + std::to_string(n));
  if (!P.allFinite()) invalid("curve_edit_precompute: non-finite point");
  for (Eigen::Index i = 1; i < P.rows(); ++i) {
    if ((P.row(i) - P.row(i - 1)).norm() == 0.0) {
      invalid("curve_edit_precompute: points " + std::to_string(i - 1) + " and " + std::to_string(i) +
              " coincide");
    }
  }
  std::vector<char> role(static_cast<std::size_t>(n), 0);
  auto mark = [&](const std::vector<int>& list, char r, const char* what) {
    for (int v : list) {
      if (v < 0 || v >= n) {
        invalid(std::string("curve_edit_precompute: ") + what + " index " + std::to_string(v) +
                " outside [0, " + std::to_string(n) + ")");
      }
      if (role[static_cast<std::size_t>(v)] != 0) {
        invalid("curve_edit_precompute: vertex " + std::to_string(v) + " is constrained twice");
      }
      role[static_cast<std::size_t>(v)] = r;
    }
  };
  mark(fixed, 1, "fixed");
  mark(handles, 2, "handle");
  const std::size_t constrained = fixed.size() + handles.size();
  if (constrained < 2 && constrained < static_cast<std::size_t>(n)) {
    invalid("curve_edit_precompute: at least 2 constrained vertices are needed to pin the curve, got " +
            std::to_string(constrained));
  }

  CurveEditData data;
  data.original = P;
  data.fixed = fixed;
  std::sort(data.fixed.begin(), data.fixed.end());
  data.handles = handles;
  for (int v = 0; v < n; ++v) {
    if (role[static_cast<std::size_t>(v)] == 0) data.free.push_back(v);
  }

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(n) * 36);
  for (Eigen::Index i = 1; i + 1 < P.rows(); ++i) {
    const Eigen::Matrix<double, 2, 6> G = residual_rows(P, i);
    const Eigen::Matrix<double, 6, 6> GtG = G.transpose() * G;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        const int row = 2 * (detail::to_int(i) - 1) + r, col = 2 * (detail::to_int(i) - 1) + c;
        triplets.emplace_back(row, col, GtG(r, c));
      }
    }
  }
  data.K.resize(2 * n, 2 * n);
  data.K.setFromTriplets(triplets.begin(), triplets.end());

  if (!data.free.empty()) {
    const int nf = static_cast<int>(data.free.size());
    std::vector<int> position(static_cast<std::size_t>(2 * n), -1);
    for (int k = 0; k < nf; ++k) {
      position[static_cast<std::size_t>(2 * data.free[static_cast<std::size_t>(k)])] = 2 * k;
      position[static_cast<std::size_t>(2 * data.free[static_cast<std::size_t>(k)] + 1)] = 2 * k + 1;
    }
    std::vector<Eigen::Triplet<double>> ff;
    for (int col = 0; col < data.K.outerSize(); ++col) {
      for (geometry::SparseMatrix::InnerIterator it(data.K, col); it; ++it) {
        const int pr = position[static_cast<std::size_t>(it.row())];
        const int pc = position[static_cast<std::size_t>(it.col())];
        if (pr >= 0 && pc >= 0) ff.emplace_back(pr, pc, it.value());
      }
    }
    geometry::SparseMatrix Kff(2 * nf, 2 * nf);
    Kff.setFromTriplets(ff.begin(), ff.end());
    auto solver = std::make_shared<Eigen::SimplicialLDLT<geometry::SparseMatrix>>(Kff);
    if (solver->info() != Eigen::Success) {
      invalid("curve_edit_precompute: the constrained system is singular");
    }
    data.solver = solver;
  }
  return data;
}

Points2 curve_edit_solve(const CurveEditData& data, const Points2& handle_positions) {
  if (handle_positions.rows() != static_cast<Eigen::Index>(data.handles.size())) {
    invalid("curve_edit_solve: expected " + std::to_string(data.handles.size()) +
            " handle positions, got shape " + detail::shape_of(handle_positions.rows(), 2));
  }
  if (!handle_positions.allFinite()) invalid("curve_edit_solve: non-finite handle position");
  const Eigen::Index n = data.original.rows();
  Points2 X = data.original;
  for (std::size_t k = 0; k < data.handles.size(); ++k) {
    X.row(data.handles[k]) = handle_positions.row(static_cast<Eigen::Index>(k));
  }
  if (data.free.empty()) return X;
  // Known coordinates into a full vector; the free block's right-hand side
  // is -K_fc x_c.
  Eigen::VectorXd x(2 * n);
  for (Eigen::Index v = 0; v < n; ++v) {
    x(2 * v) = X(v, 0);
    x(2 * v + 1) = X(v, 1);
  }
  const Eigen::Index nf = static_cast<Eigen::Index>(data.free.size());
  Eigen::VectorXd xc = x;
  for (int v : data.free) xc(2 * v) = xc(2 * v + 1) = 0.0;
  const Eigen::VectorXd Kx = data.K * xc;
  Eigen::VectorXd rhs(2 * nf);
  for (Eigen::Index k = 0; k < nf; ++k) {
    const int v = data.free[static_cast<std::size_t>(k)];
    rhs(2 * k) = -Kx(2 * v);
    rhs(2 * k + 1) = -Kx(2 * v + 1);
  }
  const Eigen::VectorXd xf = data.solver->solve(rhs);
  for (Eigen::Index k = 0; k < nf; ++k) {
    const int v = data.free[static_cast<std::size_t>(k)];
    X(v, 0) = xf(2 * k);
    X(v, 1) = xf(2 * k + 1);
  }
  return X;
}

}  // namespace depict::annotate
