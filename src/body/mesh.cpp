#include "mannequin/body/mesh.h"

#include <cmath>
#include <numbers>

namespace mannequin::body {
namespace {

struct MeshBuilder {
  std::vector<Eigen::Vector3d> v, n;
  std::vector<Eigen::Vector3i> f;
  std::vector<int> bone;
  std::vector<BodyPart> part;

  int add(const Eigen::Vector3d& p, const Eigen::Vector3d& normal, const Primitive& prim) {
    v.push_back(prim.local * p);
    n.push_back((prim.local.linear() * normal).normalized());
    bone.push_back(prim.bone);
    part.push_back(prim.part);
    return static_cast<int>(v.size()) - 1;
  }
};

// Vertices in the bone's rest-aligned frame (origin at the bone's joint).
void tessellate(const Primitive& p, const MeshOptions& o, MeshBuilder& m) {
  const int S = o.segments, R = o.rings;
  const double two_pi = 2 * std::numbers::pi;
  if (p.kind == PrimitiveKind::kTaperedCylinder) {
    const double rx = p.radii.x(), rz = p.radii.z(), t = p.taper, L = p.length;
    const int base = static_cast<int>(m.v.size());
    for (int i = 0; i <= R; ++i) {
      const double v = double(i) / R, s = 1 + (t - 1) * v;
      for (int j = 0; j < S; ++j) {
        const double phi = two_pi * j / S, c = std::cos(phi), sn = std::sin(phi);
        const Eigen::Vector3d dv(rx * (t - 1) * c, L, rz * (t - 1) * sn);
        const Eigen::Vector3d dphi(-rx * s * sn, 0, rz * s * c);
        m.add({rx * s * c, L * v, rz * s * sn}, dv.cross(dphi), p);
      }
    }
    for (int i = 0; i < R; ++i) {
      for (int j = 0; j < S; ++j) {
        const int a = base + i * S + j, b = base + (i + 1) * S + j;
        const int c = base + (i + 1) * S + (j + 1) % S, d = base + i * S + (j + 1) % S;
        m.f.push_back({a, b, c});
        m.f.push_back({a, c, d});
      }
    }
    for (int cap = 0; cap < 2; ++cap) {
      const double y = cap == 0 ? 0.0 : L, s = cap == 0 ? 1.0 : t;
      const Eigen::Vector3d normal(0, cap == 0 ? -1 : 1, 0);
      const int centre = m.add({0, y, 0}, normal, p);
      for (int j = 0; j < S; ++j) {
        const double phi = two_pi * j / S;
        m.add({rx * s * std::cos(phi), y, rz * s * std::sin(phi)}, normal, p);
      }
      for (int j = 0; j < S; ++j) {
        const int a = centre + 1 + j, b = centre + 1 + (j + 1) % S;
        m.f.push_back(cap == 0 ? Eigen::Vector3i(centre, a, b) : Eigen::Vector3i(centre, b, a));
      }
    }
    return;
  }
  const Eigen::Vector3d r =
      p.kind == PrimitiveKind::kSphere ? Eigen::Vector3d::Constant(p.radii.x()) : p.radii;
  auto point = [&](double theta, double phi) {
    return Eigen::Vector3d(r.x() * std::sin(theta) * std::cos(phi), r.y() * std::cos(theta),
                           r.z() * std::sin(theta) * std::sin(phi));
  };
  auto normal = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x.cwiseQuotient(r.cwiseProduct(r)); };
  const int top = m.add({0, r.y(), 0}, {0, 1, 0}, p);
  for (int i = 1; i < R; ++i) {
    for (int j = 0; j < S; ++j) {
      const Eigen::Vector3d x = point(std::numbers::pi * i / R, two_pi * j / S);
      m.add(x, normal(x), p);
    }
  }
  const int bottom = m.add({0, -r.y(), 0}, {0, -1, 0}, p);
  auto ring = [&](int i, int j) { return top + 1 + (i - 1) * S + (j % S); };
  for (int j = 0; j < S; ++j) {
    m.f.push_back({top, ring(1, j + 1), ring(1, j)});
    m.f.push_back({bottom, ring(R - 1, j), ring(R - 1, j + 1)});
  }
  for (int i = 1; i < R - 1; ++i) {
    for (int j = 0; j < S; ++j) {
      const int a = ring(i, j), b = ring(i, j + 1), c = ring(i + 1, j + 1), d = ring(i + 1, j);
      m.f.push_back({a, b, c});
      m.f.push_back({a, c, d});
    }
  }
}

Mesh finish(MeshBuilder& m, const JointTransforms& transforms) {
  Mesh mesh;
  const int V = static_cast<int>(m.v.size()), T = static_cast<int>(m.f.size());
  mesh.vertices.resize(V, 3);
  mesh.normals.resize(V, 3);
  mesh.triangles.resize(T, 3);
  for (int i = 0; i < V; ++i) {
    mesh.vertices.row(i) = transforms.toWorld(m.bone[i], m.v[i]).transpose();
    mesh.normals.row(i) = (transforms.rotation[m.bone[i]] * m.n[i]).transpose();
  }
  for (int i = 0; i < T; ++i) mesh.triangles.row(i) = m.f[i].transpose();
  mesh.vertex_bone = std::move(m.bone);
  mesh.vertex_part = std::move(m.part);
  return mesh;
}

}  // namespace

Mesh posedMesh(const PrimitiveBody& body, const Skeleton& skeleton, const Pose& pose,
               const MeshOptions& options) {
  MeshBuilder m;
  for (const Primitive& p : body.primitives) tessellate(p, options, m);
  return finish(m, forwardKinematics(skeleton, pose));
}

Mesh restMesh(const PrimitiveBody& body, const Skeleton& skeleton, const MeshOptions& options) {
  return posedMesh(body, skeleton, Pose(), options);
}

}  // namespace mannequin::body
