#include "depict/texture/fold_repair.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include "depict/geometry/mesh_topology.h"
#include "depict/texture/bending_energy.h"
#include "depict/texture/errors.h"

namespace depict::texture {

using Kind = TextureError::Kind;

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

Eigen::Vector2d corner(const TextureCoords& X, const Faces& F, int f, int k) { return X.row(F(f, k)).transpose(); }

double double_area(const TextureCoords& X, const Faces& F, int f) {
  const Eigen::Vector2d p0 = corner(X, F, f, 0);
  return cross(corner(X, F, f, 1) - p0, corner(X, F, f, 2) - p0);
}

// Clamped log barrier on s = a / r (fold_repair.h) and its derivatives.
struct Barrier {
  double s0;
  double value(double s) const { return s >= s0 ? 0.0 : -(s - s0) * (s - s0) * std::log(s / s0); }
  double d1(double s) const { return s >= s0 ? 0.0 : -2.0 * (s - s0) * std::log(s / s0) - (s - s0) * (s - s0) / s; }
  double d2(double s) const {
    return s >= s0 ? 0.0 : -2.0 * std::log(s / s0) - 4.0 * (s - s0) / s + (s - s0) * (s - s0) / (s * s);
  }
};

// Gradient of a face's double area over (u0, u1, u2, v0, v1, v2).
Vector6d area_gradient(const TextureCoords& X, const Faces& F, int f) {
  const Eigen::Vector2d p0 = corner(X, F, f, 0), p1 = corner(X, F, f, 1), p2 = corner(X, F, f, 2);
  Vector6d g;
  g << p1.y() - p2.y(), p2.y() - p0.y(), p0.y() - p1.y(), p2.x() - p1.x(), p0.x() - p2.x(), p1.x() - p0.x();
  return g;
}

// The (constant) Hessian of the double area over (u0, u1, u2, v0, v1, v2).
Matrix6d area_hessian() {
  Eigen::Matrix3d K;
  K << 0, 1, -1, -1, 0, 1, 1, -1, 0;
  Matrix6d H = Matrix6d::Zero();
  H.topRightCorner<3, 3>() = K;
  H.bottomLeftCorner<3, 3>() = K.transpose();
  return H;
}

Matrix6d project_psd(const Matrix6d& H) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(H);
  const Vector6d lambda = eig.eigenvalues().cwiseMax(0.0);
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

// Largest alpha in (0, inf] such that face f stays positive along X + alpha D.
double face_max_step(const TextureCoords& X, const TextureCoords& D, const Faces& F, int f) {
  const Eigen::Vector2d e1 = corner(X, F, f, 1) - corner(X, F, f, 0), e2 = corner(X, F, f, 2) - corner(X, F, f, 0);
  const Eigen::Vector2d g1 = corner(D, F, f, 1) - corner(D, F, f, 0), g2 = corner(D, F, f, 2) - corner(D, F, f, 0);
  const double c = cross(e1, e2), b = cross(e1, g2) + cross(g1, e2), a = cross(g1, g2);
  const double inf = std::numeric_limits<double>::infinity();
  const double scale = std::abs(a) + std::abs(b) + std::abs(c);
  if (std::abs(a) <= 1e-14 * scale) return b < 0.0 ? -c / b : inf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return inf;
  const double sq = std::sqrt(disc);
  // Stable roots of a t^2 + b t + c.
  const double q = -0.5 * (b + (b >= 0.0 ? sq : -sq));
  double best = inf;
  for (double t : {q / a, q != 0.0 ? c / q : inf})
    if (t > 0.0) best = std::min(best, t);
  return best;
}

// Adds to `in` every vertex within `rings` face-rings of the seeds.
void grow(const geometry::MeshTopology& topology, const Faces& F, std::vector<int> seeds, int rings,
          std::vector<char>& in) {
  for (int v : seeds) in[v] = 1;
  for (int r = 0; r < rings; ++r) {
    std::vector<int> next;
    for (int v : seeds)
      for (const int f : topology.vertex_faces(v))
        for (int k = 0; k < 3; ++k)
          if (!in[F(f, k)]) {
            in[F(f, k)] = 1;
            next.push_back(F(f, k));
          }
    seeds = std::move(next);
  }
}

}  // namespace

std::vector<int> flipped_triangles(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& uv) {
  // The same areas and test as count_flipped_triangles (face indices
  // checked); a NaN area counts as flipped, so no repair accepts it.
  const Eigen::VectorXd a = signed_double_areas(F, uv);
  std::vector<int> out;
  for (Eigen::Index f = 0; f < a.size(); ++f)
    if (!(a(f) > 0.0)) out.push_back(static_cast<int>(f));
  return out;
}

FoldRepairResult repair_folds(const FoldRepairProblem& p, const SparseMatrix& Q,
                              const Eigen::Ref<const TextureCoords>& start,
                              const FoldRepairOptions& options) {
  const int n = static_cast<int>(p.target.rows());
  const Faces& F = p.F;
  if (start.rows() != n || Q.rows() != 2 * n || Q.cols() != 2 * n ||
      p.reference_area.size() != F.rows() || static_cast<int>(p.fixed.size()) != n ||
      p.values.rows() != static_cast<Eigen::Index>(p.rows.size()))
    throw TextureError(Kind::kInvalidArgument, "repair_folds: inconsistent problem sizes");
  const int start_flips = static_cast<int>(flipped_triangles(F, start).size());
  if (start_flips > 0)
    throw TextureError(Kind::kFoldedTexture, "repair_folds: the start has " + std::to_string(start_flips) +
                                                 " flipped triangles");
  const Barrier barrier{options.barrier_start};
  // phi' < 0 where the barrier acts, so its Hessian mu (phi'' / r^2 ga ga^T
  // + |phi'| / r (-H_a)) is made PSD by keeping the positive part of the
  // constant -H_a: cheaper than projecting each face's sum, and still PSD.
  const Matrix6d curvature = project_psd(-area_hessian());
  // Barrier weight per face: its reference area times the energy's local
  // stiffness (the mean diagonal of Q over its movable corners), so the
  // barrier is as strong against the energy where the map is squeezed as
  // where it is not.
  Eigen::VectorXd stiffness(n);
  double q_mean = 0.0;
  int q_count = 0;
  for (int v = 0; v < n; ++v) {
    stiffness(v) = 0.5 * (Q.coeff(v, v) + Q.coeff(v + n, v + n));
    if (!p.fixed[v]) {
      q_mean += stiffness(v);
      ++q_count;
    }
  }
  q_mean = q_count > 0 ? q_mean / q_count : 1.0;
  Eigen::VectorXd mu(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    double sum = 0.0;
    int count = 0;
    for (int k = 0; k < 3; ++k)
      if (!p.fixed[F(f, k)]) {
        sum += stiffness(F(f, k));
        ++count;
      }
    mu(f) = p.reference_area(f) * (count > 0 && sum > 0.0 ? sum / count : q_mean);
  }
  const Eigen::Vector2d extent = p.target.colwise().maxCoeff() - p.target.colwise().minCoeff();
  const double step_tolerance = options.tolerance * std::max(extent.norm(), 1e-300);

  const geometry::MeshTopology topology(n, F);
  std::vector<char> in_region(static_cast<std::size_t>(n), 0);
  {
    std::vector<int> seeds;
    for (int f : flipped_triangles(F, p.target))
      for (int k = 0; k < 3; ++k) seeds.push_back(F(f, k));
    if (options.initial_rings < 0)
      std::fill(in_region.begin(), in_region.end(), 1);
    else
      grow(topology, F, seeds, options.initial_rings, in_region);
  }

  FoldRepairResult result;
  TextureCoords X = start;
  double remaining = 1.0;  // fraction of the constraint rows' residual still to go
  {
    double worst = 0.0;
    for (std::size_t j = 0; j < p.rows.size(); ++j) {
      Eigen::RowVector2d value = p.values.row(static_cast<Eigen::Index>(j));
      for (std::size_t k = 0; k < p.rows[j].index.size(); ++k) value -= p.rows[j].weight[k] * X.row(p.rows[j].index[k]);
      worst = std::max(worst, value.cwiseAbs().maxCoeff());
    }
    if (worst <= 1e-12 * std::max(extent.norm(), 1e-300)) remaining = 0.0;
  }

  // The region's indexing, faces, restricted Q and symbolic factorization;
  // rebuilt only when the region grows.
  std::vector<int> region, local(static_cast<std::size_t>(n), -1), region_faces;
  std::vector<char> face_in(static_cast<std::size_t>(F.rows()), 0);
  SparseMatrix QR;
  std::vector<Eigen::Triplet<double>> q_triplets;
  Eigen::SimplicialLDLT<SparseMatrix> factor;
  bool region_changed = true;
  int m = 0;
  auto local_var = [&](int global_var) {
    const int v = global_var % n, l = local[v];
    return l < 0 ? -1 : (global_var / n) * m + l;
  };
  int descent_steps = 0;
  for (; result.iterations < options.max_iterations; ++result.iterations) {
    if (region_changed) {
      region.clear();
      std::fill(local.begin(), local.end(), -1);
      for (int v = 0; v < n; ++v)
        if (in_region[v] && !p.fixed[v]) {
          local[v] = static_cast<int>(region.size());
          region.push_back(v);
        }
      m = static_cast<int>(region.size());
      std::fill(face_in.begin(), face_in.end(), 0);
      region_faces.clear();
      for (int v : region)
        for (const int f : topology.vertex_faces(v))
          if (!face_in[f]) {
            face_in[f] = 1;
            region_faces.push_back(f);
          }
      q_triplets.clear();
      for (int c = 0; c < 2; ++c)
        for (int l = 0; l < m; ++l)
          for (SparseMatrix::InnerIterator it(Q, c * n + region[l]); it; ++it) {
            const int li = local_var(static_cast<int>(it.row()));
            if (li >= 0) q_triplets.emplace_back(li, c * m + l, it.value());
          }
      QR.resize(2 * m, 2 * m);
      QR.setFromTriplets(q_triplets.begin(), q_triplets.end());
    }
    result.region_vertices = m;

    // Outside vertices walk straight to the target.
    TextureCoords D = TextureCoords::Zero(n, 2);
    bool outside_moves = false;
    for (int v = 0; v < n; ++v)
      if (local[v] < 0 && !p.fixed[v]) {
        D.row(v) = p.target.row(v) - X.row(v);
        outside_moves = outside_moves || D.row(v).squaredNorm() > 0.0;
      }
    if (m == 0 && !outside_moves) break;
    // Two kinds of steps. While the constraints or the outside vertices are
    // still on their way (reaching), the region follows them at the least
    // cost in the local model of the energy and the barrier (the barrier's
    // push included, but no pull toward the target, which folds); then
    // Newton steps on the energy with the constraints held (descent).
    const bool reaching = remaining > 0.0 || outside_moves;
    const TextureCoords Y = X - p.target;
    Eigen::VectorXd y(2 * n), dout(2 * n);
    y << Y.col(0), Y.col(1);
    dout << D.col(0), D.col(1);
    const Eigen::VectorXd& pulled = reaching ? dout : y;

    // Linear term (Q pulled over the region's rows), and Hessian.
    Eigen::VectorXd g = Eigen::VectorXd::Zero(2 * m);
    for (int c = 0; c < 2; ++c)
      for (int l = 0; l < m; ++l) {
        double gj = 0.0;
        for (SparseMatrix::InnerIterator it(Q, c * n + region[l]); it; ++it) gj += it.value() * pulled(it.row());
        g(c * m + l) = gj;
      }
    std::vector<Eigen::Triplet<double>> triplets = q_triplets;
    double barrier_energy = 0.0;
    for (int f : region_faces) {
      const double r = p.reference_area(f), s = double_area(X, F, f) / r;
      int vars[6];
      for (int c = 0; c < 2; ++c)
        for (int k = 0; k < 3; ++k) vars[c * 3 + k] = local_var(c * n + F(f, k));
      const bool active = s < barrier.s0;
      Matrix6d Hf = Matrix6d::Zero();
      if (active) {
        barrier_energy += mu(f) * barrier.value(s);
        const Vector6d ga = area_gradient(X, F, f);
        const Vector6d gf = mu(f) * barrier.d1(s) / r * ga;
        for (int a = 0; a < 6; ++a)
          if (vars[a] >= 0) g(vars[a]) += gf(a);
        Hf = mu(f) * (barrier.d2(s) / (r * r) * ga * ga.transpose() - barrier.d1(s) / r * curvature);
      }
      // Every region face's block, zero while its barrier sleeps: one
      // pattern per region, so the symbolic factorization is reused.
      for (int a = 0; a < 6; ++a) {
        if (vars[a] < 0) continue;
        for (int b = 0; b < 6; ++b)
          if (vars[b] >= 0) triplets.emplace_back(vars[a], vars[b], Hf(a, b));
      }
    }
    SparseMatrix H(2 * m, 2 * m);
    H.setFromTriplets(triplets.begin(), triplets.end());

    // Constraint rows touching the region: C_R d_R = residual - C_out d_out
    // while reaching; C_R d_R = residual (rounding only) in descent.
    std::vector<Eigen::VectorXd> C;
    std::vector<double> rhs;
    for (std::size_t j = 0; j < p.rows.size(); ++j)
      for (int c = 0; c < 2; ++c) {
        Eigen::VectorXd row = Eigen::VectorXd::Zero(2 * m);
        double value = p.values(static_cast<Eigen::Index>(j), c);
        bool touches = false;
        for (std::size_t k = 0; k < p.rows[j].index.size(); ++k) {
          const int v = p.rows[j].index[k];
          const double w = p.rows[j].weight[k];
          value -= w * (X(v, c) + D(v, c));
          if (local[v] >= 0) {
            row(c * m + local[v]) += w;
            touches = true;
          }
        }
        if (touches) {
          C.push_back(std::move(row));
          rhs.push_back(value);
        }
      }

    if (m > 0) {
      if (region_changed) factor.analyzePattern(H);
      factor.factorize(H);
      if (factor.info() != Eigen::Success) break;
    }
    region_changed = false;
    Eigen::VectorXd d = m > 0 ? Eigen::VectorXd(-factor.solve(g)) : Eigen::VectorXd();
    if (!C.empty()) {
      const int k = static_cast<int>(C.size());
      Eigen::MatrixXd Ct(2 * m, k);
      for (int i = 0; i < k; ++i) Ct.col(i) = C[static_cast<std::size_t>(i)];
      const Eigen::MatrixXd W = factor.solve(Ct);
      const Eigen::MatrixXd S = Ct.transpose() * W;
      const Eigen::VectorXd b = Ct.transpose() * d - Eigen::Map<const Eigen::VectorXd>(rhs.data(), k);
      d -= W * S.completeOrthogonalDecomposition().solve(b);
    }
    for (int c = 0; c < 2; ++c)
      for (int l = 0; l < m; ++l) D(region[l], c) = d(c * m + l);

    // Longest fold-free step; the faces that cut it short from outside
    // the region grow the region.
    double alpha_max = std::numeric_limits<double>::infinity();
    std::vector<int> blocking;
    for (int f = 0; f < F.rows(); ++f) {
      if (!face_in[f] && !outside_moves) continue;
      const double t = face_max_step(X, D, F, f);
      alpha_max = std::min(alpha_max, t);
      bool outside_corner = false;
      for (int k = 0; k < 3; ++k) outside_corner = outside_corner || (local[F(f, k)] < 0 && !p.fixed[F(f, k)]);
      if (t < 1.0 / 0.9 && outside_corner) blocking.push_back(f);
    }
    if (!blocking.empty()) {
      // A face with a corner outside the region would fold on the way: take
      // it (and a ring around it) into the region and solve again.
      std::vector<int> seeds;
      for (int f : blocking)
        for (int k = 0; k < 3; ++k) seeds.push_back(F(f, k));
      grow(topology, F, seeds, 1, in_region);
      region_changed = true;
      continue;
    }
    double alpha = std::min(1.0, 0.9 * alpha_max);
    if (!reaching && alpha > 0.0) {
      // Feasible: backtrack on the energy (only the region's terms change).
      Eigen::VectorXd yr(2 * m);
      for (int c = 0; c < 2; ++c)
        for (int l = 0; l < m; ++l) yr(c * m + l) = Y(region[l], c);
      auto energy_at = [&](double step) {
        const Eigen::VectorXd ys = yr + step * d;
        double e = 0.5 * ys.dot(QR * ys);
        for (int f : region_faces) {
          auto at = [&](int k) {
            const int v = F(f, k), l = local[v];
            Eigen::Vector2d q = X.row(v).transpose();
            if (l >= 0) q += step * Eigen::Vector2d(d(l), d(m + l));
            return q;
          };
          const Eigen::Vector2d q0 = at(0);
          const double r = p.reference_area(f), s = cross(at(1) - q0, at(2) - q0) / r;
          if (!(s > 0.0)) return std::numeric_limits<double>::infinity();
          e += mu(f) * barrier.value(s);
        }
        return e;
      };
      const double e0 = 0.5 * yr.dot(QR * yr) + barrier_energy;
      const double slope = g.dot(d);
      for (int i = 0; i < 40 && energy_at(alpha) > e0 + 1e-4 * alpha * slope; ++i) alpha *= 0.5;
    }
    X += alpha * D;
    if (reaching) {
      if (alpha >= 1.0)
        for (int v = 0; v < n; ++v)
          if (local[v] < 0 && !p.fixed[v]) X.row(v) = p.target.row(v);
      remaining = alpha >= 1.0 ? 0.0 : remaining * (1.0 - alpha);
      continue;
    }
    ++descent_steps;
    const double moved = alpha * D.cwiseAbs().maxCoeff();
    if (moved <= step_tolerance) {
      result.converged = true;
      ++result.iterations;
      break;
    }
    if (descent_steps >= options.max_descent_steps) {
      ++result.iterations;
      break;
    }
  }
  if (!flipped_triangles(F, X).empty()) {  // rounding on a near-degenerate face: keep the start
    X = start;
    remaining = 1.0;
    result.converged = false;
  }
  result.uv = std::move(X);
  result.reached = 1.0 - remaining;
  return result;
}

TextureCoords uniform_fill(const Eigen::Ref<const Faces>& F, const Eigen::Ref<const TextureCoords>& uv,
                           const std::vector<char>& movable) {
  const int n = static_cast<int>(uv.rows());
  TextureCoords X = uv;
  std::vector<int> index(static_cast<std::size_t>(n), -1);
  int count = 0;
  for (int v = 0; v < n; ++v)
    if (movable[v]) index[v] = count++;
  if (count == 0) return X;
  std::vector<std::pair<int, int>> edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<Eigen::Triplet<double>> t;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(count, 2);
  for (const auto& [a, b] : edges)
    for (const auto& [i, j] : {std::make_pair(a, b), std::make_pair(b, a)}) {
      if (index[i] < 0) continue;
      t.emplace_back(index[i], index[i], 1.0);
      if (index[j] >= 0)
        t.emplace_back(index[i], index[j], -1.0);
      else
        rhs.row(index[i]) += X.row(j);
    }
  SparseMatrix L(count, count);
  L.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<SparseMatrix> factor(L);
  const Eigen::MatrixXd inner = factor.solve(rhs);
  if (factor.info() != Eigen::Success || !inner.allFinite())
    throw TextureError(Kind::kInvalidArgument, "uniform_fill: a movable vertex has no path to a kept one");
  for (int v = 0; v < n; ++v)
    if (index[v] >= 0) X.row(v) = inner.row(index[v]);
  return X;
}

TextureCoords tutte_embedding(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                              const std::vector<int>& boundary) {
  const int n = static_cast<int>(V.rows());
  if (boundary.size() < 3)
    throw TextureError(Kind::kInvalidArgument, "tutte_embedding: the boundary loop has fewer than 3 vertices");
  TextureCoords X = TextureCoords::Zero(n, 2);
  std::vector<char> interior(static_cast<std::size_t>(n), 1);
  std::vector<double> arc(boundary.size() + 1, 0.0);
  for (std::size_t k = 0; k < boundary.size(); ++k)
    arc[k + 1] = arc[k] + (V.row(boundary[(k + 1) % boundary.size()]) - V.row(boundary[k])).norm();
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const double theta = 2.0 * M_PI * arc[k] / arc.back();
    X.row(boundary[k]) << std::cos(theta), std::sin(theta);
    interior[boundary[k]] = 0;
  }
  return uniform_fill(F, X, interior);
}

FoldFreeStart fold_free_start(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                              const std::vector<int>& boundary, const Eigen::Ref<const TextureCoords>& uv,
                              int anchor_a, int anchor_b) {
  const int n = static_cast<int>(uv.rows());
  const Faces faces = F;
  const std::vector<int> flips = flipped_triangles(F, uv);
  FoldFreeStart out;
  if (flips.empty()) {
    out.uv = uv;
    out.rings = 0;
    return out;
  }
  const geometry::MeshTopology topology(n, faces);
  std::vector<int> seeds;
  for (int f : flips)
    for (int k = 0; k < 3; ++k) seeds.push_back(F(f, k));
  for (int rings = 2; rings <= 16; rings *= 2) {
    std::vector<char> movable(static_cast<std::size_t>(n), 0);
    grow(topology, faces, seeds, rings, movable);
    movable[anchor_a] = movable[anchor_b] = 0;
    TextureCoords X = uniform_fill(F, uv, movable);
    if (flipped_triangles(F, X).empty()) {
      out.uv = std::move(X);
      out.rings = rings;
      return out;
    }
  }
  // Tutte on a circle, then the similarity that puts the anchors back.
  const TextureCoords T = tutte_embedding(V, F, boundary);
  const std::complex<double> ta(T(anchor_a, 0), T(anchor_a, 1)), tb(T(anchor_b, 0), T(anchor_b, 1));
  const std::complex<double> ua(uv(anchor_a, 0), uv(anchor_a, 1)), ub(uv(anchor_b, 0), uv(anchor_b, 1));
  const std::complex<double> a = (ub - ua) / (tb - ta);
  out.uv.resize(n, 2);
  for (int v = 0; v < n; ++v) {
    const std::complex<double> z = a * (std::complex<double>(T(v, 0), T(v, 1)) - ta) + ua;
    out.uv.row(v) << z.real(), z.imag();
  }
  out.uv.row(anchor_a) = uv.row(anchor_a);
  out.uv.row(anchor_b) = uv.row(anchor_b);
  out.rings = -1;
  return out;
}

}  // namespace depict::texture
