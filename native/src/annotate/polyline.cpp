#include "depict/annotate/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common.h"

namespace depict::annotate {

using detail::invalid;
using Eigen::Vector2d;

namespace {

void require_finite(const Points2& P, const char* what) {
  if (!P.allFinite()) invalid(std::string(what) + ": non-finite point");
}

void require_curve(const Points2& P, const char* what) {
  require_finite(P, what);
  if (P.rows() < 2 || polyline_length(P) <= 0.0) {
    detail::fail(AnnotateError::Kind::kStrokeTooShort,
                 std::string(what) + ": the polyline needs at least 2 distinct points, got " +
                     std::to_string(P.rows()) + " point(s) of total length " +
                     std::to_string(polyline_length(P)));
  }
}

// Cumulative arc length (unnormalised).
Eigen::VectorXd cumulative(const Points2& P) {
  Eigen::VectorXd s(P.rows());
  if (P.rows() == 0) return s;
  s(0) = 0.0;
  for (Eigen::Index i = 1; i < P.rows(); ++i) s(i) = s(i - 1) + (P.row(i) - P.row(i - 1)).norm();
  return s;
}

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Closed segments [p, q] and [r, s] intersect or touch.
bool segments_meet(const Vector2d& p, const Vector2d& q, const Vector2d& r, const Vector2d& s) {
  const double scale = std::max({(q - p).norm(), (s - r).norm(), 1e-300});
  const double eps = 1e-12 * scale * scale;
  const double d1 = cross2(q - p, r - p), d2 = cross2(q - p, s - p);
  const double d3 = cross2(s - r, p - r), d4 = cross2(s - r, q - r);
  auto on_segment = [](const Vector2d& a, const Vector2d& b, const Vector2d& c) {
    return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
           std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
  };
  if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) &&
      ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))) {
    return true;
  }
  if (std::abs(d1) <= eps && on_segment(p, q, r)) return true;
  if (std::abs(d2) <= eps && on_segment(p, q, s)) return true;
  if (std::abs(d3) <= eps && on_segment(r, s, p)) return true;
  if (std::abs(d4) <= eps && on_segment(r, s, q)) return true;
  return false;
}

}  // namespace

double polyline_length(const Points2& P) {
  require_finite(P, "polyline_length");
  double length = 0.0;
  for (Eigen::Index i = 1; i < P.rows(); ++i) length += (P.row(i) - P.row(i - 1)).norm();
  return length;
}

Eigen::VectorXd arc_length_parameters(const Points2& P) {
  require_curve(P, "arc_length_parameters");
  Eigen::VectorXd s = cumulative(P);
  return s / s(s.size() - 1);
}

Points2 remove_close_points(const Points2& P, double min_distance) {
  require_finite(P, "remove_close_points");
  if (!(min_distance >= 0.0)) invalid("remove_close_points: min_distance must be >= 0");
  std::vector<Vector2d> kept;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Vector2d p = P.row(i).transpose();
    if (kept.empty() || (p - kept.back()).norm() > min_distance) {
      kept.push_back(p);
    } else if (i == P.rows() - 1) {
      if (kept.size() == 1) {
        kept.push_back(p);  // keep both ends of a tiny stroke; the caller decides it is too short
      } else {
        kept.back() = p;
      }
    }
  }
  Points2 out(static_cast<Eigen::Index>(kept.size()), 2);
  for (std::size_t i = 0; i < kept.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = kept[i].transpose();
  return out;
}

Points2 resample_polyline(const Points2& P, int n) {
  if (n < 2) invalid("resample_polyline: n must be >= 2, got " + std::to_string(n));
  require_curve(P, "resample_polyline");
  const Eigen::VectorXd s = cumulative(P);
  const double total = s(s.size() - 1);
  Points2 out(n, 2);
  Eigen::Index seg = 0;
  for (int k = 0; k < n; ++k) {
    const double target = total * k / (n - 1);
    while (seg + 2 < P.rows() && s(seg + 1) < target) ++seg;
    const double len = s(seg + 1) - s(seg);
    const double u = len > 0.0 ? std::clamp((target - s(seg)) / len, 0.0, 1.0) : 0.0;
    out.row(k) = (1.0 - u) * P.row(seg) + u * P.row(seg + 1);
  }
  out.row(0) = P.row(0);
  out.row(n - 1) = P.row(P.rows() - 1);
  return out;
}

Points2 smooth_polyline(const Points2& P, int iterations) {
  if (iterations < 0) invalid("smooth_polyline: iterations must be >= 0");
  require_finite(P, "smooth_polyline");
  Points2 cur = P;
  for (int it = 0; it < iterations && P.rows() > 2; ++it) {
    Points2 next = cur;
    for (Eigen::Index i = 1; i + 1 < cur.rows(); ++i) {
      next.row(i) = 0.25 * cur.row(i - 1) + 0.5 * cur.row(i) + 0.25 * cur.row(i + 1);
    }
    cur = next;
  }
  return cur;
}

Vector2d polyline_point(const Points2& P, double t) {
  require_curve(P, "polyline_point");
  if (!std::isfinite(t)) invalid("polyline_point: non-finite t");
  const Eigen::VectorXd s = cumulative(P);
  const double target = std::clamp(t, 0.0, 1.0) * s(s.size() - 1);
  Eigen::Index seg = 0;
  while (seg + 2 < P.rows() && s(seg + 1) < target) ++seg;
  const double len = s(seg + 1) - s(seg);
  const double u = len > 0.0 ? std::clamp((target - s(seg)) / len, 0.0, 1.0) : 0.0;
  return ((1.0 - u) * P.row(seg) + u * P.row(seg + 1)).transpose();
}

Vector2d polyline_tangent(const Points2& P, double t) {
  require_curve(P, "polyline_tangent");
  if (!std::isfinite(t)) invalid("polyline_tangent: non-finite t");
  const Eigen::VectorXd s = cumulative(P);
  const double target = std::clamp(t, 0.0, 1.0) * s(s.size() - 1);
  Eigen::Index seg = 0;
  while (seg + 2 < P.rows() && (s(seg + 1) <= target || s(seg + 1) == s(seg))) ++seg;
  Vector2d d = (P.row(seg + 1) - P.row(seg)).transpose();
  // Skip zero-length segments backward if needed.
  for (Eigen::Index k = seg; d.norm() == 0.0 && k > 0; --k) d = (P.row(k) - P.row(k - 1)).transpose();
  return d.normalized();
}

PolylinePoint closest_point_on_polyline(const Points2& P, const Vector2d& q) {
  require_curve(P, "closest_point_on_polyline");
  detail::require_moderate(q, "closest_point_on_polyline: the query");
  const Eigen::VectorXd s = cumulative(P);
  PolylinePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i + 1 < P.rows(); ++i) {
    const Vector2d a = P.row(i).transpose(), b = P.row(i + 1).transpose();
    const Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vector2d c = a + u * ab;
    const double d = (q - c).norm();
    if (d < best.distance) {
      best.distance = d;
      best.point = c;
      best.segment = detail::to_int(i);
      best.t = (s(i) + u * (s(i + 1) - s(i))) / s(s.size() - 1);
    }
  }
  return best;
}

double distance_to_polyline(const Points2& P, const Vector2d& q) {
  if (P.rows() == 0) return std::numeric_limits<double>::infinity();
  if (P.rows() == 1 || polyline_length(P) == 0.0) return (P.row(0).transpose() - q).norm();
  return closest_point_on_polyline(P, q).distance;
}

bool polyline_self_intersects(const Points2& P) {
  require_curve(P, "polyline_self_intersects");
  const Eigen::Index n = P.rows() - 1;  // segments
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector2d a = P.row(i).transpose(), b = P.row(i + 1).transpose();
    if ((b - a).norm() == 0.0) continue;
    const Vector2d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const Vector2d c = P.row(j).transpose(), d = P.row(j + 1).transpose();
      if ((d - c).norm() == 0.0) continue;
      if (c.cwiseMax(d).x() < lo.x() || c.cwiseMin(d).x() > hi.x() || c.cwiseMax(d).y() < lo.y() ||
          c.cwiseMin(d).y() > hi.y()) {
        continue;
      }
      if (j == i + 1) {
        // Neighbours share b = c; they only "intersect" if they fold back
        // onto each other (collinear, opposite directions).
        const Vector2d u = b - a, v = d - c;
        if (std::abs(cross2(u, v)) <= 1e-12 * u.norm() * v.norm() && u.dot(v) < 0.0) return true;
        continue;
      }
      if (segments_meet(a, b, c, d)) return true;
    }
  }
  return false;
}

}  // namespace depict::annotate
