#include "depict/shading/shading_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "depict/geometry/normals.h"

namespace depict::shading {

void ShadingModel::validate() const {
  if (!light.allFinite() || std::abs(light.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("shading: light must be a unit vector");
  }
  if (!(glossiness >= 0.0 && glossiness <= 1.0)) {
    throw std::invalid_argument("shading: glossiness must be in [0, 1], got " + std::to_string(glossiness));
  }
  if (!(exponent >= 1.0) || !std::isfinite(exponent)) {
    throw std::invalid_argument("shading: exponent must be >= 1, got " + std::to_string(exponent));
  }
}

Eigen::Vector3d ShadingModel::halfway(const Eigen::Vector3d& to_eye) const {
  const Eigen::Vector3d s = to_eye + light;
  const double n = s.norm();
  // Light exactly behind the surface as seen from the eye: any h orthogonal
  // to both works equally badly; use the eye direction.
  return n > 1e-12 ? Eigen::Vector3d(s / n) : to_eye;
}

double ShadingModel::intensity(const Eigen::Vector3d& n, const Eigen::Vector3d& to_eye) const {
  const double diffuse = std::max(0.0, n.dot(light));
  double result = (1.0 - glossiness) * diffuse;
  if (glossiness > 0.0) {
    const double specular = std::max(0.0, n.dot(halfway(to_eye)));
    result += glossiness * std::pow(specular, exponent);
  }
  return result;
}

Eigen::Vector3d ShadingModel::brightest_normal(const Eigen::Vector3d& to_eye) const {
  const Eigen::Vector3d h = halfway(to_eye);
  if (glossiness <= 0.0) return light;
  if (glossiness >= 1.0) return h;
  // rho restricted to the arc slerp(l, h, s) is unimodal for these terms.
  const double omega = std::acos(std::clamp(light.dot(h), -1.0, 1.0));
  if (omega < 1e-12) return light;
  const auto on_arc = [&](double s) -> Eigen::Vector3d {
    return (std::sin((1.0 - s) * omega) * light + std::sin(s * omega) * h) / std::sin(omega);
  };
  double lo = 0.0, hi = 1.0;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = intensity(on_arc(x1), to_eye), f2 = intensity(on_arc(x2), to_eye);
  for (int it = 0; it < 80; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = intensity(on_arc(x2), to_eye);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = intensity(on_arc(x1), to_eye);
    }
  }
  Eigen::Vector3d best = on_arc(0.5 * (lo + hi)).normalized();
  // The ends of the arc may beat the interior (golden section finds a local
  // maximum only if rho is unimodal; guard the end points).
  for (const Eigen::Vector3d& end : {light, h}) {
    if (intensity(end, to_eye) > intensity(best, to_eye)) best = end;
  }
  return best;
}

double ShadingModel::max_intensity(const Eigen::Vector3d& to_eye) const {
  return intensity(brightest_normal(to_eye), to_eye);
}

Eigen::VectorXd vertex_intensities(const Eigen::Ref<const geometry::Vertices>& V,
                                   const Eigen::Ref<const geometry::Faces>& F, const Camera& camera,
                                   const ShadingModel& shading) {
  const geometry::Normals N = geometry::vertex_normals(V, F);
  Eigen::VectorXd I(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d n = N.row(i).transpose();
    if (n.squaredNorm() == 0.0) {
      I[i] = 0.0;
      continue;
    }
    I[i] = shading.intensity(n, -camera.view_direction(V.row(i).transpose()));
  }
  return I;
}

}  // namespace depict::shading
