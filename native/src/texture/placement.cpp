#include "depict/texture/placement.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <vector>

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>
#include <string>

#include "depict/geometry/mesh_topology.h"
#include "depict/texture/errors.h"
#include "depict/texture/bending_energy.h"
#include "depict/texture/lscm.h"

namespace depict::texture {

using Kind = TextureError::Kind;
using Complex = std::complex<double>;

namespace {

Complex as_complex(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }
Eigen::Vector2d as_vector(Complex z) { return {z.real(), z.imag()}; }

// Twice the signed area of (a, b, c).
double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Closed segments ab and cd share a point.
bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  const double d1 = orient(c, d, a), d2 = orient(c, d, b), d3 = orient(a, b, c), d4 = orient(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r, double o) {
    return o == 0.0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4);
}

// Winding number of a closed polygon around p.
int winding(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  int w = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && orient(a, b, p) > 0) ++w;
    } else if (b.y() <= p.y() && orient(a, b, p) < 0) {
      --w;
    }
  }
  return w;
}

void check_param(const Patch& patch, const Eigen::Ref<const TextureCoords>& X, const char* what) {
  if (X.rows() != patch.num_vertices())
    throw TextureError(Kind::kInvalidArgument, std::string(what) + ": expected " +
                                                   std::to_string(patch.num_vertices()) +
                                                   " by 2 coordinates (one row per patch vertex), got " +
                                                   std::to_string(X.rows()) + " by 2");
  for (Eigen::Index v = 0; v < X.rows(); ++v)
    if (!X.row(v).allFinite())
      throw TextureError(Kind::kInvalidArgument, std::string(what) + ": the coordinates of patch vertex " +
                                                     std::to_string(v) + " are not finite");
}

// The image coordinates of placement `request` for the parameterization
// param of patch: the centre at uv (0.5, 0.5), the image `height` mesh
// units tall there (the local stretch of param at the centre face), +v
// toward `up`.
TextureCoords image_coordinates(const Patch& patch, const TextureCoords& param,
                                const TexturePlacementRequest& request) {
  // Local stretch and the direction of `up` on the centre face.
  const int f = patch.local_face(request.center.face);
  const Eigen::Vector3d x0 = patch.V.row(patch.F(f, 0)), x1 = patch.V.row(patch.F(f, 1)),
                        x2 = patch.V.row(patch.F(f, 2));
  const Eigen::Vector2d p0 = param.row(patch.F(f, 0)), p1 = param.row(patch.F(f, 1)),
                        p2 = param.row(patch.F(f, 2));
  const Eigen::Vector3d e1 = x1 - x0, e2 = x2 - x0;
  const Eigen::Vector3d normal = e1.cross(e2);
  const double area3 = 0.5 * normal.norm();
  const double area2 = 0.5 * orient(p0, p1, p2);
  const double stretch = std::sqrt(std::abs(area2) / area3);  // param units per mesh unit
  // Gradient-based Jacobian: a tangent vector t maps to [e1 e2]^+ t in the
  // face's affine coordinates, then to param.
  Eigen::Matrix<double, 3, 2> E;
  E << e1, e2;
  Eigen::Matrix<double, 2, 2> P;
  P << (p1 - p0), (p2 - p0);
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d up_t = request.up - request.up.dot(n) * n;
  Complex up_dir(0.0, 1.0);
  if (up_t.norm() > 1e-9 * std::max(1.0, request.up.norm())) {
    const Eigen::Vector2d coeff = (E.transpose() * E).ldlt().solve(E.transpose() * up_t);
    const Eigen::Vector2d d = P * coeff;
    if (d.norm() > 0.0) up_dir = as_complex(d) / std::abs(as_complex(d));
  }
  const Eigen::Vector2d centre = interpolate_at(patch, param, request.center);
  // Image coordinates: centre -> (aspect/2, 1/2), up -> +Y, `height` mesh
  // units -> 1.
  Similarity2d s;
  s.a = Complex(0.0, 1.0) / up_dir / (stretch * request.height);
  s.b = Complex(0.5 * request.aspect, 0.5) - s.a * as_complex(centre);
  TextureCoords uv = s.apply_rows(param);
  uv.col(0) /= request.aspect;
  return uv;
}

// Cuts p's patch down to the faces joined to the centre face across edges
// whose corners all lie within kPatchReach of the image. A free-boundary map
// of a scan can magnify far parts of its patch by ten orders of magnitude in
// area; they show nothing of the image, and they make the deformation's
// bending energy so stiff there that two pins a few triangles apart are
// numerically dependent. Keeps the patch when the cut is not a disk.
bool trim_to_image(const geometry::TriangleMesh& mesh, const SurfacePoint& centre, TexturePlacement& p) {
  const Patch& patch = p.patch;
  auto near = [&](int v) {
    return p.uv.row(v).minCoeff() >= -kPatchReach && p.uv.row(v).maxCoeff() <= 1.0 + kPatchReach;
  };
  std::vector<char> keep(static_cast<std::size_t>(patch.num_faces()));
  int kept = 0;
  for (int f = 0; f < patch.num_faces(); ++f) {
    keep[f] = near(patch.F(f, 0)) && near(patch.F(f, 1)) && near(patch.F(f, 2));
    kept += keep[f];
  }
  const int start = patch.local_face(centre.face);
  if (kept == patch.num_faces() || start < 0 || !keep[start]) return false;
  const geometry::MeshTopology topology(patch.num_vertices(), patch.F);
  std::vector<char> seen(keep.size(), 0);
  std::vector<int> faces, stack{start};
  seen[start] = 1;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    faces.push_back(patch.faces(f));
    for (int k = 0; k < 3; ++k) {
      const int g = topology.face_adjacency()(f, k);
      if (g >= 0 && keep[g] && !seen[g]) {
        seen[g] = 1;
        stack.push_back(g);
      }
    }
  }
  Patch cut;
  try {
    cut = extract_patch(mesh, faces);
  } catch (const TextureError& e) {
    if (e.kind() != Kind::kNotADisk) throw;
    return false;
  }
  // Both vertex lists ascend by mesh id: the kept rows in one pass.
  TextureCoords param(cut.num_vertices(), 2), uv(cut.num_vertices(), 2);
  for (Eigen::Index i = 0, j = 0; i < cut.vertices.size(); ++i, ++j) {
    while (patch.vertices(j) != cut.vertices(i)) ++j;
    param.row(i) = p.param.row(j);
    uv.row(i) = p.uv.row(j);
  }
  p.patch = std::move(cut);
  p.param = std::move(param);
  p.uv = std::move(uv);
  return true;
}

}  // namespace

Eigen::Vector2d Similarity2d::apply(const Eigen::Vector2d& p) const { return as_vector(a * as_complex(p) + b); }

TextureCoords Similarity2d::apply_rows(const Eigen::Ref<const TextureCoords>& P) const {
  TextureCoords Q(P.rows(), 2);
  for (Eigen::Index i = 0; i < P.rows(); ++i) Q.row(i) = apply(Eigen::Vector2d(P.row(i).transpose())).transpose();
  return Q;
}

Similarity2d Similarity2d::inverse() const { return {1.0 / a, -b / a}; }

Similarity2d two_point_similarity(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                                  const Eigen::Vector2d& q2) {
  if (!p1.allFinite() || !p2.allFinite() || !q1.allFinite() || !q2.allFinite())
    throw TextureError(Kind::kInvalidArgument, "two_point_similarity: points must be finite");
  const Complex dp = as_complex(p2) - as_complex(p1);
  const Complex dq = as_complex(q2) - as_complex(q1);
  const double size = std::max({p1.norm(), p2.norm(), 1e-300});
  if (std::abs(dp) <= 1e-12 * size)
    throw TextureError(Kind::kInvalidArgument, "two-point placement: the two surface points coincide");
  if (std::abs(dq) == 0.0)
    throw TextureError(Kind::kInvalidArgument, "two-point placement: the two texture points coincide");
  Similarity2d s;
  s.a = dq / dp;
  s.b = as_complex(q1) - s.a * as_complex(p1);
  return s;
}

Eigen::Vector2d interpolate_at(const Patch& patch, const Eigen::Ref<const TextureCoords>& X,
                               const SurfacePoint& point) {
  check_param(patch, X, "interpolate_at");
  if (point.face < 0) throw TextureError(Kind::kInvalidArgument, "surface point has no face (a missed pick)");
  const int f = patch.local_face(point.face);
  if (f < 0)
    throw TextureError(Kind::kPickOutsidePatch,
                       "face " + std::to_string(point.face) + " is outside the texture's patch");
  SurfacePoint local{f, point.barycentric};
  const Eigen::Vector3d w = checked_barycentric(local, patch.num_faces(), "surface point");
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (int k = 0; k < 3; ++k) p += w(k) * X.row(patch.F(f, k)).transpose();
  return p;
}

TextureCoords place_two_points(const Patch& patch, const Eigen::Ref<const TextureCoords>& param,
                               const SurfacePoint& s1, const Eigen::Vector2d& uv1, const SurfacePoint& s2,
                               const Eigen::Vector2d& uv2, double aspect) {
  if (!(aspect > 0.0) || !std::isfinite(aspect))
    throw TextureError(Kind::kInvalidArgument, "two-point placement: aspect must be positive, got " +
                                                   std::to_string(aspect));
  const Eigen::Vector2d p1 = interpolate_at(patch, param, s1);
  const Eigen::Vector2d p2 = interpolate_at(patch, param, s2);
  const Eigen::Vector2d to_image(aspect, 1.0);
  const Similarity2d s = two_point_similarity(p1, p2, uv1.cwiseProduct(to_image), uv2.cwiseProduct(to_image));
  TextureCoords uv = s.apply_rows(param);
  uv.col(0) /= aspect;
  if (!uv.allFinite())
    throw TextureError(Kind::kInvalidArgument, "two-point placement: the surface points are too close for these "
                                               "texture points (the texture coordinates overflow)");
  return uv;
}

bool texture_inside_patch(const Patch& patch, const Eigen::Ref<const TextureCoords>& uv) {
  check_param(patch, uv, "texture_inside_patch");
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(patch.boundary.size());
  for (int b : patch.boundary) poly.emplace_back(uv.row(b).transpose());
  const Eigen::Vector2d corners[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& c : corners)
    if (winding(poly, c) == 0) return false;
  for (std::size_t i = 0; i < poly.size(); ++i)
    for (int k = 0; k < 4; ++k)
      if (segments_meet(poly[i], poly[(i + 1) % poly.size()], corners[k], corners[(k + 1) % 4])) return false;
  return true;
}

namespace {

// True when no mesh face outside the patch shares an edge with it: the patch
// is its whole connected component, and growing it further adds nothing.
bool covers_its_component(const geometry::TriangleMesh& mesh, const Patch& patch) {
  const Faces& adjacency = mesh.topology().face_adjacency();
  const Eigen::VectorXi& faces = patch.faces;  // ascending
  for (Eigen::Index i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int h = adjacency(faces(i), k);
      if (h >= 0 && !std::binary_search(faces.data(), faces.data() + faces.size(), h)) return false;
    }
  }
  return true;
}

}  // namespace

TexturePlacement place_texture(const geometry::TriangleMesh& mesh, const TexturePlacementRequest& request) {
  if (!(request.height > 0.0) || !std::isfinite(request.height) || !(request.aspect > 0.0) ||
      !std::isfinite(request.aspect) || !(request.margin >= 0.0) || !std::isfinite(request.margin) ||
      !request.up.allFinite()) {
    std::ostringstream s;
    s << "place_texture: height (" << request.height << ") and aspect (" << request.aspect
      << ") must be positive, margin (" << request.margin << ") >= 0, up finite";
    throw TextureError(Kind::kInvalidArgument, s.str());
  }
  const double width = request.aspect * request.height;
  double radius = 0.5 * std::hypot(width, request.height) * (1.0 + request.margin);
  TexturePlacement result;
  Patch patch, last_disk;
  TextureCoords param, uv;
  double last_radius = 0.0;
  for (;;) {
    ++result.attempts;
    try {
      patch = grow_disk_patch(mesh, request.center, radius);
    } catch (const TextureError& e) {
      if (e.kind() != Kind::kNotADisk) throw;
      std::ostringstream s;
      s << "a " << width << " x " << request.height << " texture does not fit on a disk-like part of the mesh "
        << "around the pick: at radius " << radius << " " << e.what();
      if (last_disk.num_faces() == 0) throw TextureError(Kind::kNotADisk, s.str());
      // Shrink back to the largest disk tried: the picture is clipped there.
      result.shrunk = true;
      result.limit = s.str();
      patch = std::move(last_disk);
      radius = last_radius;
      param = free_boundary_parameterization(patch.V, patch.F, patch.boundary, false);
      uv = image_coordinates(patch, param, request);
      break;
    }
    // Growth tries the plain LSCM map; the accepted patch gets the fold-free one.
    param = free_boundary_parameterization(patch.V, patch.F, patch.boundary, false);
    uv = image_coordinates(patch, param, request);
    if (texture_inside_patch(patch, uv) || covers_its_component(mesh, patch)) break;
    last_disk = std::move(patch);
    last_radius = radius;
    radius *= 1.25;
  }
  bool inside = texture_inside_patch(patch, uv);
  if (count_flipped_triangles(patch.F, param) > 0) {
    param = free_boundary_parameterization(patch.V, patch.F, patch.boundary, true);
    uv = image_coordinates(patch, param, request);
    inside = texture_inside_patch(patch, uv);
  }
  result.patch = std::move(patch);
  result.param = std::move(param);
  result.uv = std::move(uv);
  result.radius = radius;
  result.trimmed = trim_to_image(mesh, request.center, result);
  result.texture_inside = result.trimmed ? texture_inside_patch(result.patch, result.uv) : inside;
  return result;
}

}  // namespace depict::texture
