# The study module: the store, events, metrics, plan and report on their own
# (label unit), then the HTTP API in-process and `mannequin serve
# --study-db` killed with SIGKILL mid-stream (label api).
find_package(SQLite3 REQUIRED)
mannequin_add_test(study_test
  SOURCES study_store_test.cpp study_events_test.cpp study_metrics_test.cpp study_plan_test.cpp
          study_report_test.cpp
  LIBS mannequin::study mannequin::export mannequin::eval SQLite::SQLite3)
