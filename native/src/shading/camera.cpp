#include "depict/shading/camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace depict::shading {
namespace {

bool finite(const Eigen::Vector3d& x) { return x.allFinite(); }

}  // namespace

void Camera::validate() const {
  if (!finite(eye) || !finite(right) || !finite(up) || !finite(forward) || !principal_point.allFinite() ||
      !std::isfinite(scale)) {
    throw std::invalid_argument("camera: every field must be finite");
  }
  if (!(scale > 0.0)) throw std::invalid_argument("camera: scale must be > 0, got " + std::to_string(scale));
  constexpr double tol = 1e-6;
  if (std::abs(right.norm() - 1.0) > tol || std::abs(up.norm() - 1.0) > tol ||
      std::abs(forward.norm() - 1.0) > tol || std::abs(right.dot(up)) > tol ||
      std::abs(right.dot(forward)) > tol || std::abs(up.dot(forward)) > tol) {
    throw std::invalid_argument("camera: right, up and forward must be orthonormal");
  }
  if ((right.cross(up) + forward).norm() > 1e-5) {
    throw std::invalid_argument("camera: right x up must equal -forward (the camera looks down its -z axis)");
  }
}

double Camera::depth(const Eigen::Vector3d& p) const { return (p - eye).dot(forward); }

Eigen::Vector2d Camera::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - eye;
  Eigen::Vector2d xy(d.dot(right), d.dot(up));
  if (projection == Projection::kPerspective) xy /= d.dot(forward);
  return principal_point + scale * xy;
}

Eigen::Vector3d Camera::view_direction(const Eigen::Vector3d& p) const {
  if (projection == Projection::kOrthographic) return forward;
  return (p - eye).normalized();
}

Ray Camera::ray(const Eigen::Vector2d& q) const {
  const Eigen::Vector2d xy = (q - principal_point) / scale;
  if (projection == Projection::kOrthographic) {
    return {eye + xy.x() * right + xy.y() * up, forward};
  }
  return {eye, (forward + xy.x() * right + xy.y() * up).normalized()};
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& q, double z) const {
  Eigen::Vector2d xy = (q - principal_point) / scale;
  if (projection == Projection::kPerspective) xy *= z;
  return eye + xy.x() * right + xy.y() * up + z * forward;
}

Eigen::Vector3d Camera::image_direction(const Eigen::Vector2d& d) const { return d.x() * right + d.y() * up; }

Camera camera_from_view_and_window(const Eigen::Matrix4d& view_matrix, const Eigen::Matrix4d& window_matrix,
                                   double width, double height) {
  if (!(width > 0.0) || !(height > 0.0)) {
    throw std::invalid_argument("camera_from_view_and_window: region size must be positive, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  const Eigen::Matrix3d R = view_matrix.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0 ||
      view_matrix.row(3).transpose() != Eigen::Vector4d(0, 0, 0, 1)) {
    throw std::invalid_argument("camera_from_view_and_window: view_matrix must be a rigid motion");
  }
  Camera camera;
  camera.right = R.row(0).transpose();
  camera.up = R.row(1).transpose();
  camera.forward = -R.row(2).transpose();
  camera.eye = -R.transpose() * view_matrix.block<3, 1>(0, 3);
  const Eigen::Matrix4d& P = window_matrix;
  const double sx = P(0, 0) * width / 2.0;
  const double sy = P(1, 1) * height / 2.0;
  if (!(sx > 0.0) || std::abs(sx - sy) > 1e-6 * std::abs(sx)) {
    throw std::invalid_argument("camera_from_view_and_window: window_matrix must have square pixels");
  }
  camera.scale = sx;
  const Eigen::RowVector4d last = P.row(3);
  if (last == Eigen::RowVector4d(0, 0, 0, 1)) {
    camera.projection = Projection::kOrthographic;
    camera.principal_point = {width / 2.0 * (1.0 + P(0, 3)), height / 2.0 * (1.0 + P(1, 3))};
  } else if (last == Eigen::RowVector4d(0, 0, -1, 0)) {
    camera.projection = Projection::kPerspective;
    camera.principal_point = {width / 2.0 * (1.0 - P(0, 2)), height / 2.0 * (1.0 - P(1, 2))};
  } else {
    throw std::invalid_argument(
        "camera_from_view_and_window: window_matrix is neither orthographic nor perspective");
  }
  camera.validate();
  return camera;
}

}  // namespace depict::shading
