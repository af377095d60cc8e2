// The shading widget of thesis ch.2 §2.5: one directional light and a
// uniform material with Lambertian and glossy terms,
//
//   rho(n) = (1 - beta) <n, l>_+ + beta <n, h>_+^p,   h = (e + l) / |e + l|,
//
// where l is the unit direction TOWARDS the light, e = -v is the unit
// direction from the surface point towards the eye, beta the glossiness and
// p the Phong exponent. <x>_+ = max(x, 0): a normal facing away from the
// light (or from h) gets no light from that term. The thesis writes the
// unclamped formula for lit points; both agree there.
//
// This is a user-interface widget, not a renderer: the Blender viewport
// draws exactly this rho so that the user sees what the solver matches.
#pragma once

#include <Eigen/Core>

#include "depict/geometry/types.h"
#include "depict/shading/camera.h"

namespace depict::shading {

struct ShadingModel {
  Eigen::Vector3d light = Eigen::Vector3d::UnitZ();  // unit, towards the light
  double glossiness = 0.0;                           // beta in [0, 1]
  double exponent = 32.0;                            // p >= 1

  // Throws std::invalid_argument unless |light| = 1 (to 1e-6), beta is in
  // [0, 1], p >= 1 and all are finite.
  void validate() const;

  // Halfway vector h for the unit eye direction to_eye.
  Eigen::Vector3d halfway(const Eigen::Vector3d& to_eye) const;

  // rho(n) for a unit normal n and unit eye direction to_eye (both world).
  double intensity(const Eigen::Vector3d& n, const Eigen::Vector3d& to_eye) const;

  // The unit normal with the largest rho for this eye direction (the normal
  // of a point highlight), and that largest value. It lies on the shorter
  // great arc from l to h; found by golden-section search on that arc.
  Eigen::Vector3d brightest_normal(const Eigen::Vector3d& to_eye) const;
  double max_intensity(const Eigen::Vector3d& to_eye) const;
};

// rho at every vertex, with area-weighted vertex normals
// (geometry::vertex_normals) and to_eye = -camera.view_direction(V.row(i)).
// Returns a #V vector; loose vertices get 0.
Eigen::VectorXd vertex_intensities(const Eigen::Ref<const geometry::Vertices>& V,
                                   const Eigen::Ref<const geometry::Faces>& F, const Camera& camera,
                                   const ShadingModel& shading);

}  // namespace depict::shading
