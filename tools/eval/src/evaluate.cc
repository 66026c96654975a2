#include "vio/eval/evaluate.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "vio/eval/association.h"

namespace vio::eval {
namespace {

constexpr double kNsPerMs = 1e6;
/// Width of the row-name column of the text report.
constexpr size_t kNameWidth = 22;

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

std::string StampRange(const io::Trajectory& trajectory) {
  return "[" + io::FormatNsAsSeconds(trajectory.front().t_ns) + ", " + io::FormatNsAsSeconds(trajectory.back().t_ns) +
         "] s";
}

void SetStatistics(const std::string& prefix, const std::string& unit, const ErrorStatistics& stats, io::Json* json) {
  json->Set(prefix + "_rmse_" + unit, stats.rmse);
  json->Set(prefix + "_mean_" + unit, stats.mean);
  json->Set(prefix + "_median_" + unit, stats.median);
  json->Set(prefix + "_std_" + unit, stats.std);
  json->Set(prefix + "_min_" + unit, stats.min);
  json->Set(prefix + "_max_" + unit, stats.max);
}

std::string StatisticsRow(const std::string& name, const ErrorStatistics& stats) {
  std::string row = name;
  row.resize(kNameWidth, ' ');
  for (const double value : {stats.rmse, stats.mean, stats.median, stats.std, stats.min, stats.max}) {
    row += Format(" %10.6f", value);
  }
  return row + "\n";
}

}  // namespace

Status EvaluationOptions::Validate() const {
  if (max_dt_ns < 0) return Status::Error("max_dt_ns: " + std::to_string(max_dt_ns) + " is negative");
  return rpe.Validate();
}

StatusOr<EvaluationResult> EvaluateTrajectory(const io::Trajectory& groundtruth, const io::Trajectory& estimate,
                                              const EvaluationOptions& options) {
  if (Status status = options.Validate(); !status.ok()) return status;
  if (groundtruth.empty()) return Status::Error("evaluation: the ground truth has no poses");
  if (estimate.empty()) return Status::Error("evaluation: the estimate has no poses");
  const MatchedTrajectories matched = AssociateByStamp(groundtruth, estimate, options.max_dt_ns);
  if (matched.groundtruth.empty()) {
    return Status::Error("evaluation: no estimate stamp within " + Format("%g", options.max_dt_ns / kNsPerMs) +
                         " ms of a ground-truth stamp (ground truth " + StampRange(groundtruth) + ", estimate " +
                         StampRange(estimate) + ")");
  }
  StatusOr<Similarity> transform = AlignTrajectories(matched, options.alignment);
  if (!transform.ok()) return transform.status();

  EvaluationResult result;
  result.alignment = options.alignment;
  result.groundtruth_poses = static_cast<int>(groundtruth.size());
  result.estimate_poses = static_cast<int>(estimate.size());
  result.matched_poses = static_cast<int>(matched.groundtruth.size());
  result.max_abs_dt_ns = matched.max_abs_dt_ns;
  result.transform = *transform;
  const StatusOr<Similarity> sim3 = AlignTrajectories(matched, AlignmentMode::kSim3);
  result.sim3_scale = sim3.ok() ? sim3->scale : std::numeric_limits<double>::quiet_NaN();
  result.scale_error_percent = (result.sim3_scale - 1.0) * 100.0;
  result.sim3_ate_rmse_m = sim3.ok() ? ComputeAte(matched.groundtruth, sim3->Apply(matched.estimate)).translation_m.rmse
                                     : std::numeric_limits<double>::quiet_NaN();
  result.path_length_m = PathLength(matched.groundtruth);

  const io::Trajectory aligned_matches = result.transform.Apply(matched.estimate);
  result.ate = ComputeAte(matched.groundtruth, aligned_matches);
  StatusOr<std::vector<RelativeError>> rpe = ComputeRpe(matched.groundtruth, aligned_matches, options.rpe);
  if (!rpe.ok()) return rpe.status();
  result.rpe = std::move(*rpe);
  result.aligned_estimate = result.transform.Apply(estimate);
  return result;
}

io::Json ToJson(const EvaluationResult& result) {
  io::Json json = io::Json::Object();
  json.Set("alignment", AlignmentModeName(result.alignment));
  json.Set("groundtruth_poses", result.groundtruth_poses);
  json.Set("estimate_poses", result.estimate_poses);
  json.Set("matched_poses", result.matched_poses);
  json.Set("max_abs_dt_ms", result.max_abs_dt_ns / kNsPerMs);
  SetStatistics("ate", "m", result.ate.translation_m, &json);
  SetStatistics("ate_rot", "deg", result.ate.rotation_deg, &json);
  json.Set("scale", result.transform.scale);
  json.Set("sim3_scale", result.sim3_scale);
  json.Set("scale_error_percent", result.scale_error_percent);
  json.Set("sim3_ate_rmse_m", result.sim3_ate_rmse_m);
  json.Set("path_length_m", result.path_length_m);
  const Eigen::Quaterniond& q = result.transform.T_g_e.q();
  const Eigen::Vector3d& p = result.transform.T_g_e.p();
  json.Set("alignment_transform", io::Json::Object()
                                      .Set("q_g_e_xyzw", io::Json::Array({q.x(), q.y(), q.z(), q.w()}))
                                      .Set("p_g_e_m", io::Json::Array({p.x(), p.y(), p.z()}))
                                      .Set("scale", result.transform.scale));
  io::Json rpe = io::Json::Array();
  for (const RelativeError& error : result.rpe) {
    io::Json entry = io::Json::Object();
    entry.Set("length_m", error.length_m);
    entry.Set("pairs", error.translation_m.count);
    SetStatistics("trans", "m", error.translation_m, &entry);
    SetStatistics("trans", "percent", error.translation_percent, &entry);
    SetStatistics("rot", "deg", error.rotation_deg, &entry);
    rpe.Append(std::move(entry));
  }
  json.Set("rpe", std::move(rpe));
  return json;
}

std::string FormatReport(const EvaluationResult& result) {
  std::string text;
  text += "alignment: " + AlignmentModeName(result.alignment) +
          "   matched poses: " + std::to_string(result.matched_poses) + " (ground truth " +
          std::to_string(result.groundtruth_poses) + ", estimate " + std::to_string(result.estimate_poses) +
          ", max |dt| " + Format("%.3f", result.max_abs_dt_ns / kNsPerMs) + " ms)\n";
  text += "path length " + Format("%.3f", result.path_length_m) + " m   applied scale " +
          Format("%.6f", result.transform.scale) + "   sim3 scale " + Format("%.6f", result.sim3_scale) + " (error " +
          Format("%+.3f", result.scale_error_percent) + " %, ATE rmse under it " +
          Format("%.6f", result.sim3_ate_rmse_m) + " m)\n\n";
  std::string header(kNameWidth, ' ');
  for (const char* column : {"rmse", "mean", "median", "std", "min", "max"}) {
    char cell[16];
    std::snprintf(cell, sizeof(cell), " %10s", column);
    header += cell;
  }
  text += header + "\n";
  text += StatisticsRow("ATE translation [m]", result.ate.translation_m);
  text += StatisticsRow("ATE rotation [deg]", result.ate.rotation_deg);
  for (const RelativeError& error : result.rpe) {
    const std::string length = Format("%.2f m", error.length_m);
    text += "\nRPE over " + length + " (" + std::to_string(error.translation_m.count) + " pairs)\n";
    text += StatisticsRow("  translation [m]", error.translation_m);
    text += StatisticsRow("  translation [%]", error.translation_percent);
    text += StatisticsRow("  rotation [deg]", error.rotation_deg);
  }
  return text;
}

}  // namespace vio::eval
