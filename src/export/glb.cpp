#include "mannequin/export/glb.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"

namespace mannequin::exporter {
namespace {

static_assert(std::endian::native == std::endian::little,
              "GLB writing assumes a little-endian host");

using nlohmann::json;

// glTF enums.
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;
constexpr int kTriangles = 4;

bool inUnitInterval(double v) {
  return v >= 0.0 && v <= 1.0;
}

// The glTF document and its binary chunk, built together.
class GltfBuilder {
 public:
  // A buffer view over `bytes` appended to the binary chunk at a 4-byte
  // aligned offset; stride > 0 for vertex attributes.
  int addView(const void* bytes, size_t size, int target, int stride) {
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
    json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", size}};
    if (target != 0) view["target"] = target;
    if (stride > 0) view["byteStride"] = stride;
    bin_.append(static_cast<const char*>(bytes), size);
    views_.push_back(std::move(view));
    return static_cast<int>(views_.size()) - 1;
  }

  template <typename T>
  int addAccessor(const std::vector<T>& data, int components, const char* type, int component_type,
                  int target, bool vertex_attribute, json extra = json::object()) {
    const int stride = vertex_attribute ? static_cast<int>(components * sizeof(T)) : 0;
    const int view = addView(data.data(), data.size() * sizeof(T), target, stride);
    json accessor = {{"bufferView", view},
                     {"byteOffset", 0},
                     {"componentType", component_type},
                     {"count", data.size() / components},
                     {"type", type}};
    accessor.update(extra);
    accessors_.push_back(std::move(accessor));
    return static_cast<int>(accessors_.size()) - 1;
  }

  // The GLB container: 12-byte header, JSON chunk (space padded), BIN chunk
  // (zero padded), each chunk a multiple of 4 bytes long.
  std::string glb(json document) {
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
    if (!bin_.empty()) {
      document["buffers"] = json::array({{{"byteLength", bin_.size()}}});
      document["bufferViews"] = views_;
      document["accessors"] = accessors_;
    }
    std::string text = document.dump();
    while (text.size() % 4 != 0) text.push_back(' ');

    std::string out;
    auto put32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    const size_t total = 12 + 8 + text.size() + (bin_.empty() ? 0 : 8 + bin_.size());
    if (total > std::numeric_limits<uint32_t>::max())
      throw InputError("GLB would exceed 4 GiB; lower the mesh resolution");
    put32(0x46546C67);  // "glTF"
    put32(2);
    put32(static_cast<uint32_t>(total));
    put32(static_cast<uint32_t>(text.size()));
    put32(0x4E4F534A);  // "JSON"
    out += text;
    if (!bin_.empty()) {
      put32(static_cast<uint32_t>(bin_.size()));
      put32(0x004E4942);  // "BIN\0"
      out += bin_;
    }
    return out;
  }

 private:
  std::string bin_;
  json views_ = json::array(), accessors_ = json::array();
};

json jointNodes(const body::Pose& pose, const body::Skeleton& skeleton) {
  json nodes = json::array();
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Quaterniond q = pose.rotation[j].normalized();
    const Eigen::Vector3d t = j == body::kPelvis
                                  ? Eigen::Vector3d(skeleton.rest[j] + pose.translation)
                                  : skeleton.offset[j];
    nodes.push_back({{"name", std::string(body::jointName(j))},
                     {"rotation", {q.x(), q.y(), q.z(), q.w()}},
                     {"translation", {t.x(), t.y(), t.z()}}});
  }
  for (int j = 1; j < body::kJointCount; ++j) nodes[body::jointParent(j)]["children"].push_back(j);
  return nodes;
}

json pbrMaterial(const std::string& name, const Eigen::Vector3d& colour, double roughness) {
  return {{"name", name},
          {"pbrMetallicRoughness",
           {{"baseColorFactor", {colour.x(), colour.y(), colour.z(), 1.0}},
            {"metallicFactor", 0.0},
            {"roughnessFactor", roughness}}}};
}

// For each mesh vertex, whether it belongs to a joint sphere; empty if the
// mesh is not the concatenation of its primitives' meshes (then the body
// gets one material).
std::vector<bool> jointSphereVertices(const body::PrimitiveBody& primitives,
                                      const body::Skeleton& skeleton,
                                      const body::MeshOptions& options, Eigen::Index vertex_count) {
  std::vector<bool> sphere;
  sphere.reserve(vertex_count);
  for (const body::Primitive& p : primitives.primitives) {
    const Eigen::Index n = body::restMesh({{p}}, skeleton, options).vertices.rows();
    sphere.insert(sphere.end(), n, p.joint >= 0);
  }
  if (static_cast<Eigen::Index>(sphere.size()) != vertex_count) sphere.clear();
  return sphere;
}

// Appends the skinned mannequin mesh (node "mannequin", mesh 0, skin 0).
void addMannequinMesh(const body::BodyShape& shape, const body::Skeleton& skeleton,
                      const GlbOptions& options, GltfBuilder& builder, json& document) {
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(shape, options.primitives);
  const body::Mesh mesh = body::restMesh(primitives, skeleton, options.mesh);
  const Eigen::Index V = mesh.vertices.rows();
  MANNEQUIN_CHECK(V > 0 && static_cast<Eigen::Index>(mesh.vertex_bone.size()) == V);

  std::vector<float> positions(3 * V), normals(3 * V), weights(4 * V, 0.0f);
  std::vector<uint8_t> joints(4 * V, 0);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (Eigen::Index i = 0; i < V; ++i) {
    const Eigen::Vector3f p = mesh.vertices.row(i).transpose().cast<float>();
    const Eigen::Vector3f n = mesh.normals.row(i).transpose().normalized().cast<float>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    for (int k = 0; k < 3; ++k) {
      positions[3 * i + k] = p[k];
      normals[3 * i + k] = n[k];
    }
    MANNEQUIN_CHECK(mesh.vertex_bone[i] >= 0 && mesh.vertex_bone[i] < body::kJointCount);
    joints[4 * i] = static_cast<uint8_t>(mesh.vertex_bone[i]);
    weights[4 * i] = 1.0f;
  }
  const json bounds = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
  json attributes = {
      {"POSITION", builder.addAccessor(positions, 3, "VEC3", kFloat, kArrayBuffer, true, bounds)},
      {"NORMAL", builder.addAccessor(normals, 3, "VEC3", kFloat, kArrayBuffer, true)},
      {"JOINTS_0", builder.addAccessor(joints, 4, "VEC4", kUnsignedByte, kArrayBuffer, true)},
      {"WEIGHTS_0", builder.addAccessor(weights, 4, "VEC4", kFloat, kArrayBuffer, true)}};

  // Triangles split into body and joint spheres (material 0 and 1).
  std::vector<bool> sphere;
  if (options.darker_joint_spheres && options.primitives.joint_spheres)
    sphere = jointSphereVertices(primitives, skeleton, options.mesh, V);
  std::vector<uint32_t> triangles[2];
  for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
    const int group = !sphere.empty() && sphere[mesh.triangles(t, 0)] ? 1 : 0;
    for (int k = 0; k < 3; ++k) triangles[group].push_back(mesh.triangles(t, k));
  }
  json mesh_primitives = json::array();
  for (int group = 0; group < 2; ++group) {
    if (triangles[group].empty()) continue;
    int indices;
    if (V < 65535) {  // 65535 is the primitive-restart value, not a usable index
      const std::vector<uint16_t> narrow(triangles[group].begin(), triangles[group].end());
      indices =
          builder.addAccessor(narrow, 1, "SCALAR", kUnsignedShort, kElementArrayBuffer, false);
    } else {
      indices = builder.addAccessor(triangles[group], 1, "SCALAR", kUnsignedInt,
                                    kElementArrayBuffer, false);
    }
    mesh_primitives.push_back({{"attributes", attributes},
                               {"indices", indices},
                               {"material", group},
                               {"mode", kTriangles}});
  }

  // Column-major 4x4 inverse bind matrices: translate(-rest_j).
  std::vector<float> inverse_bind;
  for (int j = 0; j < body::kJointCount; ++j) {
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    m.block<3, 1>(0, 3) = -skeleton.rest[j].cast<float>();
    inverse_bind.insert(inverse_bind.end(), m.data(), m.data() + 16);
  }
  const int ibm = builder.addAccessor(inverse_bind, 16, "MAT4", kFloat, 0, false);

  json skin_joints = json::array();
  for (int j = 0; j < body::kJointCount; ++j) skin_joints.push_back(j);
  document["skins"] = json::array({{{"name", "smpl24"},
                                    {"inverseBindMatrices", ibm},
                                    {"joints", skin_joints},
                                    {"skeleton", 0}}});
  document["meshes"] = json::array({{{"name", "mannequin"}, {"primitives", mesh_primitives}}});
  document["materials"] =
      json::array({pbrMaterial("wood", options.wood_colour, options.roughness),
                   pbrMaterial("wood_joints", options.joint_colour, options.roughness)});
  // A skinned mesh node must be a scene root without a transform of its own.
  document["nodes"].push_back({{"name", "mannequin"}, {"mesh", 0}, {"skin", 0}});
  document["scenes"][0]["nodes"].push_back(static_cast<int>(document["nodes"].size()) - 1);
}

}  // namespace

bool GlbOptions::isValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  for (int k = 0; k < 3; ++k) {
    if (!inUnitInterval(wood_colour[k]))
      return fail("glb wood_colour components must be in [0, 1]");
    if (!inUnitInterval(joint_colour[k]))
      return fail("glb joint_colour components must be in [0, 1]");
  }
  if (!inUnitInterval(roughness)) return fail("glb roughness must be in [0, 1]");
  if (mesh.segments < 3 || mesh.rings < 2)
    return fail("glb mesh needs segments >= 3 and rings >= 2");
  return true;
}

std::string glbBytes(const body::Pose& pose, const body::BodyShape& shape,
                     const GlbOptions& options) {
  std::string why;
  if (!shape.isValid(&why)) throw InputError(why);
  if (!options.isValid(&why)) throw InputError(why);
  checkPoseIsUsable(pose);
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);

  json document = {{"asset",
                    {{"version", "2.0"},
                     {"generator", "mannequin"},
                     {"extras", {{"skeleton", "smpl24"}, {"units", "metres"}}}}},
                   {"scene", 0},
                   {"scenes", json::array({{{"name", "mannequin"}, {"nodes", json::array({0})}}})},
                   {"nodes", jointNodes(pose, skeleton)}};
  GltfBuilder builder;
  if (options.include_mesh) addMannequinMesh(shape, skeleton, options, builder, document);
  return builder.glb(std::move(document));
}

void writeGlb(const std::string& path, const body::Pose& pose, const body::BodyShape& shape,
              const GlbOptions& options) {
  writeTextFile(path, glbBytes(pose, shape, options));
}

}  // namespace mannequin::exporter
