// GLB (binary glTF 2.0) export of a posed mannequin, for Blender, three.js
// and any glTF viewer. The file passes the Khronos glTF validator.
//
// What the file holds (glTF's axes are ours: metres, +Y up, the figure
// faces +Z, its left is +X, so no axis change is needed):
//
//   nodes 0..23   one node per joint of the SMPL 24-joint layout, node index
//                 = joint index, named body::jointName(j), parented as the
//                 layout. node.rotation = pose.rotation[j] (x, y, z, w; the
//                 parent-relative rotation), node.translation = the rest
//                 offset from the parent joint; for the pelvis it is
//                 pose.translation (the pelvis world position; the floor is
//                 y = 0 for a grounded pose). So the pose lives in the node
//                 transforms and the rest T-pose is the bind pose.
//   node 24       "mannequin" (unless include_mesh is off): the 3DPHB body of
//                 body::restMesh (bind-pose vertices, world rest frame),
//                 rigidly skinned: JOINTS_0 = (vertex_bone, 0, 0, 0),
//                 WEIGHTS_0 = (1, 0, 0, 0). The skin's joints are nodes
//                 0..23 and its inverse bind matrices are translate(-rest_j),
//                 since every rest joint frame is world-aligned. Importers
//                 therefore show the mesh as body::posedMesh, and Blender
//                 makes an armature in the pose.
//   materials     PBR, wooden-mannequin look: a light wood body and, when
//                 darker_joint_spheres is on, darker joint spheres (a second
//                 mesh primitive sharing the same vertex attributes).
//
// The binary chunk is little-endian with every buffer view 4-byte aligned.
#pragma once

#include <string>

#include <Eigen/Core>

#include "mannequin/body/body.h"

namespace mannequin::exporter {

struct GlbOptions {
  bool include_mesh = true;                        // false: the joint nodes only
  body::MeshOptions mesh;                          // tessellation of the primitives
  body::PrimitiveOptions primitives;               // torso pieces, joint spheres
  bool darker_joint_spheres = true;                // joint spheres get joint_colour
  Eigen::Vector3d wood_colour{0.78, 0.60, 0.42};   // linear RGB base colour, [0, 1]
  Eigen::Vector3d joint_colour{0.60, 0.44, 0.29};  // linear RGB base colour, [0, 1]
  double roughness = 0.6;                          // PBR roughness, [0, 1]; metallic is 0

  // True when the colours and roughness are in [0, 1] and the tessellation
  // is usable; otherwise *why (if given) says which field is wrong.
  bool isValid(std::string* why = nullptr) const;
};

// The GLB file's bytes. Throws InputError if the shape or the options are
// invalid or the pose holds a zero or non-finite rotation or a non-finite
// translation.
std::string glbBytes(const body::Pose& pose, const body::BodyShape& shape,
                     const GlbOptions& options = {});

// glbBytes written to `path`; throws InputError if the file cannot be written.
void writeGlb(const std::string& path, const body::Pose& pose, const body::BodyShape& shape,
              const GlbOptions& options = {});

}  // namespace mannequin::exporter
