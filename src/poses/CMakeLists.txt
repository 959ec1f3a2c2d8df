# poses: the authored key-pose library, embedded from data/poses/*.json.
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_poses.cpp)
mannequin_embed_pose_files(${EMBEDDED} mannequin::poses embeddedPoseFiles ${MANNEQUIN_DATA_DIR}/poses)

add_library(mannequin_poses STATIC pose_library.cpp ${EMBEDDED})
add_library(mannequin::poses ALIAS mannequin_poses)
target_link_libraries(mannequin_poses PUBLIC mannequin::body nlohmann_json::nlohmann_json)
