// Shared set-ups for the shading tests and benchmarks: cameras looking at
// the unit square or the unit sphere, and measurements of rendered results.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "depict/geometry/mesh_topology.h"
#include "depict/geometry/normals.h"
#include "depict/geometry/primitives.h"
#include "depict/shading/camera.h"
#include "depict/shading/shading_model.h"
#include "depict/shading/stroke.h"

namespace depict::shading::fixtures {

// The connectivity every stroke step takes with the mesh.
inline geometry::MeshTopology topology(const geometry::MeshData& mesh) { return {mesh.V.rows(), mesh.F}; }

// Orthographic camera looking down -z at the xy plane, `scale` pixels per
// unit, world origin at pixel (0, 0).
inline Camera top_camera(double scale) {
  Camera c;
  c.projection = Projection::kOrthographic;
  c.eye = Eigen::Vector3d(0, 0, 10);
  c.scale = scale;
  return c;
}

// Perspective camera on the +z axis at height h looking down, focal length
// f pixels, principal point at the image of (cx, cy, 0).
inline Camera top_perspective_camera(double h, double f, double cx, double cy) {
  Camera c;
  c.projection = Projection::kPerspective;
  c.eye = Eigen::Vector3d(cx, cy, h);
  c.scale = f;
  c.principal_point = Eigen::Vector2d(f * cx / h, f * cy / h);
  return c;
}

// Light towards the viewer, Lambertian: the set-up of Fig. 2.2.
inline ShadingModel frontal_light() {
  ShadingModel s;
  s.light = Eigen::Vector3d::UnitZ();
  s.glossiness = 0.0;
  return s;
}

// Straight polyline from a to b with `n` points.
inline Curve2 line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int n = 50) {
  Curve2 c(n, 2);
  for (int i = 0; i < n; ++i) c.row(i) = (a + (b - a) * (static_cast<double>(i) / (n - 1))).transpose();
  return c;
}

// Smallest interior angle over all faces, degrees.
inline double min_angle_degrees(const geometry::Vertices& V, const geometry::Faces& F) {
  double best = 180.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = V.row(F(f, k)).transpose();
      const Eigen::Vector3d b = V.row(F(f, (k + 1) % 3)).transpose();
      const Eigen::Vector3d c = V.row(F(f, (k + 2) % 3)).transpose();
      const double cosine = (b - a).normalized().dot((c - a).normalized());
      best = std::min(best, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI);
    }
  }
  return best;
}

}  // namespace depict::shading::fixtures
