// Writes the files the Node checks read (node_checks.cmake): for each hand-
// made test pose a GLB and a BVH, one GLB without a mesh, and expected.json
// with what a correct importer must reproduce:
//
//   {"cases": [{"name", "glb", "bvh",          file names in the same folder
//               "joints": {"<joint>": [x, y, z]},   world FK positions, metres
//               "mesh_min": [x, y, z], "mesh_max": [x, y, z]}],  posed mesh bounds
//    "glb_files": [...]}                       every GLB written, for the validator
//
// Usage: write_fixtures <output folder>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "export_test_poses.h"
#include "mannequin/core/error.h"
#include "mannequin/export/bvh.h"
#include "mannequin/export/glb.h"
#include "mannequin/export/pose_json.h"

namespace {

using nlohmann::json;
using namespace mannequin;

json vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

json writeCase(const std::filesystem::path& folder, const exporter::testing::NamedPose& c) {
  const std::string glb = c.name + ".glb", bvh = c.name + ".bvh";
  exporter::writeGlb((folder / glb).string(), c.pose, c.shape);
  exporter::writeBvh((folder / bvh).string(), c.pose, c.shape);

  const body::Skeleton skeleton = body::Skeleton::fromShape(c.shape);
  const body::JointTransforms fk = body::forwardKinematics(skeleton, c.pose);
  json joints = json::object();
  for (int j = 0; j < body::kJointCount; ++j)
    joints[std::string(body::jointName(j))] = vec3(fk.position[j]);
  const body::Mesh posed = body::posedMesh(body::buildPrimitiveBody(c.shape), skeleton, c.pose);
  return {{"name", c.name},
          {"glb", glb},
          {"bvh", bvh},
          {"joints", joints},
          {"mesh_min", vec3(posed.vertices.colwise().minCoeff().transpose())},
          {"mesh_max", vec3(posed.vertices.colwise().maxCoeff().transpose())}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_fixtures <output folder>\n";
    return 2;
  }
  try {
    const std::filesystem::path folder = argv[1];
    std::filesystem::create_directories(folder);
    json expected = {{"cases", json::array()}, {"glb_files", json::array()}};
    for (const auto& c : exporter::testing::exportTestPoses()) {
      expected["cases"].push_back(writeCase(folder, c));
      expected["glb_files"].push_back(c.name + ".glb");
    }
    exporter::GlbOptions joints_only;
    joints_only.include_mesh = false;
    const auto tpose = exporter::testing::exportTestPoses().front();
    exporter::writeGlb((folder / "joints_only.glb").string(), tpose.pose, tpose.shape, joints_only);
    expected["glb_files"].push_back("joints_only.glb");
    exporter::writeTextFile((folder / "expected.json").string(), expected.dump(2) + "\n");
    std::cout << "wrote " << expected["cases"].size() << " cases to " << folder.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "write_fixtures: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
