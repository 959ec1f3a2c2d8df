# kinematics: IK with joint limits and FK handles. Eigen only (it also
# compiles to WebAssembly: scripts/build-wasm.sh lists the same sources).
add_library(mannequin_kinematics STATIC ik_goal.cpp ik_jacobian.cpp ik_solver.cpp pose_handles.cpp)
add_library(mannequin::kinematics ALIAS mannequin_kinematics)
target_link_libraries(mannequin_kinematics PUBLIC mannequin::body)
