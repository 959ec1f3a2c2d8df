#include "mannequin/interpret/interpreter.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "mannequin/body/joint_limits.h"
#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/interpret/pose_refiner.h"
#include "mannequin/interpret/training.h"
#include "mannequin/kinematics/ik_solver.h"

namespace mannequin::interpret {
namespace {

using Clock = std::chrono::steady_clock;
double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// The refit's pull towards the answer, per rad^2, against the squared
// metres by which the refiner's joints are missed: slight, so the joints
// are met as far as the bones and limits allow.
constexpr double kRefinerPrior = 1e-3;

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
  JointLifter joint_lifter{nullptr};  // empty for models without one
  PoseRefiner pose_refiner{nullptr};  // likewise
  nlohmann::json metadata;
  // The network runs concurrently (inference only reads its weights); the
  // rasterizer's drawing surface is shared, so drawing takes turns.
  std::mutex raster_mutex;
  std::unique_ptr<sketch::Rasterizer> rasterizer;
};

Interpreter::Interpreter(const std::string& model_path, int threads) : impl_(std::make_unique<Impl>()) {
  torch::set_num_threads(std::max(1, threads));
  impl_->net = loadModel(model_path, &impl_->metadata, &impl_->joint_lifter, &impl_->pose_refiner);
  sketch::RasterOptions ro;
  ro.size = impl_->net->config().raster_size;
  impl_->rasterizer = std::make_unique<sketch::Rasterizer>(ro);
}

Interpreter::~Interpreter() = default;
Interpreter::Interpreter(Interpreter&&) noexcept = default;
Interpreter& Interpreter::operator=(Interpreter&&) noexcept = default;
const nlohmann::json& Interpreter::metadata() const { return impl_->metadata; }

namespace {

// Reads the network's rotations into a pose within limits: each 3 x 3 is
// projected to the nearest rotation first.
body::Pose poseFromRotations(const torch::Tensor& rotations6d) {
  const torch::Tensor R = rotationFrom6d(rotations6d)[0].contiguous();
  const auto rot = R.accessor<float, 3>();
  body::Pose pose;
  for (int j = 0; j < body::kJointCount; ++j) {
    Eigen::Matrix3d m;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) m(a, b) = rot[j][a][b];
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d u = svd.matrixU();
    if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) *= -1;
    pose.rotation[j] = Eigen::Quaterniond(u * svd.matrixV().transpose()).normalized();
  }
  return body::clampToLimits(pose);
}

// What the network reads from one raster of a batch: joints in [-1, 1]
// over the raster (x right, y down; InterpretOptions::peak_window_cells
// says how they are read from the heatmaps), their confidence, the probability
// that bone parent(j) -> j points toward the viewer (0.5 without a
// depth-sign head), the lifted pose (camera frame) and the shape vector.
struct NetworkReading {
  body::JointArray<Eigen::Vector2d> joints;
  body::JointArray<double> confidence{}, toward_viewer{};
  body::Pose lifted;
  std::array<float, kShapeSize> shape{};
};

// `batch_joints` [B, 24, 2]: the batch's 2D joints, read from its heatmaps.
NetworkReading readBatchItem(const NetworkOutput& out, const torch::Tensor& batch_joints, int64_t item) {
  NetworkReading reading;
  const torch::Tensor joints = batch_joints[item].contiguous(), conf = out.confidence[item].contiguous();
  const auto xy = joints.accessor<float, 2>();
  const auto c = conf.accessor<float, 1>();
  for (int j = 0; j < body::kJointCount; ++j) {
    reading.joints[j] = Eigen::Vector2d(xy[j][0], xy[j][1]);
    reading.confidence[j] = std::clamp<double>(c[j], 0.0, 1.0);
  }
  reading.toward_viewer.fill(0.5);
  if (out.depth_sign_logits.defined()) {
    const torch::Tensor p = torch::sigmoid(out.depth_sign_logits[item]).contiguous();
    const auto probability = p.accessor<float, 1>();
    for (int j = 0; j < body::kJointCount; ++j) reading.toward_viewer[j] = probability[j];
  }
  reading.lifted = poseFromRotations(out.rotations6d.narrow(0, item, 1));
  const torch::Tensor shape = out.shape[item].contiguous();
  std::copy_n(shape.data_ptr<float>(), kShapeSize, reading.shape.begin());
  return reading;
}

// The reading of the mirror image (columns reversed) mapped back onto the
// sketch: x negated, left and right swapped, the pose mirrored (the depth
// of every bone is unchanged by a left-right mirror).
NetworkReading unmirrored(const NetworkReading& m) {
  NetworkReading r = m;
  for (int j = 0; j < body::kJointCount; ++j) {
    const int k = body::mirroredJoint(j);
    r.joints[j] = Eigen::Vector2d(-m.joints[k].x(), m.joints[k].y());
    r.confidence[j] = m.confidence[k];
    r.toward_viewer[j] = m.toward_viewer[k];
  }
  r.lifted = body::mirrorPose(m.lifted);
  return r;
}

// Two readings of one sketch averaged: joints where both put them within
// `agree` (raster units of [-1, 1]); elsewhere the two found different
// strokes (typically a left-right confusion) and their midpoint would be on
// neither, so the more confident reading's joint stands. Rotations are
// averaged as sign-aligned quaternions, then kept within limits. Symmetric
// in a and b, so a mirrored drawing reads as the mirrored figure.
NetworkReading averaged(const NetworkReading& a, const NetworkReading& b, double agree) {
  NetworkReading r = a;
  for (int j = 0; j < body::kJointCount; ++j) {
    if ((a.joints[j] - b.joints[j]).norm() < agree) {
      r.joints[j] = (a.joints[j] + b.joints[j]) / 2;
      r.confidence[j] = (a.confidence[j] + b.confidence[j]) / 2;
    } else if (b.confidence[j] > a.confidence[j]) {
      r.joints[j] = b.joints[j];
      r.confidence[j] = b.confidence[j];
    }
    r.toward_viewer[j] = (a.toward_viewer[j] + b.toward_viewer[j]) / 2;
    const Eigen::Quaterniond& p = a.lifted.rotation[j];
    Eigen::Quaterniond q = b.lifted.rotation[j];
    if (p.dot(q) < 0) q.coeffs() = -q.coeffs();
    r.lifted.rotation[j] = Eigen::Quaterniond(p.coeffs() + q.coeffs()).normalized();
  }
  r.lifted = body::clampToLimits(r.lifted);
  for (int k = 0; k < kShapeSize; ++k) r.shape[k] = (a.shape[k] + b.shape[k]) / 2;
  return r;
}

// Each stroke's body part: a vote of the mask labels under its visible nodes.
std::vector<std::optional<body::BodyPart>> strokeParts(const sketch::Sketch& input, const torch::Tensor& mask_logits,
                                                       const sketch::SimilarityTransform& to_raster, int S) {
  const torch::Tensor labels = mask_logits[0].argmax(0).contiguous();
  const auto lab = labels.accessor<int64_t, 2>();
  const int H = int(labels.size(0));
  std::vector<std::optional<body::BodyPart>> parts;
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
      parts.push_back(std::nullopt);
    } else {
      const auto best = std::max_element(votes.begin(), votes.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      parts.push_back(static_cast<body::BodyPart>(best->first - 1));
    }
  }
  return parts;
}

// How far a segment leaves the image plane: dz / length, in [-1, 1]
// (positive toward the viewer).
double outOfPlane(const body::JointTransforms& fk, const LimbSegment& seg) {
  const Eigen::Vector3d d = fk.position[seg.distal] - fk.position[seg.proximal];
  return d.norm() > 1e-9 ? d.z() / d.norm() : 0.0;
}

// The whole figure turned to face the other way: every joint reflected
// through the image plane (z -> -z) with left and right swapped. It draws
// the same lines (each joint lands on its mirror joint's image point), so
// it is the reading a drawing cannot rule out by its 2D alone: a front view
// against a back view. As a pose: the sagittal mirror (x -> -x, sides
// swapped) turned half a turn about the vertical axis (diag(1,1,-1) =
// R_y(pi) diag(-1,1,1)). Scored by the network's belief that the drawn
// limbs point the other way, weighted by how far each leaves the image plane.
Alternative facingFlip(const body::Pose& pose, const body::JointTransforms& fk,
                       const body::JointArray<double>& toward_viewer) {
  Alternative flipped;
  flipped.pose = body::mirrorPose(pose);
  flipped.pose.rotation[body::kPelvis] =
      (Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY())) * flipped.pose.rotation[body::kPelvis])
          .normalized();
  flipped.pose.translation.setZero();
  double weight = 0, log_p = 0;
  for (const LimbSegment& seg : kSegments) {
    const double dz = outOfPlane(fk, seg);
    const double p_other = dz > 0 ? 1 - toward_viewer[seg.distal] : toward_viewer[seg.distal];
    weight += std::abs(dz);
    log_p += std::abs(dz) * std::log(std::clamp(p_other, 1e-6, 1.0));
  }
  flipped.score = weight > 1e-6 ? std::exp(log_p / weight) : 0.5;
  const Eigen::Vector3d forward = fk.rotation[body::kPelvis] * Eigen::Vector3d::UnitZ();
  flipped.description = forward.z() >= 0 ? "the whole figure facing away from the viewer (seen from the back)"
                                         : "the whole figure facing the viewer (seen from the front)";
  return flipped;
}

}  // namespace

InterpretResult Interpreter::interpret(const sketch::Sketch& input, const InterpretOptions& options) {
  const auto t0 = Clock::now();
  InterpretResult r;
  sketch::validateSketch(input, "sketch");
  if (input.strokes.empty()) throw InputError("the sketch has no strokes");
  // A dot (one point, or every node in one place) is no figure; any pose
  // answered for it would be made up.
  const Eigen::AlignedBox2d extent = sketch::visibleBoundingBox(input);
  if (extent.isEmpty()) throw InputError("the sketch has no visible nodes");
  if (extent.sizes().maxCoeff() < sketch::kDegenerateExtent) {
    throw InputError("the sketch is a single dot, with no figure to read; draw the head, the body and the limbs");
  }
  const int S = impl_->net->config().raster_size;
  std::vector<float> raster(size_t(S) * S);
  sketch::SimilarityTransform to_raster;
  {
    std::lock_guard<std::mutex> lock(impl_->raster_mutex);
    to_raster = impl_->rasterizer->rasterize(input, raster);
  }
  const auto t1 = Clock::now();

  // With mirror_average the network also reads the mirror image and the
  // two readings are averaged: a second opinion whose errors are not the
  // first one's (training saw every pose mirrored, so both are in its range).
  NetworkOutput out;
  {
    torch::NoGradGuard no_grad;
    torch::Tensor x = torch::from_blob(raster.data(), {1, 1, S, S}, torch::kFloat32);
    if (options.mirror_average) x = torch::cat({x, x.flip({3})}, 0);
    out = impl_->net->forward(x);
  }
  // The windows are given in cells of the S/4 part masks; a finer map's are as wide in the raster
  // (the ratio of the output tensors' sizes, as the network's confidence reads it).
  const int cells_per_option_cell = int(out.heatmap_logits.size(2) / out.mask_logits.size(2));
  const torch::Tensor joints = options.peak_window_cells > 0
                                   ? softArgmax(out.heatmap_logits, options.peak_window_cells * cells_per_option_cell)
                                   : out.joints;
  NetworkReading reading = readBatchItem(out, joints, 0);
  if (options.mirror_average) {
    const double agree = 2.0 * options.mirror_agreement_px / S;  // raster pixels -> [-1, 1]
    reading = averaged(reading, unmirrored(readBatchItem(out, joints, 1)), agree);
  }
  body::JointArray<Eigen::Vector2d> detected_raster;
  for (int j = 0; j < body::kJointCount; ++j) {
    detected_raster[j] = (reading.joints[j] + Eigen::Vector2d::Ones()) / 2 * S;
    r.detected[j] = to_raster.applyInverse(detected_raster[j]);
    r.confidence[j] = reading.confidence[j];
  }
  const body::JointArray<double>& toward_viewer = reading.toward_viewer;
  r.toward_viewer = toward_viewer;
  r.lifted = reading.lifted;
  r.shape = shapeFromVector(reading.shape.data());
  r.stroke_parts = strokeParts(input, out.mask_logits, to_raster, S);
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
  kinematics::IkOptions ik;
  ik.max_iterations = options.fit_iterations;
  ik.restarts = 0;
  ik.regularization = options.prior_weight;
  ik.translation_regularization = 1e-6;
  ik.image_tolerance = 0.2;
  kinematics::IkSolver solver(skeleton, ik);
  // 2D goals on every confidently detected joint.
  auto imageGoals = [&]() {
    std::vector<kinematics::IkGoal> goals;
    for (int j = 0; j < body::kJointCount; ++j) {
      if (r.confidence[j] >= options.min_confidence) {
        goals.push_back(kinematics::imageGoal(j, camera, detected_raster[j], r.confidence[j]));
      }
    }
    return goals;
  };
  // Keeps the pelvis at the origin: moves the translation into the camera offset.
  auto recentre = [&](body::Pose& pose) {
    camera.offset += camera.scale * Eigen::Vector2d(pose.translation.x(), -pose.translation.y());
    pose.translation.setZero();
  };
  // The answer's camera, from the fit's raster pixels into the input's.
  auto setInputCamera = [&] {
    r.scale = camera.scale / to_raster.scale;
    r.offset = to_raster.applyInverse(camera.offset);
  };
  r.pose = r.lifted;
  if (options.fit) {
    kinematics::IkProblem problem;
    problem.reference = r.lifted;
    problem.goals = imageGoals();
    if (!problem.goals.empty()) r.pose = solver.solve(r.lifted, problem).pose;
  }
  recentre(r.pose);
  // The fit guides a second reading of the heatmaps: each joint is read
  // again near where the fitted mannequin put it, so where a heatmap holds
  // two candidates (two strokes, a left/right doubt) the one the body's
  // proportions agree with wins; then the fit is solved again.
  if (options.fit && options.refine_iterations > 0) {
    const int64_t readings = out.heatmap_logits.size(0);
    for (int iteration = 0; iteration < options.refine_iterations; ++iteration) {
      // Where the fit puts each joint, in [-1, 1] over the raster; the
      // mirror image's reading (if any) looks for the mirror joint at the
      // mirrored point.
      const body::JointTransforms fk = body::forwardKinematics(skeleton, r.pose);
      torch::Tensor centres = torch::empty({readings, body::kJointCount, 2});
      auto c = centres.accessor<float, 3>();
      for (int j = 0; j < body::kJointCount; ++j) {
        const Eigen::Vector2d fitted = camera.project(fk.position[j]) / S * 2 - Eigen::Vector2d::Ones();
        c[0][j][0] = float(fitted.x());
        c[0][j][1] = float(fitted.y());
        if (readings > 1) {
          c[1][body::mirroredJoint(j)][0] = float(-fitted.x());
          c[1][body::mirroredJoint(j)][1] = float(fitted.y());
        }
      }
      const WindowedJoints near =
          softArgmaxNear(out.heatmap_logits, centres, options.refine_window_cells * cells_per_option_cell);
      const auto xy = near.joints.accessor<float, 3>();
      const auto m = near.mass.accessor<float, 2>();
      for (int j = 0; j < body::kJointCount; ++j) {
        const int k = body::mirroredJoint(j);
        const double mass = m[0][j], mirror_mass = readings > 1 ? m[1][k] : 0.0;
        if (mass + mirror_mass <= options.refine_min_mass) continue;  // nothing drawn there: keep the detection
        Eigen::Vector2d joint = mass * Eigen::Vector2d(xy[0][j][0], xy[0][j][1]);
        if (readings > 1) joint += mirror_mass * Eigen::Vector2d(-xy[1][k][0], xy[1][k][1]);  // mapped back
        detected_raster[j] = (joint / (mass + mirror_mass) + Eigen::Vector2d::Ones()) / 2 * S;
        r.detected[j] = to_raster.applyInverse(detected_raster[j]);
      }
      kinematics::IkProblem problem;
      problem.reference = r.lifted;
      problem.goals = imageGoals();
      if (!problem.goals.empty()) r.pose = solver.solve(r.pose, problem).pose;
      recentre(r.pose);
    }
  }
  // The joint lifter's second opinion on depth: it reads the fitted
  // mannequin's 2D joints (which keep the body's proportions, unlike the
  // raw detections), and each joint's depth moves the blend's share of the
  // way to its answer (3D goals of weight 1 per metre at the fitted x, y),
  // solved again with the 2D goals and within limits.
  if (options.fit && impl_->joint_lifter && options.joint_depth_blend > 0) {
    const body::JointTransforms fk = body::forwardKinematics(skeleton, r.pose);
    body::JointArray<Eigen::Vector2d> fitted_image;  // raster pixels
    for (int j = 0; j < body::kJointCount; ++j) fitted_image[j] = camera.project(fk.position[j]);
    const body::JointArray<double> depth =
        liftDepth(impl_->joint_lifter, normaliseImageJoints(fitted_image), options.mirror_average);
    kinematics::IkProblem problem;
    problem.reference = r.pose;
    problem.goals = imageGoals();
    const double blend = std::min(options.joint_depth_blend, 1.0);
    for (int j = 1; j < body::kJointCount; ++j) {
      const Eigen::Vector3d& p = fk.position[j];
      const double z = fk.position[body::kPelvis].z() + depth[j] / camera.scale;  // raster pixels -> metres
      problem.goals.push_back(kinematics::positionGoal(j, {p.x(), p.y(), (1 - blend) * p.z() + blend * z}));
    }
    r.pose = solver.solve(r.pose, problem).pose;
    recentre(r.pose);
  }
  // The other depth reading of a segment: its distal joint mirrored through
  // the image plane at its proximal joint, solved again against the 2D
  // goals with only that limb free. Empty if the limits do not allow it;
  // else the pose and its mean 2D miss in raster pixels.
  struct Mirrored {
    body::Pose pose;
    body::JointPositions joints;  // the pose's, camera frame
    double miss;
  };
  auto mirror = [&](const body::Pose& from, const LimbSegment& seg) -> std::optional<Mirrored> {
    const body::JointTransforms fk = body::forwardKinematics(skeleton, from);
    const Eigen::Vector3d p = fk.position[seg.proximal];
    const Eigen::Vector3d d = fk.position[seg.distal] - p;
    kinematics::IkProblem problem;
    problem.reference = from;
    // The proximal joint held, the distal one at its reflection (the same
    // image point), each weighing ten times a 2D goal (metres into raster
    // pixels: s_raster squared), so the 2D goals only keep the rest of the
    // limb on the drawing.
    const double weight = 10.0 * s_raster * s_raster;
    problem.goals.push_back(kinematics::positionGoal(seg.proximal, p, weight));
    problem.goals.push_back(kinematics::positionGoal(seg.distal, p + Eigen::Vector3d(d.x(), d.y(), -d.z()), weight));
    // Only the limb moves: the segment's joint and those below it (parents
    // precede children). A joint that cannot twist (a hinge: the elbow, the
    // knee) bends one way only, so its parent (the shoulder, the hip) is
    // free too, to turn the upper limb about its axis. The rest of the
    // figure stays where the fit put it.
    problem.free_translation = false;
    problem.free_joints.fill(false);
    problem.free_joints[seg.proximal] = true;
    for (int j = seg.proximal + 1; j < body::kJointCount; ++j) {
      problem.free_joints[j] = problem.free_joints[body::jointParent(j)];
    }
    const body::JointRange& range = body::jointRange(seg.proximal);
    if (range.max_twist <= range.min_twist) problem.free_joints[body::jointParent(seg.proximal)] = true;
    const size_t limb_goals = problem.goals.size();
    for (const kinematics::IkGoal& g : imageGoals()) problem.goals.push_back(g);
    const kinematics::IkResult solved = solver.solve(from, problem);
    const body::JointTransforms solved_fk = body::forwardKinematics(skeleton, solved.pose);
    if (outOfPlane(solved_fk, seg) * d.z() >= 0) return std::nullopt;
    double miss = 0;
    for (size_t g = limb_goals; g < solved.goal_errors.size(); ++g) miss += solved.goal_errors[g];
    miss /= double(std::max<size_t>(1, solved.goal_errors.size() - limb_goals));
    return Mirrored{solved.pose, solved_fk.position, miss};
  };
  // Depth signs: where the fit leaves a segment clearly out of the image
  // plane on the side the network thinks unlikely, take the other reading.
  // Upper limbs come before the lower ones (kSegments' order), as flipping
  // an upper arm carries the forearm with it.
  if (options.fit && out.depth_sign_logits.defined()) {
    for (const LimbSegment& seg : kSegments) {
      const double dz = outOfPlane(body::forwardKinematics(skeleton, r.pose), seg);
      const double p_this_way = dz > 0 ? toward_viewer[seg.distal] : 1 - toward_viewer[seg.distal];
      if (std::abs(dz) < options.min_out_of_plane || p_this_way > 1 - options.sign_confidence) continue;
      if (std::optional<Mirrored> m = mirror(r.pose, seg)) {
        r.pose = m->pose;
        recentre(r.pose);
      }
    }
  }
  // The pose refiner's correction (pose_refiner.h): it reads the answer as
  // the interpreter would return it (so the camera into input pixels), and
  // the pose is solved again to its joints, 3D goals of weight 1 per metre
  // with only a slight pull towards the answer.
  if (options.fit && options.pose_refiner && impl_->pose_refiner) {
    setInputCamera();
    const body::JointPositions target = refinedJoints(impl_->pose_refiner, r, options.mirror_average);
    kinematics::IkOptions refit = ik;
    refit.regularization = kRefinerPrior;
    kinematics::IkProblem problem;
    problem.reference = r.pose;
    for (int j = 1; j < body::kJointCount; ++j) problem.goals.push_back(kinematics::positionGoal(j, target[j]));
    r.pose = kinematics::IkSolver(skeleton, refit).solve(r.pose, problem).pose;
    recentre(r.pose);
  }
  // Alternatives: the other reading of each clearly foreshortened segment,
  // ranked by the network's probability of that reading and the 2D fit,
  // and always the whole figure turned around (the doubt a drawing leaves
  // most often: a back view read as a front view), which keeps its slot.
  if (options.max_alternatives > 0) {
    const body::JointTransforms fk = body::forwardKinematics(skeleton, r.pose);
    // How far a reading moves the mannequin off the answer's 2D joints: the
    // mean over the joints, as a share of the figure's size (the farthest
    // joint from the pelvis), both in raster pixels.
    double extent = 0;
    for (const Eigen::Vector3d& p : fk.position) {
      extent = std::max(extent, (camera.project(p) - camera.project(fk.position[body::kPelvis])).norm());
    }
    auto movedShare = [&](const body::JointPositions& moved) {
      double mean = 0;
      for (int j = 0; j < body::kJointCount; ++j) {
        mean += (camera.project(moved[j]) - camera.project(fk.position[j])).norm() / body::kJointCount;
      }
      return extent > 1e-9 ? mean / extent : 0.0;
    };
    struct Candidate {
      double p_other;
      const LimbSegment* seg;
    };
    std::vector<Candidate> candidates;
    for (const LimbSegment& seg : kSegments) {
      const double dz = outOfPlane(fk, seg);
      if (std::abs(dz) > 0.3) candidates.push_back({dz > 0 ? 1 - toward_viewer[seg.distal] : toward_viewer[seg.distal], &seg});
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.p_other > b.p_other; });
    for (const Candidate& c : candidates) {
      if (int(r.alternatives.size()) >= options.max_alternatives - 1) break;
      std::optional<Mirrored> m = mirror(r.pose, *c.seg);
      // A limb that cannot turn without leaving the drawing (a thigh whose
      // shin must follow) is no other reading of the same lines.
      if (!m || movedShare(m->joints) > options.max_alternative_move) continue;
      Alternative a;
      a.pose = m->pose;
      a.pose.translation.setZero();
      a.description = std::string(c.seg->name) + (outOfPlane(fk, *c.seg) > 0 ? " away from the viewer" : " toward the viewer");
      a.score = c.p_other * std::exp(-m->miss / 3.0);
      r.alternatives.push_back(a);
    }
    r.alternatives.push_back(facingFlip(r.pose, fk, toward_viewer));
    std::sort(r.alternatives.begin(), r.alternatives.end(), [](const Alternative& a, const Alternative& b) { return a.score > b.score; });
  }
  setInputCamera();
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
  nlohmann::json confidence = nlohmann::json::object(), detected = nlohmann::json::object(),
                 toward_viewer = nlohmann::json::object();
  for (int j = 0; j < body::kJointCount; ++j) {
    doc.image[j] = r.project(fk.position[j]);
    confidence[std::string(body::jointName(j))] = r.confidence[j];
    if (j > 0) toward_viewer[std::string(body::jointName(j))] = r.toward_viewer[j];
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
               {"toward_viewer", toward_viewer},
               {"camera", {{"scale", r.scale}, {"offset", {r.offset.x(), r.offset.y()}}}},
               {"alternatives", alternatives},
               {"timing_ms", {{"normalize", r.normalize_ms}, {"network", r.network_ms}, {"fit", r.fit_ms}, {"total", r.total_ms}}}};
  return exporter::poseToJson(doc);
}

}  // namespace mannequin::interpret
