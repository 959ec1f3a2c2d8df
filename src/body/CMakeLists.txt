# body: skeleton, shape, pose, FK, joint limits, 3DPHB primitives, mesh. Eigen only.
add_library(mannequin_body STATIC
  skeleton.cpp shape.cpp pose.cpp forward_kinematics.cpp joint_limits.cpp primitives.cpp mesh.cpp)
add_library(mannequin::body ALIAS mannequin_body)
target_link_libraries(mannequin_body PUBLIC mannequin::core Eigen3::Eigen)
