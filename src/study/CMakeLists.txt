# study: the user study's durable event log (SQLite, Debian's
# libsqlite3-dev), its metrics, the per-participant task plan, the Table 1
# report and the study endpoints as plain functions (the server routes to
# them). No libtorch: replay takes the interpreter as a function.
find_package(SQLite3 REQUIRED)

# The reference poses, embedded from data/study_poses/*.json as
# src/poses/CMakeLists.txt embeds the presets.
file(GLOB STUDY_POSE_FILES CONFIGURE_DEPENDS ${MANNEQUIN_DATA_DIR}/study_poses/*.json)
list(SORT STUDY_POSE_FILES)
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_study_poses.cpp)
set(content "// Generated from data/study_poses/*.json by src/study/CMakeLists.txt.\n")
string(APPEND content "#include <string_view>\n#include <utility>\n#include <vector>\n")
string(APPEND content "namespace mannequin::study {\n")
string(APPEND content "std::vector<std::pair<std::string_view, std::string_view>> embeddedStudyPoseFiles() {\n  return {\n")
foreach(f ${STUDY_POSE_FILES})
  file(READ ${f} text)
  get_filename_component(stem ${f} NAME)
  string(APPEND content "    {\"${stem}\", R\"MQPOSE(${text})MQPOSE\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
endforeach()
string(APPEND content "  };\n}\n}  // namespace mannequin::study\n")
file(CONFIGURE OUTPUT ${EMBEDDED} CONTENT "${content}" @ONLY)

add_library(mannequin_study STATIC
  session.cpp events.cpp study_store.cpp reference_poses.cpp task_plan.cpp session_metrics.cpp report.cpp
  replay.cpp study_api.cpp ${EMBEDDED})
add_library(mannequin::study ALIAS mannequin_study)
target_link_libraries(mannequin_study
  PUBLIC mannequin::core mannequin::body mannequin::poses nlohmann_json::nlohmann_json
  PRIVATE mannequin::eval mannequin::export mannequin::sketch SQLite::SQLite3)
