#include "mannequin/interpret/interpreter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/interpret/training.h"
#include "mannequin/kinematics/ik_solver.h"

namespace mannequin::interpret {
namespace {

using Clock = std::chrono::steady_clock;
double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

struct LimbSegment {
  int proximal, distal;
  const char* name;
};
constexpr LimbSegment kSegments[] = {
    {body::kLeftShoulder, body::kLeftElbow, "left upper arm"},   {body::kLeftElbow, body::kLeftWrist, "left forearm"},
    {body::kRightShoulder, body::kRightElbow, "right upper arm"}, {body::kRightElbow, body::kRightWrist, "right forearm"},
    {body::kLeftHip, body::kLeftKnee, "left thigh"},             {body::kLeftKnee, body::kLeftAnkle, "left shin"},
    {body::kRightHip, body::kRightKnee, "right thigh"},          {body::kRightKnee, body::kRightAnkle, "right shin"},
};

// Least-squares weak-perspective fit (scale s, offset t) of camera-frame
// joints to image points: u = t.x + s x, v = t.y - s y.
void fitCamera(const body::JointPositions& joints, const body::JointArray<Eigen::Vector2d>& image,
               const body::JointArray<double>& weight, double* s, Eigen::Vector2d* t) {
  double W = 0;
  Eigen::Vector2d mean_xy = Eigen::Vector2d::Zero(), mean_uv = Eigen::Vector2d::Zero();
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Vector2d xy(joints[j].x(), -joints[j].y());  // flip y to image orientation
    W += weight[j];
    mean_xy += weight[j] * xy;
    mean_uv += weight[j] * image[j];
  }
  mean_xy /= W;
  mean_uv /= W;
  double num = 0, den = 0;
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Vector2d a = Eigen::Vector2d(joints[j].x(), -joints[j].y()) - mean_xy;
    num += weight[j] * a.dot(image[j] - mean_uv);
    den += weight[j] * a.squaredNorm();
  }
  *s = den > 1e-12 ? std::max(num / den, 1e-3) : 1.0;
  *t = mean_uv - *s * mean_xy;
}

}  // namespace

struct Interpreter::Impl {
  InterpreterNet net{nullptr};
  nlohmann::json metadata;
  std::unique_ptr<sketch::Rasterizer> rasterizer;
  std::vector<float> raster;
};

Interpreter::Interpreter(const std::string& model_path, int threads) : impl_(std::make_unique<Impl>()) {
  torch::set_num_threads(std::max(1, threads));
  impl_->net = loadModel(model_path, &impl_->metadata);
  sketch::RasterOptions ro;
  ro.size = impl_->net->config().raster_size;
  impl_->rasterizer = std::make_unique<sketch::Rasterizer>(ro);
  impl_->raster.resize(size_t(ro.size) * ro.size);
}

Interpreter::~Interpreter() = default;
Interpreter::Interpreter(Interpreter&&) noexcept = default;
Interpreter& Interpreter::operator=(Interpreter&&) noexcept = default;
const nlohmann::json& Interpreter::metadata() const { return impl_->metadata; }

InterpretResult Interpreter::interpret(const sketch::Sketch& input, const InterpretOptions& options) {
  const auto t0 = Clock::now();
  InterpretResult r;
  sketch::validateSketch(input, "sketch");
  if (input.strokes.empty()) throw InputError("the sketch has no strokes");
  const int S = impl_->net->config().raster_size, H = impl_->net->config().heatmapSize();
  const sketch::SimilarityTransform to_raster = impl_->rasterizer->rasterize(input, impl_->raster);
  const auto t1 = Clock::now();

  NetworkOutput out;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor x = torch::from_blob(impl_->raster.data(), {1, 1, S, S}, torch::kFloat32);
    out = impl_->net->forward(x);
  }
  const auto joints = out.joints.accessor<float, 3>();
  const auto conf = out.confidence.accessor<float, 2>();
  body::JointArray<Eigen::Vector2d> detected_raster;
  for (int j = 0; j < body::kJointCount; ++j) {
    detected_raster[j] = Eigen::Vector2d((joints[0][j][0] + 1) / 2 * S, (joints[0][j][1] + 1) / 2 * S);
    r.detected[j] = to_raster.applyInverse(detected_raster[j]);
    r.confidence[j] = std::clamp<double>(conf[0][j], 0.0, 1.0);
  }
  const torch::Tensor R = rotationFrom6d(out.rotations6d)[0].contiguous();
  const auto rot = R.accessor<float, 3>();
  for (int j = 0; j < body::kJointCount; ++j) {
    Eigen::Matrix3d m;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) m(a, b) = rot[j][a][b];
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d u = svd.matrixU();
    if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) *= -1;
    r.lifted.rotation[j] = Eigen::Quaterniond(u * svd.matrixV().transpose()).normalized();
  }
  r.lifted = body::clampToLimits(r.lifted);
  const torch::Tensor shape = out.shape[0].contiguous();
  r.shape = shapeFromVector(shape.data_ptr<float>());
  // Stroke parts: vote the mask labels under each stroke's visible nodes.
  const torch::Tensor labels = out.mask_logits[0].argmax(0).contiguous();
  const auto lab = labels.accessor<int64_t, 2>();
  for (const sketch::Stroke& st : input.strokes) {
    std::map<int, int> votes;
    for (int k = 0; k < st.size(); ++k) {
      if (!st.nodeVisible(k)) continue;
      const Eigen::Vector2d p = to_raster.apply(st.points[k]) * (double(H) / S);
      const int x = std::clamp(int(p.x()), 0, H - 1), y = std::clamp(int(p.y()), 0, H - 1);
      // The stroke lies on the part's outline: look at the pixel and its neighbours.
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int l = int(lab[std::clamp(y + dy, 0, H - 1)][std::clamp(x + dx, 0, H - 1)]);
          if (l > 0) ++votes[l];
        }
      }
    }
    if (votes.empty()) {
      r.stroke_parts.push_back(std::nullopt);
    } else {
      const auto best = std::max_element(votes.begin(), votes.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      r.stroke_parts.push_back(static_cast<body::BodyPart>(best->first - 1));
    }
  }
  const auto t2 = Clock::now();

  // Fitting in raster pixels, so weights and tolerances do not depend on the input's scale.
  const body::Skeleton skeleton = body::Skeleton::fromShape(r.shape);
  body::JointArray<double> weight;
  for (int j = 0; j < body::kJointCount; ++j) weight[j] = std::max(r.confidence[j], 0.02);
  double s_raster;
  Eigen::Vector2d t_raster;
  fitCamera(body::forwardKinematics(skeleton, r.lifted).position, detected_raster, weight, &s_raster, &t_raster);
  kinematics::ImageCamera camera;
  camera.scale = s_raster;
  camera.offset = t_raster;
  r.pose = r.lifted;
  kinematics::IkOptions ik;
  ik.max_iterations = options.fit_iterations;
  ik.restarts = 0;
  ik.regularization = options.prior_weight;
  ik.translation_regularization = 1e-6;
  ik.image_tolerance = 0.2;
  kinematics::IkSolver solver(skeleton, ik);
  auto fitProblem = [&]() {
    kinematics::IkProblem problem;
    problem.reference = r.lifted;
    for (int j = 0; j < body::kJointCount; ++j) {
      if (r.confidence[j] < options.min_confidence) continue;
      problem.goals.push_back(kinematics::imageGoal(j, camera, detected_raster[j], r.confidence[j]));
    }
    return problem;
  };
  if (options.fit) {
    const kinematics::IkProblem problem = fitProblem();
    if (!problem.goals.empty()) r.pose = solver.solve(r.lifted, problem).pose;
  }
  // Keep the pelvis at the origin: move the translation into the camera offset.
  const Eigen::Vector3d pelvis = r.pose.translation;
  camera.offset += camera.scale * Eigen::Vector2d(pelvis.x(), -pelvis.y());
  r.pose.translation.setZero();
  // Alternatives: mirror a foreshortened segment's distal joint through the
  // image plane at its proximal joint and solve again.
  if (options.max_alternatives > 0) {
    const body::JointTransforms fk = body::forwardKinematics(skeleton, r.pose);
    struct Candidate {
      double depth;
      const LimbSegment* seg;
    };
    std::vector<Candidate> candidates;
    for (const LimbSegment& seg : kSegments) {
      const Eigen::Vector3d d = fk.position[seg.distal] - fk.position[seg.proximal];
      if (std::abs(d.z()) > 0.3 * d.norm()) candidates.push_back({std::abs(d.z()) / d.norm(), &seg});
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.depth > b.depth; });
    for (const Candidate& c : candidates) {
      if (int(r.alternatives.size()) >= options.max_alternatives) break;
      const Eigen::Vector3d p = fk.position[c.seg->proximal];
      const Eigen::Vector3d d = fk.position[c.seg->distal] - p;
      kinematics::IkProblem problem;
      problem.reference = r.pose;
      problem.goals.push_back(kinematics::positionGoal(c.seg->distal, p + Eigen::Vector3d(d.x(), d.y(), -d.z()), 10.0 * s_raster));
      for (int j = 0; j < body::kJointCount; ++j) {
        if (r.confidence[j] >= options.min_confidence) problem.goals.push_back(kinematics::imageGoal(j, camera, detected_raster[j], r.confidence[j]));
      }
      kinematics::IkResult alt = solver.solve(r.pose, problem);
      const body::JointTransforms afk = body::forwardKinematics(skeleton, alt.pose);
      const Eigen::Vector3d ad = afk.position[c.seg->distal] - afk.position[c.seg->proximal];
      if (ad.z() * d.z() >= 0) continue;  // the limits do not allow the other reading
      double miss = 0;
      for (size_t g = 1; g < alt.goal_errors.size(); ++g) miss += alt.goal_errors[g];
      miss /= std::max<size_t>(1, alt.goal_errors.size() - 1);
      Alternative a;
      a.pose = alt.pose;
      a.pose.translation.setZero();
      a.description = std::string(c.seg->name) + (d.z() > 0 ? " away from the viewer" : " toward the viewer");
      a.score = std::exp(-miss / 3.0);
      r.alternatives.push_back(a);
    }
    std::sort(r.alternatives.begin(), r.alternatives.end(), [](const Alternative& a, const Alternative& b) { return a.score > b.score; });
  }
  // Camera into input pixels.
  r.scale = camera.scale / to_raster.scale;
  r.offset = to_raster.applyInverse(camera.offset);
  const auto t3 = Clock::now();
  r.normalize_ms = ms(t0, t1);
  r.network_ms = ms(t1, t2);
  r.fit_ms = ms(t2, t3);
  r.total_ms = ms(t0, t3);
  return r;
}

nlohmann::json resultToJson(const InterpretResult& r) {
  exporter::PoseDocument doc;
  doc.pose = r.pose;
  doc.shape = r.shape;
  doc.frame = "camera";
  const body::Skeleton skeleton = body::Skeleton::fromShape(r.shape);
  const body::JointTransforms fk = body::forwardKinematics(skeleton, r.pose);
  nlohmann::json confidence = nlohmann::json::object(), detected = nlohmann::json::object();
  for (int j = 0; j < body::kJointCount; ++j) {
    doc.image[j] = r.project(fk.position[j]);
    confidence[std::string(body::jointName(j))] = r.confidence[j];
    detected[std::string(body::jointName(j))] = {r.detected[j].x(), r.detected[j].y()};
  }
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& p : r.stroke_parts) parts.push_back(p ? std::string(body::bodyPartName(*p)) : "unknown");
  nlohmann::json alternatives = nlohmann::json::array();
  for (const Alternative& a : r.alternatives) {
    exporter::PoseDocument ad;
    ad.pose = a.pose;
    ad.shape = r.shape;
    ad.frame = "camera";
    nlohmann::json aj = exporter::poseToJson(ad);
    alternatives.push_back({{"description", a.description}, {"score", a.score}, {"global_orient", aj["global_orient"]},
                            {"body_pose", aj["body_pose"]}, {"joints", aj["joints"]}});
  }
  doc.extra = {{"parts", parts},
               {"confidence", confidence},
               {"detected", detected},
               {"camera", {{"scale", r.scale}, {"offset", {r.offset.x(), r.offset.y()}}}},
               {"alternatives", alternatives},
               {"timing_ms", {{"normalize", r.normalize_ms}, {"network", r.network_ms}, {"fit", r.fit_ms}, {"total", r.total_ms}}}};
  return exporter::poseToJson(doc);
}

}  // namespace mannequin::interpret
