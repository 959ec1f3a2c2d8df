// A triangle mesh of the posed mannequin, tessellated from the 3DPHB
// primitives at a fixed resolution: every pose of every shape has the same
// vertex and triangle count and order, so per-vertex errors (MPVPE) are defined.
#pragma once

#include <vector>

#include "mannequin/body/primitives.h"

namespace mannequin::body {

struct Mesh {
  Eigen::MatrixX3d vertices;  // V x 3, metres, world (or bind pose for skinning)
  Eigen::MatrixX3d normals;   // V x 3, unit, world
  Eigen::MatrixX3i triangles; // T x 3 vertex indices, counter-clockwise seen from outside
  std::vector<int> vertex_bone;        // V: joint each vertex is rigidly bound to
  std::vector<BodyPart> vertex_part;   // V: body part of each vertex
};

struct MeshOptions {
  int segments = 20;  // around each primitive
  int rings = 12;     // along each primitive
};

// The mesh in the rest (bind) pose: vertices in world rest coordinates.
Mesh restMesh(const PrimitiveBody& body, const Skeleton& skeleton, const MeshOptions& options = {});

// The mesh posed by FK: each vertex moves rigidly with its bone.
Mesh posedMesh(const PrimitiveBody& body, const Skeleton& skeleton, const Pose& pose,
               const MeshOptions& options = {});

}  // namespace mannequin::body
