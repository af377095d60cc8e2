#include "depict/shading/stroke_constraints.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "depict/geometry/normals.h"
#include "depict/shading/stroke_error.h"

namespace depict::shading {

const char* to_string(StrokeError::Kind kind) {
  switch (kind) {
    case StrokeError::Kind::kZeroLength: return "zero_length";
    case StrokeError::Kind::kMissesMesh: return "misses_mesh";
    case StrokeError::Kind::kStartsOnHighlight: return "starts_on_highlight";
    case StrokeError::Kind::kNotOnHighlight: return "not_on_highlight";
    case StrokeError::Kind::kMeshTooCoarse: return "mesh_too_coarse";
    case StrokeError::Kind::kEmptyRegion: return "empty_region";
    case StrokeError::Kind::kSolverFailure: return "solver_failure";
  }
  return "unknown";
}

namespace {

using geometry::Faces;
using geometry::Vertices;
using Kind = StrokeError::Kind;

Eigen::Vector3d row3(const Eigen::Ref<const Vertices>& V, int i) { return V.row(i).transpose(); }

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// First hit of the view ray through pixel q.
std::optional<geometry::RayHit> view_hit(const RayQuery& rays, const Camera& camera, const Eigen::Vector2d& q) {
  const Ray ray = camera.ray(q);
  const double t_min = camera.projection == Projection::kOrthographic
                           ? -std::numeric_limits<double>::infinity()
                           : 0.0;
  return rays(ray.origin, ray.direction, t_min);
}

RayQuery query_of(const geometry::TriangleBvh& bvh) {
  return [&bvh](const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min) {
    return bvh.intersect(origin, direction, t_min);
  };
}

// The projected triangle of a face and helpers for walking across it.
struct ImageTriangle {
  Eigen::Vector2d q[3];
  double z[3];  // depths, for perspective-correct interpolation
  double area2 = 0.0;  // twice the signed image area

  ImageTriangle(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F, const Camera& camera,
                int f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d x = row3(V, F(f, k));
      q[k] = camera.project(x);
      z[k] = camera.depth(x);
    }
    area2 = cross2(q[1] - q[0], q[2] - q[0]);
  }

  bool front_facing() const { return area2 > 0.0 && std::isfinite(area2); }

  // 2D barycentric coordinates of p.
  Eigen::Vector3d barycentric(const Eigen::Vector2d& p) const {
    return Eigen::Vector3d(cross2(q[1] - p, q[2] - p), cross2(q[2] - p, q[0] - p), cross2(q[0] - p, q[1] - p)) /
           area2;
  }
};

// 3D barycentrics from image barycentrics (perspective-correct).
Eigen::Vector3d surface_barycentric(const ImageTriangle& tri, const Eigen::Vector3d& image_bary,
                                    Projection projection) {
  if (projection == Projection::kOrthographic) return image_bary;
  Eigen::Vector3d w(image_bary[0] / tri.z[0], image_bary[1] / tri.z[1], image_bary[2] / tri.z[2]);
  return w / w.sum();
}

SurfacePoint make_surface_point(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F, int f,
                                const Eigen::Vector3d& bary, double arc) {
  SurfacePoint s;
  s.face = f;
  s.barycentric = bary;
  s.point = bary[0] * row3(V, F(f, 0)) + bary[1] * row3(V, F(f, 1)) + bary[2] * row3(V, F(f, 2));
  s.arc_length = arc;
  return s;
}

}  // namespace

StrokeTrace trace_stroke(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                         const Eigen::Ref<const Faces>& face_adjacency, const geometry::TriangleBvh& bvh,
                         const Camera& camera, const Eigen::Ref<const Curve2>& curve) {
  return trace_stroke(V, F, face_adjacency, query_of(bvh), camera, curve);
}

StrokeTrace trace_stroke(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                         const Eigen::Ref<const Faces>& face_adjacency, const RayQuery& bvh,
                         const Camera& camera, const Eigen::Ref<const Curve2>& curve) {
  if (face_adjacency.rows() != F.rows()) {
    throw std::invalid_argument("trace_stroke: face_adjacency must have #F rows");
  }
  if (curve.rows() < 2 || curve_length(curve) < 1e-9) {
    throw StrokeError(Kind::kZeroLength, "The stroke has zero length: draw a longer stroke.");
  }
  const Eigen::Vector3d lo = V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = V.colwise().maxCoeff().transpose();
  const double scene = (hi - lo).norm();

  StrokeTrace trace;
  bool have_first = false;
  bool walking = false;
  int face = -1;
  int entry_edge = -1;  // local edge index (face_adjacency convention) we entered through
  double arc = 0.0;
  const int max_steps = 4 * static_cast<int>(F.rows()) + 64;
  const auto clip_at_silhouette = [&](double at) {
    if (!trace.clipped_at_silhouette) trace.clipped_at = at;
    trace.clipped_at_silhouette = true;
    trace.left_mesh = true;
  };
  // Whether a hit after a silhouette lies on the surface the stroke left:
  // within a few times the image gap (in world units, at the last point's
  // depth) plus the hit face's size of the last point on the surface.
  const auto continues_surface = [&](const geometry::RayHit& hit, double at) {
    const Eigen::Vector3d x = hit.barycentric[0] * row3(V, F(hit.face, 0)) +
                              hit.barycentric[1] * row3(V, F(hit.face, 1)) +
                              hit.barycentric[2] * row3(V, F(hit.face, 2));
    const Eigen::Vector2d q = camera.project(trace.last.point);
    const double z = camera.depth(trace.last.point);
    const double pixel = (camera.unproject(q + Eigen::Vector2d::UnitX(), z) - camera.unproject(q, z)).norm();
    double size = 0.0;
    for (int k = 0; k < 3; ++k) size = std::max(size, (row3(V, F(hit.face, k)) - row3(V, F(hit.face, (k + 1) % 3))).norm());
    return (x - trace.last.point).norm() <= 3.0 * pixel * (at - trace.last.arc_length) + 2.0 * size;
  };

  for (Eigen::Index k = 0; k + 1 < curve.rows(); ++k) {
    const Eigen::Vector2d a = curve.row(k).transpose();
    const Eigen::Vector2d b = curve.row(k + 1).transpose();
    const double seg = (b - a).norm();
    if (seg <= 0.0) continue;
    const Eigen::Vector2d dir = (b - a) / seg;

    if (!walking) {
      const auto hit = view_hit(bvh, camera, a);
      if (hit && ImageTriangle(V, F, camera, hit->face).front_facing()) {
        if (trace.clipped_at_silhouette && !continues_surface(*hit, arc)) break;  // another part of the surface
        walking = true;
        face = hit->face;
        entry_edge = -1;
        if (!have_first) {
          trace.first = make_surface_point(V, F, face, hit->barycentric, arc);
          have_first = true;
        }
        trace.last = make_surface_point(V, F, face, hit->barycentric, arc);
      } else {
        if (have_first) trace.left_mesh = true;
        arc += seg;
        continue;
      }
    }

    // Walk from a to b across faces.
    const std::size_t segment_start = trace.crossings.size();
    const SurfacePoint last_visible = trace.last;
    double t = 0.0;
    for (int step = 0;; ++step) {
      if (step > max_steps) throw std::runtime_error("trace_stroke: the walk across faces did not terminate");
      const ImageTriangle tri(V, F, camera, face);
      const Eigen::Vector3d la = tri.barycentric(a);
      const Eigen::Vector3d lb = tri.barycentric(b);
      int exit_vertex = -1;
      double t_exit = std::numeric_limits<double>::infinity();
      for (int v = 0; v < 3; ++v) {
        const int edge = (v + 1) % 3;  // the edge opposite local vertex v
        if (edge == entry_edge) continue;
        const double dl = lb[v] - la[v];
        if (dl >= 0.0) continue;
        const double tv = std::max(-la[v] / dl, t);
        if (tv < t_exit) {
          t_exit = tv;
          exit_vertex = v;
        }
      }
      if (exit_vertex < 0 || t_exit > 1.0) break;  // b lies in this face

      const int edge = (exit_vertex + 1) % 3;
      const int u = F(face, (exit_vertex + 1) % 3);
      const int w = F(face, (exit_vertex + 2) % 3);
      const Eigen::Vector3d lt = la + t_exit * (lb - la);
      const double lu = std::max(lt[(exit_vertex + 1) % 3], 0.0);
      const double lw = std::max(lt[(exit_vertex + 2) % 3], 0.0);
      double mu = lu + lw > 0.0 ? lw / (lu + lw) : 0.5;  // image fraction towards w
      if (camera.projection == Projection::kPerspective) {
        const double zu = tri.z[(exit_vertex + 1) % 3], zw = tri.z[(exit_vertex + 2) % 3];
        mu = mu * zu / (mu * zu + (1.0 - mu) * zw);
      }
      const int next = face_adjacency(face, edge);
      if (next < 0) {
        // The curve leaves the mesh over its boundary.
        walking = false;
        trace.left_mesh = true;
        break;
      }
      const ImageTriangle next_tri(V, F, camera, next);
      if (!next_tri.front_facing()) {
        // A silhouette: the stroke is clipped here, and goes on only where
        // it comes back onto the same stretch of surface (a fold of a few
        // faces), not onto another part seen behind the silhouette.
        walking = false;
        clip_at_silhouette(arc + t_exit * seg);
        break;
      }
      EdgeCrossing c;
      c.v0 = u;
      c.v1 = w;
      c.a = 1.0 - mu;
      c.face_from = face;
      c.face_to = next;
      c.point = c.a * row3(V, u) + (1.0 - c.a) * row3(V, w);
      c.image_point = camera.project(c.point);
      c.image_tangent = dir;
      c.arc_length = arc + t_exit * seg;
      trace.crossings.push_back(c);

      // Local index of the shared edge in the next face.
      entry_edge = -1;
      for (int j = 0; j < 3; ++j) {
        if (face_adjacency(next, j) == face && ((F(next, j) == u && F(next, (j + 1) % 3) == w) ||
                                                (F(next, j) == w && F(next, (j + 1) % 3) == u))) {
          entry_edge = j;
        }
      }
      face = next;
      t = t_exit;
    }
    arc += seg;
    if (!walking) continue;

    // b is on `face`: check that nothing hides it.
    const ImageTriangle tri(V, F, camera, face);
    const Eigen::Vector3d bary = surface_barycentric(tri, tri.barycentric(b), camera.projection);
    trace.last = make_surface_point(V, F, face, bary, arc);
    const auto hit = view_hit(bvh, camera, b);
    if (hit && hit->face != face) {
      const Eigen::Vector3d hp = hit->barycentric[0] * row3(V, F(hit->face, 0)) +
                                 hit->barycentric[1] * row3(V, F(hit->face, 1)) +
                                 hit->barycentric[2] * row3(V, F(hit->face, 2));
      const double local = (row3(V, F(face, 0)) - row3(V, F(face, 1))).norm();
      if (camera.depth(hp) < camera.depth(trace.last.point) - (1e-6 * scene + 1e-2 * local)) {
        // b is hidden: drop what this segment crossed, clip the stroke at a.
        trace.crossings.resize(segment_start);
        trace.last = last_visible;
        walking = false;
        clip_at_silhouette(arc - seg);
      }
    }
  }
  if (!have_first) {
    throw StrokeError(Kind::kMissesMesh, "The stroke misses the mesh: draw it over the visible front of the surface.");
  }
  return trace;
}

std::vector<Highlight> find_highlights(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                       const geometry::MeshTopology& topology,
                                       const Eigen::Ref<const Eigen::VectorXd>& intensities,
                                       const geometry::TriangleBvh& bvh, const Camera& camera,
                                       const ShadingModel& shading, const HighlightOptions& options) {
  return find_highlights(V, F, topology, intensities, query_of(bvh), camera, shading, options);
}

std::vector<Highlight> find_highlights(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                                       const geometry::MeshTopology& topology,
                                       const Eigen::Ref<const Eigen::VectorXd>& intensities, const RayQuery& bvh,
                                       const Camera& camera, const ShadingModel& shading,
                                       const HighlightOptions& options) {
  const int n = static_cast<int>(V.rows());
  topology.require_size(n, F.rows(), "find_highlights");
  if (intensities.size() != n) {
    throw std::invalid_argument("find_highlights: intensities must have #V entries");
  }
  const geometry::Normals N = geometry::vertex_normals(V, F);
  std::vector<char> facing(n, 0);
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d x = row3(V, v);
    const bool in_front = camera.projection == Projection::kOrthographic || camera.depth(x) > 0.0;
    facing[v] = in_front && N.row(v).dot(-camera.view_direction(x)) > 0.0;
  }
  // Candidate peaks: local maxima of intensity among facing neighbours.
  std::vector<int> peaks;
  for (int v = 0; v < n; ++v) {
    if (!facing[v]) continue;
    bool is_max = true;
    for (int u : topology.neighbours(v)) {
      if (facing[u] && intensities[u] > intensities[v]) {
        is_max = false;
        break;
      }
    }
    if (!is_max) continue;
    const double top = shading.max_intensity(-camera.view_direction(row3(V, v)));
    if (intensities[v] >= options.min_fraction * top) peaks.push_back(v);
  }
  std::stable_sort(peaks.begin(), peaks.end(), [&](int a, int b) { return intensities[a] > intensities[b]; });

  const auto visible = [&](int v) {
    const Eigen::Vector3d x = row3(V, v);
    const auto hit = view_hit(bvh, camera, camera.project(x));
    if (!hit) return false;
    for (int k = 0; k < 3; ++k) {
      if (F(hit->face, k) == v) return true;
    }
    const Eigen::Vector3d hp = hit->barycentric[0] * row3(V, F(hit->face, 0)) +
                               hit->barycentric[1] * row3(V, F(hit->face, 1)) +
                               hit->barycentric[2] * row3(V, F(hit->face, 2));
    double local = 0.0;
    for (int u : topology.neighbours(v)) local = std::max(local, (row3(V, u) - x).norm());
    return camera.depth(hp) >= camera.depth(x) - 1e-3 * local;
  };
  // Flood fill from a peak over facing vertices within tol of its intensity.
  std::vector<int> stamp(n, -1);
  int stamp_id = 0;
  const auto flood = [&](int peak, double tol, const std::vector<int>& label) {
    std::vector<int> out{peak};
    stamp[peak] = stamp_id;
    for (std::size_t i = 0; i < out.size(); ++i) {
      for (int u : topology.neighbours(out[i])) {
        if (stamp[u] == stamp_id || !facing[u] || label[u] >= 0) continue;
        if (intensities[u] < intensities[peak] - tol) continue;
        stamp[u] = stamp_id;
        out.push_back(u);
      }
    }
    ++stamp_id;
    return out;
  };
  const auto extent = [&](const std::vector<int>& vs, Eigen::Vector2d* mean_out) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector2d> q;
    q.reserve(vs.size());
    for (int v : vs) q.push_back(camera.project(row3(V, v)));
    for (const auto& p : q) mean += p;
    mean /= static_cast<double>(q.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : q) cov += (p - mean) * (p - mean).transpose();
    cov /= static_cast<double>(q.size());
    if (mean_out) *mean_out = mean;
    const double tr = cov.trace(), det = cov.determinant();
    const double top = tr / 2.0 + std::sqrt(std::max(0.0, tr * tr / 4.0 - det));
    return std::sqrt(std::max(0.0, top));
  };

  std::vector<int> label(n, -1);
  const std::vector<int> no_label(n, -1);
  std::vector<Highlight> result;
  for (int peak : peaks) {
    if (label[peak] >= 0 || !visible(peak)) continue;
    Highlight h;
    h.peak = peak;
    h.intensity = intensities[peak];
    h.image_position = camera.project(row3(V, peak));
    h.vertices = flood(peak, options.tolerance, label);
    for (int v : h.vertices) label[v] = static_cast<int>(result.size());
    const double big = extent(h.vertices, nullptr);
    const double small = extent(flood(peak, options.tolerance / 4.0, no_label), nullptr);
    h.image_radius = 2.0 * big;
    h.core_radius = 2.0 * small;
    h.is_point = small <= 0.0 ? true : big >= options.point_extent_ratio * small;
    std::sort(h.vertices.begin(), h.vertices.end());
    result.push_back(std::move(h));
  }
  return result;
}

Eigen::Matrix3d minimal_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d axis = from.cross(to);
  const double c = from.dot(to);
  if (axis.norm() < 1e-12) {
    if (c > 0.0) return Eigen::Matrix3d::Identity();
    Eigen::Vector3d perp = from.unitOrthogonal();
    return Eigen::AngleAxisd(M_PI, perp).toRotationMatrix();
  }
  Eigen::Matrix3d K;
  K << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  return Eigen::Matrix3d::Identity() + K + K * K / (1.0 + c);
}

RotationRoots rotation_roots(const ShadingModel& shading, const Eigen::Vector3d& n0, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& to_eye, double target) {
  const auto f = [&](double alpha) {
    return shading.intensity(std::cos(alpha) * n0 + std::sin(alpha) * b, to_eye) - target;
  };
  RotationRoots roots;
  const double f0 = f(0.0);
  if (std::abs(f0) < 1e-12) {
    roots.reached_plus = roots.reached_minus = true;
    return roots;
  }
  constexpr int kSteps = 360;  // half-degree scan, then bisection
  for (int sign : {+1, -1}) {
    double prev_alpha = 0.0, prev = f0;
    double best_alpha = 0.0, best = std::abs(f0);
    bool reached = false;
    double root = 0.0;
    for (int k = 1; k <= kSteps; ++k) {
      const double alpha = sign * M_PI * k / kSteps;
      const double value = f(alpha);
      if (std::abs(value) < best) {
        best = std::abs(value);
        best_alpha = alpha;
      }
      if ((prev > 0.0) != (value > 0.0) || value == 0.0) {
        double lo = prev_alpha, hi = alpha, flo = prev;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          const double fm = f(mid);
          if ((fm > 0.0) == (flo > 0.0) && fm != 0.0) {
            lo = mid;
            flo = fm;
          } else {
            hi = mid;
          }
        }
        root = hi;
        reached = true;
        break;
      }
      prev_alpha = alpha;
      prev = value;
    }
    const double angle = reached ? root : best_alpha;
    if (sign > 0) {
      roots.plus = angle;
      roots.reached_plus = reached;
    } else {
      roots.minus = angle;
      roots.reached_minus = reached;
    }
  }
  return roots;
}

namespace {

// n_e, t and b = t x n_e of a crossing.
struct CrossingFrame {
  Eigen::Vector3d normal, tangent, binormal, to_eye;
};

CrossingFrame crossing_frame(const geometry::Normals& face_normal, const EdgeCrossing& c, const Camera& camera) {
  CrossingFrame fr;
  Eigen::Vector3d n = face_normal.row(c.face_from).transpose();
  if (c.face_to >= 0) n += face_normal.row(c.face_to).transpose();
  fr.normal = n.normalized();
  const Eigen::Vector3d v = camera.view_direction(c.point);
  fr.to_eye = -v;
  // The surface direction in n's tangent plane whose image is along the
  // curve: span{image direction, view ray} intersected with the plane.
  const Eigen::Vector3d w = camera.image_direction(c.image_tangent);
  Eigen::Vector3d t = w - (w.dot(fr.normal) / v.dot(fr.normal)) * v;
  t -= t.dot(fr.normal) * fr.normal;
  fr.tangent = t.normalized();
  fr.binormal = fr.tangent.cross(fr.normal);
  return fr;
}

Eigen::Vector3d rotated(const CrossingFrame& fr, double alpha) {
  return std::cos(alpha) * fr.normal + std::sin(alpha) * fr.binormal;
}

// The run of a shading stroke's crossings that is applied (§2.5.3, Fig.
// 2.11): a darkening stroke that passes a highlight, a local maximum of rho,
// is terminated there. Two signs of that:
//   - the preferred direction of rotation jumps: the smaller of the two
//     rotations reaching I_trg changes side. The preference (difference of
//     the two angles, averaged over a width of arc length so that the normal
//     noise of a scanned surface does not flip it) must exceed jump the
//     other way; the stroke is split where it changed sign, and half a
//     width is left out on both sides (the stroke's area would cover it);
//   - the curve runs within the core of a point highlight (find_highlights).
// Of the runs left, the first at least as long as the stroke is wide is
// kept (a stroke that starts on a highlight starts past it), else the
// longest. Brightening crossings neither split nor end a run.
struct StrokeSpan {
  std::size_t begin = 0, end = 0;
};

StrokeSpan highlight_free_span(const std::vector<EdgeCrossing>& crossings, const std::vector<RotationRoots>& roots,
                               const std::vector<double>& original, const std::vector<double>& target,
                               const std::vector<Highlight>& highlights, double width, double jump) {
  const std::size_t m = crossings.size();
  const double half = width / 2.0;
  const auto darkening = [&](std::size_t k) { return target[k] < original[k] - 1e-9; };
  // pull > 0: the plus direction is the shorter way.
  std::vector<double> pull(m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    if (!darkening(k)) continue;
    const double plus = std::abs(roots[k].plus) + (roots[k].reached_plus ? 0.0 : M_PI);
    const double minus = std::abs(roots[k].minus) + (roots[k].reached_minus ? 0.0 : M_PI);
    pull[k] = minus - plus;
  }
  std::vector<double> smooth(m, 0.0);
  {
    std::size_t lo = 0, hi = 0;
    double sum = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      while (hi < m && crossings[hi].arc_length <= crossings[k].arc_length + half) sum += pull[hi++];
      while (crossings[lo].arc_length < crossings[k].arc_length - half) sum -= pull[lo++];
      smooth[k] = sum / static_cast<double>(hi - lo);
    }
  }
  std::vector<char> dropped(m, 0);
  // Direction jumps.
  int state = 0;
  std::size_t run_start = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const int want = smooth[k] > jump ? +1 : smooth[k] < -jump ? -1 : 0;
    if (state == 0) {
      state = want;
    } else if (want == -state) {
      std::size_t split = k;
      while (split > run_start && smooth[split - 1] * state <= 0.0) --split;
      const double at = crossings[split].arc_length;
      for (std::size_t j = 0; j < m; ++j) {
        if (std::abs(crossings[j].arc_length - at) < half) dropped[j] = 1;
      }
      if (split < m) dropped[split] = 1;
      state = want;
      run_start = split;
    }
  }
  // Point highlight cores.
  for (std::size_t k = 0; k < m; ++k) {
    if (!darkening(k)) continue;
    for (const Highlight& h : highlights) {
      if (h.is_point && (crossings[k].image_point - h.image_position).norm() < h.core_radius) dropped[k] = 1;
    }
  }
  StrokeSpan first_long, longest;
  double longest_length = -1.0;
  for (std::size_t k = 0; k < m;) {
    if (dropped[k]) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < m && !dropped[e]) ++e;
    const double length = crossings[e - 1].arc_length - crossings[k].arc_length;
    if (length > longest_length) {
      longest_length = length;
      longest = {k, e};
    }
    if (length >= width && first_long.end == 0) first_long = {k, e};
    k = e;
  }
  return first_long.end > 0 ? first_long : longest;
}

// A surface point exactly at vertex v, on one of its faces.
SurfacePoint vertex_point(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F, int v) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) == v) {
        Eigen::Vector3d bary = Eigen::Vector3d::Zero();
        bary[k] = 1.0;
        return make_surface_point(V, F, static_cast<int>(f), bary, 0.0);
      }
    }
  }
  throw std::invalid_argument("vertex_point: loose vertex");
}

}  // namespace

StrokeTargets stroke_targets(const Eigen::Ref<const Vertices>& V, const Eigen::Ref<const Faces>& F,
                             const StrokeTrace& trace,
                             const Camera& camera, const ShadingModel& shading,
                             const StrokeAttributes& attributes, const std::vector<Highlight>& highlights,
                             const TargetOptions& options) {
  attributes.validate();
  const geometry::Normals face_normal = geometry::face_normals(V, F);
  StrokeTargets out;
  out.crossings = trace.crossings;
  out.clipped_at_silhouette = trace.clipped_at_silhouette;
  out.clipped_at = trace.clipped_at;
  std::vector<CrossingFrame> frames;
  frames.reserve(out.crossings.size());
  for (const EdgeCrossing& c : out.crossings) frames.push_back(crossing_frame(face_normal, c, camera));

  const std::size_t m = out.crossings.size();
  std::vector<RotationRoots> roots(m);
  std::vector<double> original(m), target(m);

  if (attributes.kind == StrokeKind::kShading) {
    for (std::size_t k = 0; k < m; ++k) {
      original[k] = shading.intensity(frames[k].normal, frames[k].to_eye);
      target[k] = target_intensity(attributes.mode, original[k], attributes.value, attributes.opacity);
      roots[k] = rotation_roots(shading, frames[k].normal, frames[k].binormal, frames[k].to_eye, target[k]);
    }
    // One rotation direction for the part kept: the smaller total angle.
    const auto choose_sign = [&](std::size_t begin, std::size_t end) {
      double plus = 0.0, minus = 0.0;
      for (std::size_t k = begin; k < end; ++k) {
        plus += std::abs(roots[k].plus) + (roots[k].reached_plus ? 0.0 : 10.0);
        minus += std::abs(roots[k].minus) + (roots[k].reached_minus ? 0.0 : 10.0);
      }
      return minus < plus - 1e-9 ? -1 : +1;
    };
    const StrokeSpan span = highlight_free_span(out.crossings, roots, original, target, highlights,
                                                attributes.width, options.direction_jump);
    if (span.begin >= span.end) {
      throw StrokeError(StrokeError::Kind::kStartsOnHighlight,
                        "The stroke lies on a highlight: a darkening stroke cannot erase a highlight, so nothing "
                        "of it is left. Draw it longer, beside the highlight, or use the highlight-motion brush.");
    }
    if (span.begin > 0) {
      out.started_past_highlight = true;
      out.started_at = out.crossings[span.begin - 1].arc_length;
    }
    if (span.end < m) {
      out.terminated_at_highlight = true;
      out.terminated_at = out.crossings[span.end].arc_length;
    }
    out.crossings = std::vector<EdgeCrossing>(out.crossings.begin() + static_cast<std::ptrdiff_t>(span.begin),
                                              out.crossings.begin() + static_cast<std::ptrdiff_t>(span.end));
    frames = std::vector<CrossingFrame>(frames.begin() + static_cast<std::ptrdiff_t>(span.begin),
                                        frames.begin() + static_cast<std::ptrdiff_t>(span.end));
    roots = std::vector<RotationRoots>(roots.begin() + static_cast<std::ptrdiff_t>(span.begin),
                                       roots.begin() + static_cast<std::ptrdiff_t>(span.end));
    original = std::vector<double>(original.begin() + static_cast<std::ptrdiff_t>(span.begin),
                                   original.begin() + static_cast<std::ptrdiff_t>(span.end));
    target = std::vector<double>(target.begin() + static_cast<std::ptrdiff_t>(span.begin),
                                 target.begin() + static_cast<std::ptrdiff_t>(span.end));
    int sign = choose_sign(0, out.crossings.size());
    if (attributes.flip_slope) sign = -sign;
    out.rotation_sign = sign;
    for (std::size_t k = 0; k < out.crossings.size(); ++k) {
      EdgeTarget e;
      e.edge_normal = frames[k].normal;
      e.tangent = frames[k].tangent;
      e.original_intensity = original[k];
      e.target_intensity = target[k];
      e.angle = sign > 0 ? roots[k].plus : roots[k].minus;
      e.reached = sign > 0 ? roots[k].reached_plus : roots[k].reached_minus;
      e.target_normal = rotated(frames[k], e.angle);
      out.edges.push_back(e);
    }
  } else if (attributes.kind == StrokeKind::kSilhouette) {
    // <n(alpha), e> = A cos(alpha) + B sin(alpha) = R cos(alpha - phi) = 0.
    double plus = 0.0, minus = 0.0;
    std::vector<double> phi(m);
    for (std::size_t k = 0; k < m; ++k) {
      phi[k] = std::atan2(frames[k].binormal.dot(frames[k].to_eye), frames[k].normal.dot(frames[k].to_eye));
      plus += phi[k] + M_PI / 2.0;
      minus += M_PI / 2.0 - phi[k];
    }
    int sign = minus < plus - 1e-9 ? -1 : +1;
    if (attributes.flip_slope) sign = -sign;
    out.rotation_sign = sign;
    for (std::size_t k = 0; k < m; ++k) {
      EdgeTarget e;
      e.edge_normal = frames[k].normal;
      e.tangent = frames[k].tangent;
      e.original_intensity = shading.intensity(frames[k].normal, frames[k].to_eye);
      e.angle = sign > 0 ? phi[k] + M_PI / 2.0 : phi[k] - M_PI / 2.0;

      e.target_normal = rotated(frames[k], e.angle);
      e.target_intensity = shading.intensity(e.target_normal, frames[k].to_eye);
      out.edges.push_back(e);
    }
  } else {
    // Highlight motion (Fig. 2.12).
    const Eigen::Vector2d start = camera.project(trace.first.point);
    const Highlight* from = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const Highlight& h : highlights) {
      const double d = (start - h.image_position).norm();
      // The core, not the whole highlight: a highlight whose tolerance
      // takes in a bright plane around it would otherwise claim strokes
      // started anywhere on that plane, and move a far peak.
      if (d < attributes.width / 2.0 + h.core_radius && d < best) {
        best = d;
        from = &h;
      }
    }
    if (!from) {
      throw StrokeError(StrokeError::Kind::kNotOnHighlight,
                        "A highlight-motion stroke must start on a highlight.");
    }
    const geometry::Normals N = geometry::vertex_normals(V, F);
    const Eigen::Vector3d x_old = row3(V, from->peak);
    const Eigen::Vector3d x_new = trace.last.point;
    const Eigen::Vector3d n_old = N.row(from->peak).transpose();
    Eigen::Vector3d n_new = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) n_new += trace.last.barycentric[k] * N.row(F(trace.last.face, k)).transpose();
    n_new.normalize();
    const Eigen::Vector3d x_new_trg = camera.unproject(camera.project(x_new), camera.depth(x_old));
    const Eigen::Vector3d x_old_trg = camera.unproject(camera.project(x_old), camera.depth(x_new));
    const Eigen::Vector3d n_star = shading.brightest_normal(-camera.view_direction(x_new_trg));
    const Eigen::Vector3d d = x_new_trg - x_old_trg;
    if (d.norm() < 1e-12 * (1.0 + x_old.norm())) {
      throw StrokeError(StrokeError::Kind::kZeroLength,
                        "The highlight-motion stroke ends where it starts: draw it to the new highlight position.");
    }
    const Eigen::Vector3d dn = d.normalized();
    Eigen::Vector3d n_old_trg = n_old - n_old.dot(dn) * dn;
    n_old_trg = n_old_trg.norm() > 1e-9 ? n_old_trg.normalized() : n_old;
    const Eigen::Quaterniond q_old(minimal_rotation(n_old, n_old_trg));
    const Eigen::Quaterniond q_new(minimal_rotation(n_new, n_star));
    const double s0 = trace.first.arc_length, s1 = trace.last.arc_length;
    for (std::size_t k = 0; k < m; ++k) {
      const double s = s1 > s0 ? std::clamp((out.crossings[k].arc_length - s0) / (s1 - s0), 0.0, 1.0) : 1.0;
      const Eigen::Matrix3d R = q_old.slerp(s, q_new).toRotationMatrix();
      EdgeTarget e;
      e.edge_normal = frames[k].normal;
      e.tangent = frames[k].tangent;
      e.original_intensity = shading.intensity(frames[k].normal, frames[k].to_eye);
      e.target_normal = (R * frames[k].normal).normalized();
      e.angle = std::acos(std::clamp(e.target_normal.dot(e.edge_normal), -1.0, 1.0));
      e.target_intensity = shading.intensity(e.target_normal, frames[k].to_eye);
      out.edges.push_back(e);
    }
    out.points.push_back({vertex_point(V, F, from->peak), x_old_trg});
    out.points.push_back({trace.last, x_new_trg});
  }
  for (std::size_t k = 0; k < out.edges.size(); ++k) {
    const EdgeCrossing& c = out.crossings[k];
    EdgeTarget& e = out.edges[k];
    e.target_edge = minimal_rotation(e.edge_normal, e.target_normal) * (row3(V, c.v0) - row3(V, c.v1));
  }
  // End faces of each run of crossings: their third vertex turns with the
  // crossed edge (StrokeTargets::end_edges).
  const auto add_end_face = [&](int face, std::size_t k) {
    const EdgeCrossing& c = out.crossings[k];
    for (int j = 0; j < 3; ++j) {
      const int o = F(face, j);
      if (o == c.v0 || o == c.v1) continue;
      const EdgeTarget& e = out.edges[k];
      out.end_edges.push_back(
          {o, c.v0, k, minimal_rotation(e.edge_normal, e.target_normal) * (row3(V, o) - row3(V, c.v0))});
    }
  };
  for (std::size_t k = 0; k < out.edges.size(); ++k) {
    const EdgeCrossing& c = out.crossings[k];
    if (k == 0 || out.crossings[k - 1].face_to != c.face_from) add_end_face(c.face_from, k);
    if (c.face_to >= 0 && (k + 1 == out.edges.size() || out.crossings[k + 1].face_from != c.face_to)) {
      add_end_face(c.face_to, k);
    }
  }
  return out;
}

}  // namespace depict::shading
