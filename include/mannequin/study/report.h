// The paper's Table 1 from a study database: one row per condition, mean
// and sample standard deviation over the finished, non-practice sessions.
//
//   Canonical pose     the T-pose against each session's reference (no time)
//   Manual refine      the final pose of manual sessions; time: total
//   Sketch prediction  the sketch prediction of sketch sessions (events.h);
//                      time: sketching only
//   Sketch + refine    the final pose of sketch sessions; time: total
//                      (sketching + refining)
//
// The metrics are computed again from the stored poses and events (the
// same functions /finish uses), so a report always follows the current
// definitions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mannequin/study/session_metrics.h"
#include "mannequin/study/study_store.h"

namespace mannequin::study {

struct Summary {
  int n = 0;
  double mean = 0;
  std::optional<double> sd;  // sample standard deviation; none for n < 2
};

Summary summarize(const std::vector<double>& values);

struct ReportRow {
  std::string label;  // "Canonical pose", "Manual refine", "Sketch prediction", "Sketch + refine"
  int sessions = 0;   // sessions in the row
  Summary chamfer, joint3d;   // metres
  std::optional<Summary> time;  // seconds; none for "Canonical pose"
};

struct StudyReport {
  std::vector<ReportRow> rows;  // the four rows, in the order above
  int participants = 0;         // with a finished, non-practice session
  int finished = 0, unfinished = 0, practice = 0;  // sessions
  int sketch_without_prediction = 0;  // finished sketch sessions with no interpretation
};

StudyReport studyReport(const StudyStore& store, const MetricOptions& options = {});

// A Markdown table with a header line of counts.
std::string reportTable(const StudyReport& report);
// CSV, one line per row after the header
//   row,sessions,chamfer_mean_m,chamfer_sd_m,joint3d_mean_m,joint3d_sd_m,time_n,time_mean_s,time_sd_s
// Empty fields where a value does not exist (sd for n < 2, time of the canonical pose).
std::string reportCsv(const StudyReport& report);

}  // namespace mannequin::study
