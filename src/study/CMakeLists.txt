# study: the user study's durable event log (SQLite, Debian's
# libsqlite3-dev), its metrics, the per-participant task plan, the Table 1
# report and the study endpoints as plain functions (the server routes to
# them). No libtorch: replay takes the interpreter as a function.
find_package(SQLite3 REQUIRED)

# The reference poses, embedded from data/study_poses/*.json like the
# presets (cmake/EmbedPoseFiles.cmake).
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_study_poses.cpp)
mannequin_embed_pose_files(${EMBEDDED} mannequin::study embeddedStudyPoseFiles ${MANNEQUIN_DATA_DIR}/study_poses)

add_library(mannequin_study STATIC
  session.cpp events.cpp study_store.cpp reference_poses.cpp task_plan.cpp session_metrics.cpp report.cpp
  replay.cpp study_api.cpp ${EMBEDDED})
add_library(mannequin::study ALIAS mannequin_study)
target_link_libraries(mannequin_study
  PUBLIC mannequin::core mannequin::body mannequin::poses nlohmann_json::nlohmann_json
  PRIVATE mannequin::eval mannequin::export mannequin::sketch SQLite::SQLite3)
