#include "mannequin/synth/camera.h"

#include <cmath>
#include <numbers>

namespace mannequin::synth {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

OrthoCamera OrthoCamera::fromAngles(double azimuth_deg, double elevation_deg, double roll_deg,
                                    double scale, const Eigen::Vector2d& offset) {
  OrthoCamera c;
  const Eigen::Matrix3d camera_to_world =
      (Eigen::AngleAxisd(azimuth_deg * kDeg, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(-elevation_deg * kDeg, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  c.rotation = camera_to_world.transpose();
  c.scale = scale;
  c.offset = offset;
  c.azimuth_deg = azimuth_deg;
  c.elevation_deg = elevation_deg;
  c.roll_deg = roll_deg;
  return c;
}

Eigen::Vector3d OrthoCamera::unproject(const Eigen::Vector2d& uv, double depth) const {
  const Eigen::Vector3d c((uv.x() - offset.x()) / scale, -(uv.y() - offset.y()) / scale, depth);
  return rotation.transpose() * c;
}

OrthoCamera sampleCamera(const CameraSamplerOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double pick = unit(rng);
  double azimuth;
  if (pick < o.front_share) {
    azimuth = o.front_sigma_deg * normal(rng);
  } else if (pick < o.front_share + o.three_quarter_share) {
    azimuth = (unit(rng) < 0.5 ? -45.0 : 45.0) + o.three_quarter_sigma_deg * normal(rng);
  } else {
    azimuth = 360.0 * unit(rng) - 180.0;
  }
  const double elevation = o.min_elevation_deg + (o.max_elevation_deg - o.min_elevation_deg) * unit(rng);
  const double roll = o.roll_sigma_deg * normal(rng);
  return OrthoCamera::fromAngles(azimuth, elevation, roll, 1.0, Eigen::Vector2d::Zero());
}

}  // namespace mannequin::synth
