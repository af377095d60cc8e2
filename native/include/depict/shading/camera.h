// The view a shading stroke is drawn in (thesis ch.2 §2.5): an orthographic
// or a perspective camera and its projection P to the image plane, in pixels.
//
// Frames and units:
//   - world points are 3-vectors in the units of V;
//   - the camera frame is (right, up, forward), orthonormal and right-handed
//     in the sense right x up = -forward, i.e. the camera looks down its -z
//     axis as Blender's and OpenGL's views do. forward is the view direction
//     v of the thesis (it points from the eye into the scene);
//   - image coordinates are pixels, x to the right and y UP (Blender's
//     region coordinates), with the optical axis at principal_point.
//
// Projection of a world point p, with X = <p - eye, right>,
// Y = <p - eye, up> and depth z = <p - eye, forward>:
//   orthographic:  q = principal_point + scale * (X, Y)
//                  (scale = pixels per world unit; z may have any sign)
//   perspective:   q = principal_point + scale * (X, Y) / z
//                  (scale = focal length in pixels; defined for z > 0)
//
// With these conventions a face that is counter-clockwise seen from
// outside projects to a counter-clockwise (positive-area) image triangle
// exactly when it is front-facing.
#pragma once

#include <Eigen/Core>

namespace depict::shading {

enum class Projection { kOrthographic, kPerspective };

// A ray origin + t * direction, direction of unit length.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
};

struct Camera {
  Projection projection = Projection::kOrthographic;
  // Perspective: the centre of projection. Orthographic: any point of the
  // optical axis (it only fixes which world point maps to principal_point).
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d right = Eigen::Vector3d::UnitX();
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d forward = -Eigen::Vector3d::UnitZ();
  double scale = 1.0;  // pixels per world unit, or focal length in pixels
  Eigen::Vector2d principal_point = Eigen::Vector2d::Zero();

  // Throws std::invalid_argument unless right, up, forward are orthonormal
  // (to 1e-6) with right x up = -forward, scale > 0 and every field is
  // finite.
  void validate() const;

  // Depth <p - eye, forward> of p along the view direction.
  double depth(const Eigen::Vector3d& p) const;

  // Image position of p in pixels (see above). For a perspective camera the
  // caller must ensure depth(p) > 0; the result is not finite otherwise.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;

  // Unit view direction at p, pointing away from the viewer: forward for
  // orthographic, (p - eye) / |p - eye| for perspective. The thesis' v.
  Eigen::Vector3d view_direction(const Eigen::Vector3d& p) const;

  // The ray of all points projecting to pixel q, direction = view direction.
  // Orthographic rays start on the plane through eye perpendicular to
  // forward, so points behind that plane are reached with t < 0; callers
  // that need the whole scene should intersect with t from -infinity.
  Ray ray(const Eigen::Vector2d& q) const;

  // The point with image position q and depth z (the inverse of project()).
  Eigen::Vector3d unproject(const Eigen::Vector2d& q, double z) const;

  // World displacement w = right * d.x() + up * d.y(): the direction in which
  // a point moves to move its image along d without changing its depth.
  Eigen::Vector3d image_direction(const Eigen::Vector2d& d) const;
};

// Camera from the 4x4 matrices Blender exposes for a 3D viewport
// (RegionView3D.view_matrix and .window_matrix, as row-major numbers in the
// mathematical sense M[row][col]) and the region size in pixels.
// window_matrix(3, 3) == 1 means orthographic, otherwise perspective.
// Throws std::invalid_argument for a view matrix that is not a rigid
// motion, a non-positive region size, a projection with non-square pixels
// (|P00 w - P11 h| > 1e-6 |P00 w|) or a projective row that is neither
// (0, 0, 0, 1) nor (0, 0, -1, 0).
Camera camera_from_view_and_window(const Eigen::Matrix4d& view_matrix,
                                   const Eigen::Matrix4d& window_matrix, double width, double height);

}  // namespace depict::shading
