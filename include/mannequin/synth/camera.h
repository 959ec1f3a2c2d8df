// The orthographic camera of synthetic sketches and its sampler.
//
// Camera frame: x right, y up, z toward the viewer (the camera looks along
// -z). Image (sketch) frame: pixels, origin top-left, y down:
//
//   c = rotation * world,   u = offset.x + scale * c.x,   v = offset.y - scale * c.y
#pragma once

#include <random>

#include <Eigen/Geometry>

namespace mannequin::synth {

struct OrthoCamera {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world -> camera
  double scale = 200.0;                                    // pixels per metre
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();        // image position of the world origin, px
  double azimuth_deg = 0, elevation_deg = 0, roll_deg = 0; // how it was made (for labels)

  // Azimuth about +Y (0: in front of the figure, on +Z; 90: on its left, +X),
  // elevation above the horizon, roll about the viewing axis; degrees.
  static OrthoCamera fromAngles(double azimuth_deg, double elevation_deg, double roll_deg,
                                double scale, const Eigen::Vector2d& offset);

  Eigen::Vector2d project(const Eigen::Vector3d& world) const {
    const Eigen::Vector3d c = rotation * world;
    return {offset.x() + scale * c.x(), offset.y() - scale * c.y()};
  }
  // Unit world direction from the scene toward the viewer.
  Eigen::Vector3d towardViewer() const { return rotation.row(2).transpose(); }
  // The world point on the plane camera-z = depth that projects to image point uv.
  Eigen::Vector3d unproject(const Eigen::Vector2d& uv, double depth) const;
};

struct CameraSamplerOptions {
  double front_share = 0.45;          // azimuth ~ N(0, front_sigma)
  double three_quarter_share = 0.35;  // azimuth ~ +-45 + N(0, three_quarter_sigma)
  double front_sigma_deg = 15, three_quarter_sigma_deg = 15;  // the rest: uniform over the circle
  double min_elevation_deg = -20, max_elevation_deg = 35;
  double roll_sigma_deg = 3;
};

// Scale and offset are set later by the renderer (to fit the canvas).
OrthoCamera sampleCamera(const CameraSamplerOptions& options, std::mt19937_64& rng);

}  // namespace mannequin::synth
