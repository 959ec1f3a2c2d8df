# The study module: the store, events, metrics, plan and report on their own
# (label unit), then the HTTP API in-process and `mannequin serve
# --study-db` killed with SIGKILL mid-stream (label api).
find_package(SQLite3 REQUIRED)
mannequin_add_test(study_test
  SOURCES study_store_test.cpp study_events_test.cpp study_metrics_test.cpp study_plan_test.cpp
          study_report_test.cpp
  LIBS mannequin::study mannequin::export mannequin::eval SQLite::SQLite3)

# Through HTTP: need the server (and so libtorch) and the shipped model.
if(NOT TARGET mannequin_server)
  return()
endif()
mannequin_add_test(study_api_test SOURCES study_api_test.cpp
  LIBS mannequin::study mannequin::server mannequin::interpret mannequin::synth mannequin::sketch mannequin::export
       PkgConfig::HTTPLIB
  LABEL api)
if(TARGET mannequin)
  mannequin_add_test(study_durability_test SOURCES study_durability_test.cpp
    LIBS mannequin::study mannequin::export PkgConfig::HTTPLIB
    LABEL api)
  target_compile_definitions(study_durability_test PRIVATE MANNEQUIN_CLI="$<TARGET_FILE:mannequin>")
  add_dependencies(study_durability_test mannequin)
endif()
