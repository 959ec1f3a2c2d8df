#include "mannequin/interpret/evaluation.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <cairo.h>

#include <filesystem>
#include <unistd.h>

#include "mannequin/core/error.h"
#include "mannequin/core/png.h"
#include "mannequin/eval/metrics.h"
#include "mannequin/export/preview.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/sketch/trace.h"

namespace mannequin::interpret {

synth::SynthOptions heldOutStyle(std::uint64_t seed) {
  synth::SynthOptions o;
  o.seed = seed;
  synth::AugmentOptions& a = o.augment;
  a.preset = "held-out";
  a.jitter_sigma = 0.006;
  a.wobble_amplitude = 0.007;
  a.part_translate_sigma = 0.015;
  a.limb_length_sigma = 0.14;
  a.head_size_sigma = 0.18;
  a.hide_part_probability = 0.03;
  a.hide_stroke_probability = 0.05;
  a.hide_joint_probability = 0.5;
  a.overshoot_probability = 0.5;
  a.overshoot_length = 0.035;
  a.ellipse_overdraw_probability = 0.4;
  a.break_probability = 0.15;
  a.rotation_sigma_deg = 5;
  o.hidden_lines_probability = 0.5;
  o.poses.shape_sigma = 0.05;
  o.cameras.front_share = 0.6;
  o.cameras.three_quarter_share = 0.3;
  o.cameras.three_quarter_sigma_deg = 20;
  return o;
}

nlohmann::json EvalResult::toJson() const {
  return {{"count", count},
          {"unreadable", unreadable},
          {"chamfer_m", chamfer},
          {"mpjpe_m", mpjpe},
          {"joint2d_px", joint2d_px},
          {"mpvpe_m", mpvpe},
          {"pa_mpjpe_m", pa_mpjpe},
          {"pa_mpjpe_limbs_m", pa_mpjpe_limbs},
          {"lifted_pa_mpjpe_limbs_m", lifted_pa_mpjpe_limbs},
          {"flat_pa_mpjpe_limbs_m", flat_pa_mpjpe_limbs},
          {"best_offered_pa_mpjpe_limbs_m", best_offered_pa_mpjpe_limbs},
          {"alternative_picked_share", alternative_picked_share},
          {"true_depth_pa_mpjpe_limbs_m", true_depth_pa_mpjpe_limbs},
          {"true_2d_pa_mpjpe_limbs_m", true_2d_pa_mpjpe_limbs},
          {"depth_sign_accuracy", depth_sign_accuracy},
          {"depth_sign_segments", depth_sign_segments},
          {"median_ms", median_ms},
          {"by_view", [&] {
             nlohmann::json groups = nlohmann::json::array();
             for (const ViewGroupError& g : by_view) {
               groups.push_back({{"view", g.view},
                                 {"count", g.count},
                                 {"pa_mpjpe_limbs_m", g.pa_mpjpe_limbs},
                                 {"joint2d_px", g.joint2d_px},
                                 {"depth_sign_accuracy", g.depth_sign_accuracy},
                                 {"depth_sign_segments", g.depth_sign_segments}});
             }
             return groups;
           }()},
          {"limb_joints_m", [&] {
             nlohmann::json joints = nlohmann::json::object();
             for (std::size_t k = 0; k < limb_joint_errors.size(); ++k) {
               joints[std::string(body::jointName(eval::limbJoints()[k]))] = limb_joint_errors[k];
             }
             return joints;
           }()},
          {"sketches", [&] {
             nlohmann::json rows = nlohmann::json::array();
             for (const SketchError& k : sketches) {
               rows.push_back({{"index", k.index},
                               {"view", by_view.empty() ? std::string() : by_view[k.view].view},
                               {"pa_mpjpe_limbs_m", k.pa_mpjpe_limbs},
                               {"joint2d_px", k.joint2d_px}});
             }
             return rows;
           }()}};
}

namespace {

const char* const kViewGroups[] = {"front", "three-quarter", "side", "back", "from above"};
constexpr int kViewGroupCount = sizeof kViewGroups / sizeof kViewGroups[0];

// Where the camera stood: "from above" past 20 degrees of elevation, else by
// how far the figure is turned from facing the viewer (0 to 180 degrees:
// front under 25, three-quarter to 65, side to 115, back beyond). The
// facing is read from the true camera-frame joints (hips and shoulders),
// so it holds for figures that lie, lean or twist as well.
int viewGroupOf(const synth::SyntheticSample& s) {
  if (s.camera.elevation_deg > 20) return 4;
  const body::JointPositions& j = s.drawn.rendered.joints_camera;
  const Eigen::Vector3d lateral =
      (j[body::kLeftHip] - j[body::kRightHip]) + (j[body::kLeftShoulder] - j[body::kRightShoulder]);
  const Eigen::Vector3d forward = lateral.cross(j[body::kNeck] - j[body::kPelvis]);
  const double turned = std::abs(std::atan2(forward.x(), forward.z())) * 180 / M_PI;
  return turned < 25 ? 0 : turned < 65 ? 1 : turned < 115 ? 2 : 3;
}

// A clean scan of the sketch, traced back into strokes: its visible lines
// drawn black on white (768 px, 3 px pen) and read as `infer` reads a PNG.
// `to_scan` receives the sketch -> scan pixel transform.
sketch::Sketch traceThroughScan(const sketch::Sketch& drawn, sketch::SimilarityTransform* to_scan) {
  sketch::RasterOptions scan;
  scan.size = 768;
  scan.line_width = 3.0;
  scan.antialias = sketch::Antialias::kExact;
  return sketch::traceInk(sketch::rasterizeSketch(drawn, scan, to_scan), {}, "scan");
}

// Mean, standard error and share below zero of per-sketch differences.
PairedDifference summarise(const std::vector<double>& differences) {
  PairedDifference d;
  d.count = int(differences.size());
  if (d.count == 0) return d;
  for (double x : differences) {
    d.mean += x;
    d.better_share += x < 0;
  }
  d.mean /= d.count;
  d.better_share /= d.count;
  if (d.count > 1) {
    double squares = 0;
    for (double x : differences) squares += (x - d.mean) * (x - d.mean);
    d.standard_error = std::sqrt(squares / (d.count - 1) / d.count);
  }
  return d;
}

nlohmann::json differenceJson(const PairedDifference& d) {
  return {{"count", d.count}, {"mean", d.mean}, {"standard_error", d.standard_error}, {"better_share", d.better_share}};
}

}  // namespace

nlohmann::json describeSplit(const synth::SynthOptions& split, EvalInput input) {
  nlohmann::json record = {{"seed", split.seed},
          {"input", input == EvalInput::kScan ? "scan" : "vector"},
          {"augment", split.augment.toJson()},
          {"hidden_lines_probability", split.hidden_lines_probability},
          {"two_piece_torso", split.primitives.two_piece_torso},
          {"camera_front_share", split.cameras.front_share},
          {"camera_three_quarter_share", split.cameras.three_quarter_share},
          {"camera_three_quarter_sigma_deg", split.cameras.three_quarter_sigma_deg},
          {"shape_sigma", split.poses.shape_sigma},
          {"canvas", split.canvas}};
  // Only when not the defaults, so that records written before these options stay comparable.
  if (split.poses.key_pose_set != "core") record["key_pose_set"] = split.poses.key_pose_set;
  if (!split.poses.key_poses.empty()) record["key_poses"] = split.poses.key_poses;
  if (!split.poses.held_out_poses.empty()) record["held_out_poses"] = split.poses.held_out_poses;
  if (split.poses.core_pose_weight != 1) record["core_pose_weight"] = split.poses.core_pose_weight;
  if (split.poses.allow_key_pose_contacts) record["allow_key_pose_contacts"] = true;
  return record;
}

nlohmann::json PairedComparison::toJson() const {
  nlohmann::json views = nlohmann::json::object();
  for (const auto& [view, d] : by_view) views[view] = differenceJson(d);
  return {{"pa_mpjpe_limbs_m", differenceJson(pa_mpjpe_limbs)},
          {"joint2d_px", differenceJson(joint2d_px)},
          {"by_view_pa_mpjpe_limbs_m", views}};
}

PairedComparison comparePaired(const std::vector<SketchError>& baseline, const std::vector<SketchError>& other) {
  std::map<int, const SketchError*> base_by_index;
  for (const SketchError& k : baseline) base_by_index[k.index] = &k;
  std::vector<double> limbs, px;
  std::vector<std::vector<double>> limbs_by_view(kViewGroupCount);
  for (const SketchError& k : other) {
    const auto found = base_by_index.find(k.index);
    if (found == base_by_index.end()) continue;
    const SketchError& b = *found->second;
    limbs.push_back(k.pa_mpjpe_limbs - b.pa_mpjpe_limbs);
    px.push_back(k.joint2d_px - b.joint2d_px);
    if (k.view >= 0 && k.view < kViewGroupCount) limbs_by_view[k.view].push_back(limbs.back());
  }
  if (limbs.empty()) throw InputError("the two evaluations share no sketch: compare runs of the same split");
  PairedComparison c;
  c.pa_mpjpe_limbs = summarise(limbs);
  c.joint2d_px = summarise(px);
  for (int g = 0; g < kViewGroupCount; ++g) {
    if (!limbs_by_view[g].empty()) c.by_view.emplace_back(kViewGroups[g], summarise(limbs_by_view[g]));
  }
  return c;
}

std::vector<SketchError> sketchErrorsFromJson(const nlohmann::json& eval_json) {
  if (!eval_json.is_object() || !eval_json.contains("sketches") || !eval_json["sketches"].is_array()) {
    throw InputError("not an evaluation record: it has no \"sketches\" list (write one with `mannequin eval --json`)");
  }
  std::vector<SketchError> sketches;
  for (const nlohmann::json& row : eval_json["sketches"]) {
    SketchError k;
    try {
      k.index = row.at("index").get<int>();
      k.pa_mpjpe_limbs = row.at("pa_mpjpe_limbs_m").get<double>();
      k.joint2d_px = row.at("joint2d_px").get<double>();
      const std::string view = row.at("view").get<std::string>();
      const auto* group = std::find(std::begin(kViewGroups), std::end(kViewGroups), view);
      if (group == std::end(kViewGroups)) throw InputError("unknown view \"" + view + "\"");
      k.view = int(group - std::begin(kViewGroups));
    } catch (const nlohmann::json::exception& e) {
      throw InputError("an evaluation record's sketch " + std::to_string(sketches.size()) +
                       " lacks index, view, pa_mpjpe_limbs_m or joint2d_px: " + e.what());
    }
    sketches.push_back(k);
  }
  return sketches;
}

EvalResult evaluateModel(const std::string& model_path, const synth::SynthOptions& split, int count,
                         const InterpretOptions& options, EvalInput input) {
  Interpreter interpreter(model_path);
  synth::SampleGenerator generator(split);
  EvalResult e;
  std::vector<double> times;
  int signs_right = 0;
  std::vector<int> group_signs_right(kViewGroupCount, 0);
  e.by_view.resize(kViewGroupCount);
  for (int g = 0; g < kViewGroupCount; ++g) e.by_view[g].view = kViewGroups[g];
  e.limb_joint_errors.assign(eval::limbJoints().size(), 0.0);
  for (int i = 0; i < count; ++i) {
    const synth::SyntheticSample s = generator.generate(std::uint64_t(i));
    if (s.drawn.rendered.sketch.strokes.empty()) continue;
    sketch::SimilarityTransform to_input;  // identity for vector input
    InterpretResult r;
    try {
      r = interpreter.interpret(
          input == EvalInput::kScan ? traceThroughScan(s.drawn.rendered.sketch, &to_input) : s.drawn.rendered.sketch,
          options);
    } catch (const InputError&) {
      ++e.unreadable;
      continue;
    }
    times.push_back(r.total_ms);
    const eval::PoseErrors err = eval::poseErrors(r.pose, r.shape, s.camera_pose, s.body.shape, 800, unsigned(i));
    e.chamfer += err.chamfer;
    e.mpjpe += err.mpjpe;
    e.mpvpe += err.mpvpe;
    e.pa_mpjpe += err.pa_mpjpe;
    e.pa_mpjpe_limbs += err.pa_mpjpe_limbs;
    for (Eigen::Index k = 0; k < err.limb_joint_distances.size(); ++k) {
      e.limb_joint_errors[k] += err.limb_joint_distances[k];
    }
    e.lifted_pa_mpjpe_limbs += eval::poseErrors(r.lifted, r.shape, s.camera_pose, s.body.shape, 0).pa_mpjpe_limbs;
    double best = err.pa_mpjpe_limbs;
    for (const Alternative& a : r.alternatives) {
      best = std::min(best, eval::poseErrors(a.pose, r.shape, s.camera_pose, s.body.shape, 0).pa_mpjpe_limbs);
    }
    e.best_offered_pa_mpjpe_limbs += best;
    e.alternative_picked_share += best < err.pa_mpjpe_limbs;
    double px = 0;
    for (int j = 0; j < body::kJointCount; ++j) {
      px += (to_input.applyInverse(r.detected[j]) - s.drawn.rendered.joints_image[j]).norm();
    }
    const double joint2d_px = px / body::kJointCount * (512.0 / split.canvas);
    e.joint2d_px += joint2d_px;
    const int view = viewGroupOf(s);
    ViewGroupError& group = e.by_view[view];
    ++group.count;
    group.pa_mpjpe_limbs += err.pa_mpjpe_limbs;
    group.joint2d_px += joint2d_px;
    e.sketches.push_back({i, view, err.pa_mpjpe_limbs, joint2d_px});
    // PA-MPJPE on the limbs of camera-frame joints against the truth.
    const body::JointPositions& truth = s.drawn.rendered.joints_camera;
    const Eigen::MatrixX3d tp = eval::selectJoints(truth, eval::limbJoints());
    auto limbError = [&](const body::JointPositions& joints) {
      const Eigen::MatrixX3d p = eval::selectJoints(joints, eval::limbJoints());
      return eval::meanDistance(eval::similarityAlignment(p, tp).apply(p), tp);
    };
    // Flat reference: the true camera-frame joints with their depth removed.
    body::JointPositions flat = truth;
    for (auto& p : flat) p.z() = 0;
    e.flat_pa_mpjpe_limbs += limbError(flat);
    const body::JointPositions fitted =
        body::forwardKinematics(body::Skeleton::fromShape(r.shape), r.pose).position;

    body::JointPositions with_true_depth = fitted, with_true_2d = truth;
    for (int j = 0; j < body::kJointCount; ++j) {
      with_true_depth[j].z() = truth[j].z() - truth[body::kPelvis].z() + fitted[body::kPelvis].z();
      with_true_2d[j].z() = fitted[j].z() - fitted[body::kPelvis].z() + truth[body::kPelvis].z();
    }
    e.true_depth_pa_mpjpe_limbs += limbError(with_true_depth);
    e.true_2d_pa_mpjpe_limbs += limbError(with_true_2d);
    // Depth signs of the limb segments, each ending at one of these joints.
    for (int j : {body::kLeftElbow, body::kRightElbow, body::kLeftWrist, body::kRightWrist, body::kLeftKnee,
                  body::kRightKnee, body::kLeftAnkle, body::kRightAnkle}) {
      const Eigen::Vector3d t = truth[j] - truth[body::jointParent(j)];
      if (std::abs(t.z()) < 0.3 * t.norm()) continue;
      const double f = fitted[j].z() - fitted[body::jointParent(j)].z();
      signs_right += (f > 0) == (t.z() > 0);
      group_signs_right[view] += (f > 0) == (t.z() > 0);
      ++group.depth_sign_segments;
      ++e.depth_sign_segments;
    }
    ++e.count;
  }
  if (e.count > 0) {
    for (double* v : {&e.chamfer, &e.mpjpe, &e.mpvpe, &e.pa_mpjpe, &e.pa_mpjpe_limbs, &e.lifted_pa_mpjpe_limbs,
                      &e.joint2d_px, &e.flat_pa_mpjpe_limbs, &e.best_offered_pa_mpjpe_limbs, &e.alternative_picked_share,
                      &e.true_depth_pa_mpjpe_limbs, &e.true_2d_pa_mpjpe_limbs}) {
      *v /= e.count;
    }
    e.depth_sign_accuracy = e.depth_sign_segments > 0 ? double(signs_right) / e.depth_sign_segments : 0.0;
    for (double& v : e.limb_joint_errors) v /= e.count;
    for (int g = 0; g < kViewGroupCount; ++g) {
      ViewGroupError& group = e.by_view[g];
      if (group.count > 0) {
        group.pa_mpjpe_limbs /= group.count;
        group.joint2d_px /= group.count;
      }
      if (group.depth_sign_segments > 0) {
        group.depth_sign_accuracy = double(group_signs_right[g]) / group.depth_sign_segments;
      }
    }
    std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
    e.median_ms = times[times.size() / 2];
  }
  return e;
}

void writeEvalSheet(const std::string& png_path, const std::string& model_path, const synth::SynthOptions& split,
                    int count) {
  namespace fs = std::filesystem;
  Interpreter interpreter(model_path);
  synth::SampleGenerator generator(split);
  const int cell = 200, columns = 5;
  cairo_surface_t* sheet = cairo_image_surface_create(CAIRO_FORMAT_RGB24, columns * cell, count * cell);
  cairo_t* cr = cairo_create(sheet);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const fs::path tmp = fs::temp_directory_path() / ("mannequin_sheet_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  auto paste = [&](const fs::path& png, double x, double y) {
    cairo_surface_t* img = cairo_image_surface_create_from_png(png.c_str());
    cairo_set_source_surface(cr, img, x, y);
    cairo_paint(cr);
    cairo_surface_destroy(img);
  };
  exporter::PreviewOptions views;
  views.cell_width = views.cell_height = cell;
  views.views = {{0, 0}, {90, 0}};
  views.floor = false;
  for (int i = 0; i < count; ++i) {
    const synth::SyntheticSample s = generator.generate(std::uint64_t(i));
    if (s.drawn.rendered.sketch.strokes.empty()) continue;
    const InterpretResult r = interpreter.interpret(s.drawn.rendered.sketch);
    synth::writeSynthContactSheet((tmp / "sketch.png").string(), {s}, 1, cell);
    views.caption = i == 0 ? "predicted" : "";
    exporter::writePosePreview((tmp / "pred.png").string(), r.pose, r.shape, views);
    views.caption = i == 0 ? "truth" : "";
    exporter::writePosePreview((tmp / "truth.png").string(), s.camera_pose, s.body.shape, views);
    paste(tmp / "sketch.png", 0, i * cell);
    paste(tmp / "pred.png", cell, i * cell);
    paste(tmp / "truth.png", 3 * cell, i * cell);
  }
  cairo_destroy(cr);
  fs::remove_all(tmp);
  writePngAndDestroy(sheet, png_path);
}

}  // namespace mannequin::interpret
