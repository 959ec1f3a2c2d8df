#include "mannequin/study/report.h"

#include <cmath>
#include <cstdio>
#include <set>

namespace mannequin::study {

namespace {

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), pattern, value);
  return text;
}

// "0.01234 ± 0.00210" (or without the sd when there is none).
std::string meanSd(const Summary& s, const char* pattern) {
  if (s.n == 0) return "-";
  std::string out = format(pattern, s.mean);
  if (s.sd) out += " ± " + format(pattern, *s.sd);
  return out;
}

std::string csvNumber(double value) { return format("%.6f", value); }
std::string csvSd(const Summary& s) { return s.sd ? csvNumber(*s.sd) : ""; }

}  // namespace

Summary summarize(const std::vector<double>& values) {
  Summary s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0) return s;
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n >= 2) {
    double squares = 0;
    for (double v : values) squares += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(squares / (s.n - 1));
  }
  return s;
}

StudyReport studyReport(const StudyStore& store, const MetricOptions& options) {
  StudyReport report;
  struct Column {
    std::vector<double> chamfer, joint3d, time;
  } canonical, manual, prediction, sketch;
  std::set<std::string> participants;
  for (const Session& s : store.sessions()) {
    if (s.practice) {
      ++report.practice;
      continue;
    }
    if (!s.finished || !s.final_pose) {
      ++report.unfinished;
      continue;
    }
    ++report.finished;
    participants.insert(s.participant);
    const SessionMetrics m = sessionMetrics(s, store.events(s.id), *s.final_pose, options);
    const auto add = [](Column& c, const PoseScore& score, std::optional<double> time) {
      c.chamfer.push_back(score.chamfer);
      c.joint3d.push_back(score.joint3d);
      if (time) c.time.push_back(*time);
    };
    add(canonical, m.canonical, std::nullopt);
    if (s.mode == Mode::kManual) {
      add(manual, m.final, m.time.total_s);
    } else {
      add(sketch, m.final, m.time.total_s);
      if (m.prediction) {
        add(prediction, *m.prediction, m.time.sketching_s);
      } else {
        ++report.sketch_without_prediction;
      }
    }
  }
  report.participants = static_cast<int>(participants.size());
  const auto row = [](const char* label, const Column& c, bool timed) {
    ReportRow r;
    r.label = label;
    r.sessions = static_cast<int>(c.joint3d.size());
    r.chamfer = summarize(c.chamfer);
    r.joint3d = summarize(c.joint3d);
    if (timed) r.time = summarize(c.time);
    return r;
  };
  report.rows = {row("Canonical pose", canonical, false), row("Manual refine", manual, true),
                 row("Sketch prediction", prediction, true), row("Sketch + refine", sketch, true)};
  return report;
}

std::string reportTable(const StudyReport& report) {
  const auto count = [](int n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  std::string out = "study: " + count(report.participants, "participant") + ", " +
                    count(report.finished, "finished session");
  if (report.unfinished) out += ", " + std::to_string(report.unfinished) + " unfinished (left out)";
  if (report.practice) out += ", " + std::to_string(report.practice) + " practice (left out)";
  out += "\n\n";
  out += "| | sessions | Chamfer (m) | Joint3D (m) | Time (s) |\n";
  out += "|---|---|---|---|---|\n";
  for (const ReportRow& r : report.rows) {
    out += "| " + r.label + " | " + std::to_string(r.sessions) + " | " + meanSd(r.chamfer, "%.5f") + " | " +
           meanSd(r.joint3d, "%.4f") + " | " + (r.time ? meanSd(*r.time, "%.1f") : std::string("-")) + " |\n";
  }
  out += "\nmean ± sample standard deviation over sessions; distances after rigid alignment to the reference\n";
  if (report.sketch_without_prediction) {
    out += std::to_string(report.sketch_without_prediction) +
           " sketch session(s) had no interpretation and are missing from \"Sketch prediction\"\n";
  }
  return out;
}

std::string reportCsv(const StudyReport& report) {
  std::string out = "row,sessions,chamfer_mean_m,chamfer_sd_m,joint3d_mean_m,joint3d_sd_m,time_n,time_mean_s,time_sd_s\n";
  for (const ReportRow& r : report.rows) {
    const bool has = r.sessions > 0;
    out += r.label + "," + std::to_string(r.sessions) + "," + (has ? csvNumber(r.chamfer.mean) : "") + "," +
           csvSd(r.chamfer) + "," + (has ? csvNumber(r.joint3d.mean) : "") + "," + csvSd(r.joint3d) + ",";
    if (r.time) {
      out += std::to_string(r.time->n) + "," + (r.time->n > 0 ? csvNumber(r.time->mean) : "") + "," + csvSd(*r.time);
    } else {
      out += ",,";
    }
    out += "\n";
  }
  return out;
}

}  // namespace mannequin::study
