// The GLB exporter, checked by parsing its own output: the container, the
// joint nodes against the pose, the mesh against body::restMesh, and the
// skinning (what a viewer shows) against body::posedMesh. The Khronos
// validator runs on the same files in node_checks.cmake.
#include "mannequin/export/glb.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "export_test_poses.h"
#include "mannequin/core/error.h"

namespace mannequin::exporter {
namespace {

using nlohmann::json;
using testing::exportTestPoses;

struct ParsedGlb {
  uint32_t version = 0, length = 0;
  std::string json_chunk;
  json document;
  std::string bin;
};

uint32_t read32(const std::string& bytes, size_t at) {
  if (at + 4 > bytes.size()) throw std::runtime_error("GLB truncated");
  uint32_t v;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

ParsedGlb parseGlb(const std::string& bytes) {
  ParsedGlb glb;
  if (read32(bytes, 0) != 0x46546C67) throw std::runtime_error("no glTF magic");
  glb.version = read32(bytes, 4);
  glb.length = read32(bytes, 8);
  const uint32_t json_length = read32(bytes, 12);
  if (read32(bytes, 16) != 0x4E4F534A) throw std::runtime_error("first chunk is not JSON");
  glb.json_chunk = bytes.substr(20, json_length);
  glb.document = json::parse(glb.json_chunk);
  const size_t bin_at = 20 + json_length;
  if (bin_at < bytes.size()) {
    const uint32_t bin_length = read32(bytes, bin_at);
    if (read32(bytes, bin_at + 4) != 0x004E4942) throw std::runtime_error("second chunk not BIN");
    glb.bin = bytes.substr(bin_at + 8, bin_length);
  }
  return glb;
}

int componentSize(int component_type) {
  switch (component_type) {
    case 5121:
      return 1;
    case 5123:
      return 2;
    case 5125:
    case 5126:
      return 4;
    default:
      throw std::runtime_error("unexpected componentType");
  }
}

int componentCount(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT4") return 16;
  throw std::runtime_error("unexpected accessor type " + type);
}

// The accessor's elements, flattened, converted to double.
std::vector<double> readAccessor(const ParsedGlb& glb, int index) {
  const json& accessor = glb.document["accessors"][index];
  const json& view = glb.document["bufferViews"][accessor["bufferView"].get<int>()];
  const int type = accessor["componentType"], size = componentSize(type);
  const int components = componentCount(accessor["type"]);
  const size_t count = accessor["count"];
  const size_t stride = view.value("byteStride", size * components);
  const size_t base = view.value("byteOffset", size_t{0}) + accessor.value("byteOffset", size_t{0});
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    for (int k = 0; k < components; ++k) {
      const size_t at = base + i * stride + k * size;
      if (at + size > glb.bin.size()) throw std::runtime_error("accessor outside the BIN chunk");
      const char* p = glb.bin.data() + at;
      if (type == 5121) out.push_back(static_cast<uint8_t>(*p));
      if (type == 5123) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        out.push_back(v);
      }
      if (type == 5125) {
        uint32_t v;
        std::memcpy(&v, p, 4);
        out.push_back(v);
      }
      if (type == 5126) {
        float v;
        std::memcpy(&v, p, 4);
        out.push_back(v);
      }
    }
  }
  return out;
}

Eigen::Vector3d vec3(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// World matrices of the 24 joint nodes, from their TRS and the hierarchy.
body::JointArray<Eigen::Matrix4d> nodeWorldMatrices(const json& nodes) {
  body::JointArray<Eigen::Matrix4d> world;
  body::JointArray<int> parent;
  parent.fill(-1);
  for (int n = 0; n < body::kJointCount; ++n)
    for (int child : nodes[n].value("children", json::array())) parent[child] = n;
  for (int n = 0; n < body::kJointCount; ++n) {  // parents precede children
    const json& r = nodes[n]["rotation"];
    Eigen::Affine3d local = Eigen::Translation3d(vec3(nodes[n]["translation"])) *
                            Eigen::Quaterniond(r[3].get<double>(), r[0].get<double>(),
                                               r[1].get<double>(), r[2].get<double>());
    world[n] = parent[n] < 0 ? local.matrix() : Eigen::Matrix4d(world[parent[n]] * local.matrix());
  }
  return world;
}

TEST(Glb, ContainerHeaderChunksAndAlignment) {
  const auto cases = exportTestPoses();
  const std::string bytes = glbBytes(cases[1].pose, cases[1].shape);
  const ParsedGlb glb = parseGlb(bytes);
  EXPECT_EQ(glb.version, 2u);
  EXPECT_EQ(glb.length, bytes.size());
  EXPECT_EQ(bytes.size() % 4, 0u);
  EXPECT_EQ(glb.json_chunk.size() % 4, 0u);
  EXPECT_EQ(glb.bin.size() % 4, 0u);
  EXPECT_EQ(20 + glb.json_chunk.size() + 8 + glb.bin.size(), bytes.size());
  EXPECT_EQ(glb.document["asset"]["version"], "2.0");
  ASSERT_EQ(glb.document["buffers"].size(), 1u);
  EXPECT_EQ(glb.document["buffers"][0]["byteLength"].get<size_t>(), glb.bin.size());
  EXPECT_FALSE(glb.document["buffers"][0].contains("uri"));  // the GLB's own BIN chunk

  for (const json& view : glb.document["bufferViews"]) {
    EXPECT_EQ(view["byteOffset"].get<size_t>() % 4, 0u);
    EXPECT_LE(view["byteOffset"].get<size_t>() + view["byteLength"].get<size_t>(), glb.bin.size());
    if (view.contains("byteStride")) {
      EXPECT_EQ(view["byteStride"].get<int>() % 4, 0);
      EXPECT_EQ(view["target"], 34962);  // only vertex attributes are strided
    }
  }
  for (const json& accessor : glb.document["accessors"])
    EXPECT_EQ(accessor["byteOffset"].get<int>() % componentSize(accessor["componentType"]), 0);
}

TEST(Glb, JointNodesCarryThePoseAndTheRestOffsets) {
  for (const auto& c : exportTestPoses()) {
    SCOPED_TRACE(c.name);
    const ParsedGlb glb = parseGlb(glbBytes(c.pose, c.shape));
    const json& nodes = glb.document["nodes"];
    ASSERT_EQ(nodes.size(), body::kJointCount + 1u);
    const body::Skeleton skeleton = body::Skeleton::fromShape(c.shape);
    for (int j = 0; j < body::kJointCount; ++j) {
      SCOPED_TRACE(body::jointName(j));
      EXPECT_EQ(nodes[j]["name"], std::string(body::jointName(j)));
      const Eigen::Quaterniond q = c.pose.rotation[j].normalized();
      const json& r = nodes[j]["rotation"];
      EXPECT_NEAR(r[0].get<double>(), q.x(), 1e-6);
      EXPECT_NEAR(r[1].get<double>(), q.y(), 1e-6);
      EXPECT_NEAR(r[2].get<double>(), q.z(), 1e-6);
      EXPECT_NEAR(r[3].get<double>(), q.w(), 1e-6);
      const Eigen::Vector3d expected = j == body::kPelvis ? c.pose.translation : skeleton.offset[j];
      EXPECT_LT((vec3(nodes[j]["translation"]) - expected).norm(), 1e-9);
      for (int child : nodes[j].value("children", json::array()))
        EXPECT_EQ(body::jointParent(child), j);
    }
    // Every non-root joint appears as exactly one node's child; the scene
    // roots are the pelvis and the skinned mesh.
    int children = 0;
    for (const json& node : nodes) children += node.value("children", json::array()).size();
    EXPECT_EQ(children, body::kJointCount - 1);
    EXPECT_EQ(glb.document["scenes"][0]["nodes"], json::array({0, 24}));

    // The node hierarchy reproduces FK: the pelvis is the world position.
    const auto world = nodeWorldMatrices(nodes);
    const body::JointTransforms fk = body::forwardKinematics(skeleton, c.pose);
    for (int j = 0; j < body::kJointCount; ++j)
      EXPECT_LT((world[j].block<3, 1>(0, 3) - fk.position[j]).norm(), 1e-9);
  }
}

TEST(Glb, MeshAttributesAreTheRestMesh) {
  const auto c = exportTestPoses()[2];
  const ParsedGlb glb = parseGlb(glbBytes(c.pose, c.shape));
  const body::Skeleton skeleton = body::Skeleton::fromShape(c.shape);
  const body::Mesh rest = body::restMesh(body::buildPrimitiveBody(c.shape), skeleton);
  const Eigen::Index V = rest.vertices.rows();

  const json& primitive = glb.document["meshes"][0]["primitives"][0];
  const json& attributes = primitive["attributes"];
  for (const char* name : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"})
    EXPECT_EQ(glb.document["accessors"][attributes[name].get<int>()]["count"].get<Eigen::Index>(),
              V)
        << name;

  const json& position_accessor = glb.document["accessors"][attributes["POSITION"].get<int>()];
  const std::vector<double> positions = readAccessor(glb, attributes["POSITION"]);
  const std::vector<double> normals = readAccessor(glb, attributes["NORMAL"]);
  const std::vector<double> joints = readAccessor(glb, attributes["JOINTS_0"]);
  const std::vector<double> weights = readAccessor(glb, attributes["WEIGHTS_0"]);
  EXPECT_EQ(glb.document["accessors"][attributes["JOINTS_0"].get<int>()]["componentType"], 5121);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (Eigen::Index i = 0; i < V; ++i) {
    const Eigen::Vector3d p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    const Eigen::Vector3d n(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
    EXPECT_LT((p - rest.vertices.row(i).transpose()).norm(), 1e-6) << "vertex " << i;
    EXPECT_NEAR(n.norm(), 1.0, 1e-6) << "vertex " << i;
    EXPECT_GT(n.dot(rest.normals.row(i).transpose()), 1 - 1e-6) << "vertex " << i;
    EXPECT_EQ(joints[4 * i], rest.vertex_bone[i]);
    EXPECT_EQ(joints[4 * i + 1] + joints[4 * i + 2] + joints[4 * i + 3], 0);
    EXPECT_EQ(weights[4 * i], 1.0);
    EXPECT_EQ(weights[4 * i + 1] + weights[4 * i + 2] + weights[4 * i + 3], 0.0);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_EQ(vec3(position_accessor["min"]), lo);  // exact: the validator compares floats
  EXPECT_EQ(vec3(position_accessor["max"]), hi);

  // Every triangle, split over the primitives, with the same vertex indices.
  std::vector<double> indices;
  for (const json& p : glb.document["meshes"][0]["primitives"]) {
    EXPECT_EQ(p["attributes"], attributes);  // shared vertex attributes
    const auto part = readAccessor(glb, p["indices"]);
    indices.insert(indices.end(), part.begin(), part.end());
  }
  ASSERT_EQ(indices.size(), 3u * rest.triangles.rows());
  std::multiset<std::array<int, 3>> expected, actual;
  for (Eigen::Index t = 0; t < rest.triangles.rows(); ++t) {
    expected.insert({rest.triangles(t, 0), rest.triangles(t, 1), rest.triangles(t, 2)});
    actual.insert({int(indices[3 * t]), int(indices[3 * t + 1]), int(indices[3 * t + 2])});
  }
  EXPECT_EQ(actual, expected);
}

// What three.js and Blender show: vertices skinned by the joint nodes'
// world matrices times the inverse bind matrices.
TEST(Glb, SkinnedMeshIsThePosedMesh) {
  for (const auto& c : exportTestPoses()) {
    SCOPED_TRACE(c.name);
    const ParsedGlb glb = parseGlb(glbBytes(c.pose, c.shape));
    const json& skin = glb.document["skins"][0];
    ASSERT_EQ(skin["joints"].size(), size_t(body::kJointCount));
    for (int j = 0; j < body::kJointCount; ++j) ASSERT_EQ(skin["joints"][j], j);
    const auto world = nodeWorldMatrices(glb.document["nodes"]);
    const std::vector<double> ibm = readAccessor(glb, skin["inverseBindMatrices"]);
    body::JointArray<Eigen::Matrix4d> joint_matrix;
    for (int j = 0; j < body::kJointCount; ++j)
      joint_matrix[j] = world[j] * Eigen::Map<const Eigen::Matrix4d>(&ibm[16 * j]);

    const json& attributes = glb.document["meshes"][0]["primitives"][0]["attributes"];
    const std::vector<double> positions = readAccessor(glb, attributes["POSITION"]);
    const std::vector<double> joints = readAccessor(glb, attributes["JOINTS_0"]);
    const body::Mesh posed = body::posedMesh(body::buildPrimitiveBody(c.shape),
                                             body::Skeleton::fromShape(c.shape), c.pose);
    ASSERT_EQ(positions.size(), 3u * posed.vertices.rows());
    double worst = 0;
    for (Eigen::Index i = 0; i < posed.vertices.rows(); ++i) {
      const Eigen::Vector4d rest(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1);
      const Eigen::Vector4d skinned = joint_matrix[int(joints[4 * i])] * rest;
      worst = std::max(worst, (skinned.head<3>() - posed.vertices.row(i).transpose()).norm());
    }
    EXPECT_LT(worst, 1e-5);  // metres; float storage of the rest vertices
  }
}

TEST(Glb, WoodMaterialsAndDarkerJointSpheres) {
  const auto c = exportTestPoses()[0];
  const ParsedGlb glb = parseGlb(glbBytes(c.pose, c.shape));
  const json& materials = glb.document["materials"];
  ASSERT_EQ(materials.size(), 2u);
  const json& wood = materials[0]["pbrMetallicRoughness"];
  EXPECT_NEAR(wood["baseColorFactor"][0].get<double>(), 0.78, 1e-9);
  EXPECT_NEAR(wood["baseColorFactor"][1].get<double>(), 0.60, 1e-9);
  EXPECT_NEAR(wood["baseColorFactor"][2].get<double>(), 0.42, 1e-9);
  EXPECT_EQ(wood["metallicFactor"], 0.0);
  EXPECT_NEAR(wood["roughnessFactor"].get<double>(), 0.6, 1e-9);
  const json& joint = materials[1]["pbrMetallicRoughness"];
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(joint["baseColorFactor"][k].get<double>(), wood["baseColorFactor"][k].get<double>());

  const json& primitives = glb.document["meshes"][0]["primitives"];
  ASSERT_EQ(primitives.size(), 2u);
  EXPECT_EQ(primitives[0]["material"], 0);
  EXPECT_EQ(primitives[1]["material"], 1);
  // The joint-sphere primitive holds exactly the joint spheres' triangles.
  body::PrimitiveBody spheres;
  for (const body::Primitive& p : body::buildPrimitiveBody(c.shape).primitives)
    if (p.joint >= 0) spheres.primitives.push_back(p);
  const auto sphere_mesh = body::restMesh(spheres, body::Skeleton::fromShape(c.shape));
  EXPECT_EQ(
      glb.document["accessors"][primitives[1]["indices"].get<int>()]["count"].get<Eigen::Index>(),
      3 * sphere_mesh.triangles.rows());

  GlbOptions one_material;
  one_material.darker_joint_spheres = false;
  const ParsedGlb plain = parseGlb(glbBytes(c.pose, c.shape, one_material));
  EXPECT_EQ(plain.document["meshes"][0]["primitives"].size(), 1u);
}

TEST(Glb, JointNodesOnlyWithoutMesh) {
  const auto c = exportTestPoses()[1];
  GlbOptions options;
  options.include_mesh = false;
  const std::string bytes = glbBytes(c.pose, c.shape, options);
  const ParsedGlb glb = parseGlb(bytes);
  EXPECT_EQ(glb.length, bytes.size());
  EXPECT_TRUE(glb.bin.empty());
  EXPECT_EQ(glb.document["nodes"].size(), size_t(body::kJointCount));
  EXPECT_FALSE(glb.document.contains("buffers"));
  EXPECT_FALSE(glb.document.contains("meshes"));
}

TEST(Glb, BadInputThrowsInputError) {
  const auto c = exportTestPoses()[1];
  try {
    writeGlb("/nonexistent-folder/pose.glb", c.pose, c.shape);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/pose.glb"), std::string::npos);
  }
  body::BodyShape bad_shape;
  bad_shape.stature = 3.0;
  EXPECT_THROW(glbBytes(c.pose, bad_shape), InputError);
  body::Pose bad_pose = c.pose;
  bad_pose.rotation[body::kLeftKnee] = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_THROW(glbBytes(bad_pose, c.shape), InputError);
  bad_pose = c.pose;
  bad_pose.translation.x() = std::nan("");
  EXPECT_THROW(glbBytes(bad_pose, c.shape), InputError);
  GlbOptions bad_options;
  bad_options.roughness = 1.5;
  std::string why;
  EXPECT_FALSE(bad_options.isValid(&why));
  EXPECT_NE(why.find("roughness"), std::string::npos);
  EXPECT_THROW(glbBytes(c.pose, c.shape, bad_options), InputError);
}

}  // namespace
}  // namespace mannequin::exporter
