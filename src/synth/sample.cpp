#include "mannequin/synth/sample.h"

#include <cairo.h>

#include <cmath>
#include <numbers>

#include "mannequin/core/error.h"
#include "mannequin/core/png.h"
#include "mannequin/export/pose_json.h"

namespace mannequin::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// SplitMix64: independent, well-mixed streams per (seed, index).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Scale and offset that put the figure's joints and strokes inside the
// canvas at a random size and place.
void frameCamera(const PosedBody& body, OrthoCamera& camera, double canvas, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::AlignedBox2d box;
  for (const body::PosedPrimitive& pp : body.posed) {
    const Eigen::Vector3d c = pp.world.translation();
    const double r = pp.primitive->radii.maxCoeff() + pp.primitive->length;
    const Eigen::Vector3d cam = camera.rotation * c;
    box.extend(Eigen::Vector2d(cam.x() - r, cam.y() - r));
    box.extend(Eigen::Vector2d(cam.x() + r, cam.y() + r));
  }
  const double extent = std::max(box.sizes().maxCoeff(), 0.3);
  camera.scale = canvas * (0.55 + 0.35 * unit(rng)) / extent;
  const Eigen::Vector2d size = camera.scale * box.sizes();
  const Eigen::Vector2d slack = (Eigen::Vector2d::Constant(canvas) - size).cwiseMax(0.0);
  // Image of camera point (x, y): (offset.x + s x, offset.y - s y).
  const double left = slack.x() * unit(rng), top = slack.y() * unit(rng);
  camera.offset = {left - camera.scale * box.min().x(), top + camera.scale * box.max().y()};
}

}  // namespace

bool SynthOptions::isValid(std::string* why) const {
  if (!poses.isValid(why) || !augment.isValid(why) || !raster_options.IsValid(why)) return false;
  if (!(canvas >= 64 && canvas <= 8192)) {
    if (why) *why = "synth: canvas must be in [64, 8192] pixels";
    return false;
  }
  if (mask_size < 8 || mask_size > 1024) {
    if (why) *why = "synth: mask_size must be in [8, 1024]";
    return false;
  }
  return true;
}

SampleGenerator::SampleGenerator(const SynthOptions& options)
    : options_(options), rasterizer_(options.raster_options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError(why);
}

SyntheticSample SampleGenerator::generate(std::uint64_t index) {
  const SynthOptions& o = options_;
  std::mt19937_64 rng(mix(mix(o.seed) ^ index));
  SyntheticSample s;
  s.index = index;
  s.body = samplePose(o.poses, rng);
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(s.body.shape, o.primitives);
  const body::Skeleton skeleton = body::Skeleton::fromShape(s.body.shape);
  const PosedBody posed(primitives, skeleton, s.body.pose);
  OrthoCamera camera = sampleCamera(o.cameras, rng);
  frameCamera(posed, camera, o.canvas, rng);
  RenderOptions render = o.render;
  if (o.hidden_lines_probability > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < o.hidden_lines_probability) {
    render.draw_hidden = true;
  }
  const RenderedSketch clean = renderSketch(posed, camera, render);
  s.drawn = augmentSketch(clean, o.augment, rng);
  s.drawn.rendered.sketch.width = s.drawn.rendered.sketch.height = o.canvas;

  // The augmentation's rotation is a camera roll: rotate camera coordinates about z.
  const Eigen::Matrix3d roll =
      Eigen::AngleAxisd(s.drawn.rotation_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.camera = camera;
  s.camera.rotation = roll * camera.rotation;
  s.camera.roll_deg += s.drawn.rotation_deg;
  s.camera_pose = s.body.pose;
  s.camera_pose.rotation[body::kPelvis] =
      Eigen::Quaterniond(s.camera.rotation) * s.body.pose.rotation[body::kPelvis];
  s.camera_pose.translation = s.camera.rotation * s.body.pose.translation;
  for (int j = 0; j < body::kJointCount; ++j) s.drawn.rendered.joints_camera[j] = roll * clean.joints_camera[j];

  if (o.raster && !s.drawn.rendered.sketch.strokes.empty()) {
    s.to_raster = rasterizer_.rasterize(s.drawn.rendered.sketch, s.raster);
    // Masks in the raster's frame at mask resolution, following the rotation.
    const double k = double(o.mask_size) / o.raster_options.size;
    const Eigen::Vector2d c = s.drawn.rotation_centre;
    const Eigen::Rotation2Dd rot(-s.drawn.rotation_deg * kDeg);
    Eigen::Affine2d image_to_mask = Eigen::Affine2d::Identity();
    image_to_mask.translate(k * s.to_raster.offset).scale(k * s.to_raster.scale);
    image_to_mask.translate(c).rotate(rot).translate(-c);
    renderPartMasks(posed, camera, image_to_mask, o.mask_size, s.masks);
  }
  return s;
}

nlohmann::json sampleLabels(const SyntheticSample& s) {
  exporter::PoseDocument doc;
  doc.pose = s.camera_pose;
  doc.shape = s.body.shape;
  doc.frame = "camera";
  for (int j = 0; j < body::kJointCount; ++j) doc.image[j] = s.drawn.rendered.joints_image[j];
  nlohmann::json visible = nlohmann::json::object();
  for (int j = 0; j < body::kJointCount; ++j) visible[std::string(body::jointName(j))] = s.drawn.rendered.joint_visible[j];
  doc.extra["joint_visible"] = visible;
  nlohmann::json strokes = nlohmann::json::array();
  const auto& list = s.drawn.rendered.sketch.strokes;
  for (size_t i = 0; i < list.size(); ++i) {
    const sketch::Stroke& st = list[i];
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector2d& p : st.points) points.push_back({p.x(), p.y()});
    nlohmann::json j = {{"part", st.part ? std::string(body::bodyPartName(*st.part)) : "unknown"},
                        {"line_type", std::string(sketch::lineTypeName(st.line_type))},
                        {"occlusion", s.drawn.rendered.occlusion[i]},
                        {"points", points}};
    if (!st.visible.empty()) j["visible"] = st.visible;
    if (st.joint) j["joint"] = std::string(body::jointName(*st.joint));
    strokes.push_back(j);
  }
  const Eigen::Vector3d rot = body::quaternionToAxisAngle(Eigen::Quaterniond(s.camera.rotation));
  return {{"index", s.index},
          {"source", s.body.source},
          {"pose", exporter::poseToJson(doc)},
          {"world_pose",
           exporter::poseToJson(exporter::PoseDocument{s.body.pose, s.body.shape, "world", {}, nlohmann::json::object()})},
          {"camera",
           {{"rotation", {rot.x(), rot.y(), rot.z()}},
            {"scale", s.camera.scale},
            {"offset", {s.camera.offset.x(), s.camera.offset.y()}},
            {"azimuth_deg", s.camera.azimuth_deg},
            {"elevation_deg", s.camera.elevation_deg},
            {"roll_deg", s.camera.roll_deg}}},
          {"hidden_strokes", s.drawn.hidden_strokes},
          {"strokes", strokes}};
}

Eigen::Vector3d partColour(std::optional<body::BodyPart> part) {
  if (!part) return {0.2, 0.2, 0.2};
  static const Eigen::Vector3d colours[body::kBodyPartCount] = {
      {0.85, 0.20, 0.20}, {0.60, 0.30, 0.20}, {0.20, 0.45, 0.85}, {0.35, 0.25, 0.70},
      {0.95, 0.55, 0.10}, {0.10, 0.65, 0.30}, {0.90, 0.75, 0.10}, {0.20, 0.80, 0.70},
      {0.80, 0.45, 0.60}, {0.45, 0.70, 0.95}, {0.75, 0.30, 0.55}, {0.30, 0.55, 0.25},
      {0.95, 0.40, 0.45}, {0.25, 0.75, 0.45}, {0.55, 0.35, 0.15}, {0.20, 0.50, 0.55}};
  return colours[static_cast<int>(*part)];
}

void writeSynthContactSheet(const std::string& path, const std::vector<SyntheticSample>& samples,
                            int columns, int cell) {
  const int n = static_cast<int>(samples.size());
  columns = std::max(1, std::min(columns, std::max(1, n)));
  const int rows = std::max(1, (n + columns - 1) / columns);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, columns * cell, rows * cell);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  sketch::RasterOptions frame;
  frame.size = cell;
  frame.margin = 0.06;
  for (int i = 0; i < n; ++i) {
    const sketch::Sketch& sk = samples[i].drawn.rendered.sketch;
    if (sk.strokes.empty()) continue;
    const sketch::SimilarityTransform t = sketch::normalizationTransform(sk, frame);
    const double x0 = (i % columns) * cell, y0 = (i / columns) * cell;
    cairo_set_source_rgb(cr, 0.85, 0.85, 0.88);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, x0 + 0.5, y0 + 0.5, cell - 1, cell - 1);
    cairo_stroke(cr);
    for (const sketch::Stroke& st : sk.strokes) {
      const Eigen::Vector3d c = partColour(st.part);
      cairo_set_source_rgb(cr, c.x(), c.y(), c.z());
      cairo_set_line_width(cr, std::clamp(st.width * 0.6, 0.6, 2.5));
      bool pen_down = false;
      for (int k = 0; k < st.size(); ++k) {
        if (!st.nodeVisible(k)) {
          pen_down = false;
          continue;
        }
        const Eigen::Vector2d p = t.apply(st.points[k]);
        pen_down ? cairo_line_to(cr, x0 + p.x(), y0 + p.y()) : cairo_move_to(cr, x0 + p.x(), y0 + p.y());
        pen_down = true;
      }
      cairo_stroke(cr);
    }
  }
  cairo_destroy(cr);
  writePngAndDestroy(surface, path);
}

}  // namespace mannequin::synth
