// The body module's whole API: skeleton layout, shape, pose, forward
// kinematics, joint limits, the 3D Primitive Human Body and its mesh.
// Depends on Eigen only (it also compiles to WebAssembly).
#pragma once

#include "mannequin/body/forward_kinematics.h"
#include "mannequin/body/joint_limits.h"
#include "mannequin/body/mesh.h"
#include "mannequin/body/pose.h"
#include "mannequin/body/primitives.h"
#include "mannequin/body/shape.h"
#include "mannequin/body/skeleton.h"
