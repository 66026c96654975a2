// vio_eval: compares an estimated trajectory with ground truth (ATE, RPE, scale).
//
//   vio_eval --groundtruth GT --estimate EST [--align se3|sim3|posyaw|none] [--max_dt_ms 10]
//            [--rpe_lengths_m 1,2,5] [--json OUT.json] [--aligned_tum OUT.txt]
//
// Both files may be TUM text or EuRoC CSV (detected from their content).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "vio/eval/evaluate.h"
#include "vio/io/csv.h"
#include "vio/io/json.h"
#include "vio/io/trajectory.h"

DEFINE_string(groundtruth, "", "Ground-truth trajectory (TUM or EuRoC CSV).");
DEFINE_string(estimate, "", "Estimated trajectory (TUM or EuRoC CSV).");
DEFINE_string(align, "se3", "Alignment before the errors: se3, sim3, posyaw or none.");
DEFINE_double(max_dt_ms, 10.0, "Largest stamp difference of an associated pose pair, milliseconds.");
DEFINE_string(rpe_lengths_m, "",
              "Comma-separated RPE sub-trajectory lengths in metres; empty: 10,20,...,50 % of the path length.");
DEFINE_string(json, "", "Write the figures to this JSON file.");
DEFINE_string(aligned_tum, "", "Write the aligned estimate (TUM) here, e.g. for plot_trajectory.py.");

namespace {

vio::StatusOr<vio::eval::EvaluationOptions> OptionsFromFlags() {
  vio::eval::EvaluationOptions options;
  vio::StatusOr<vio::eval::AlignmentMode> mode = vio::eval::ParseAlignmentMode(FLAGS_align);
  if (!mode.ok()) return vio::Status::Error("--align: " + mode.status().message());
  options.alignment = *mode;
  if (!std::isfinite(FLAGS_max_dt_ms) || FLAGS_max_dt_ms < 0.0) {
    return vio::Status::Error("--max_dt_ms: must be a non-negative number");
  }
  options.max_dt_ns = vio::SecondsToNs(FLAGS_max_dt_ms * 1e-3);
  vio::StatusOr<std::vector<double>> lengths = vio::io::ParseNumberList(FLAGS_rpe_lengths_m, "--rpe_lengths_m");
  if (!lengths.ok()) return lengths.status();
  options.rpe.lengths_m = *lengths;
  if (vio::Status status = options.Validate(); !status.ok()) return status;
  return options;
}

int Fail(const vio::Status& status) {
  std::cerr << "vio_eval: " << status.message() << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_eval --groundtruth GT --estimate EST [--align se3|sim3|posyaw|none] [--json OUT]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  if (FLAGS_groundtruth.empty() || FLAGS_estimate.empty()) {
    return Fail(vio::Status::Error("--groundtruth and --estimate are required (see --help)"));
  }
  const vio::StatusOr<vio::eval::EvaluationOptions> options = OptionsFromFlags();
  if (!options.ok()) return Fail(options.status());
  const vio::StatusOr<vio::io::Trajectory> groundtruth = vio::io::ReadTrajectory(FLAGS_groundtruth);
  if (!groundtruth.ok()) return Fail(groundtruth.status());
  const vio::StatusOr<vio::io::Trajectory> estimate = vio::io::ReadTrajectory(FLAGS_estimate);
  if (!estimate.ok()) return Fail(estimate.status());

  const vio::StatusOr<vio::eval::EvaluationResult> result =
      vio::eval::EvaluateTrajectory(*groundtruth, *estimate, *options);
  if (!result.ok()) return Fail(result.status());
  std::cout << "ground truth: " << FLAGS_groundtruth << "\nestimate:     " << FLAGS_estimate << "\n"
            << vio::eval::FormatReport(*result);

  if (!FLAGS_json.empty()) {
    vio::io::Json json = vio::eval::ToJson(*result);
    json.Set("groundtruth_file", FLAGS_groundtruth);
    json.Set("estimate_file", FLAGS_estimate);
    if (vio::Status status = vio::io::WriteJsonFile(FLAGS_json, json); !status.ok()) return Fail(status);
  }
  if (!FLAGS_aligned_tum.empty()) {
    if (vio::Status status = vio::io::WriteTum(FLAGS_aligned_tum, result->aligned_estimate); !status.ok()) {
      return Fail(status);
    }
  }
  return 0;
}
