// vio_sim: writes a simulated EuRoC ASL sequence (images, IMU, ground truth, truth.yaml, features).
//
//   vio_sim --scenario configs/sim/huang_circle.yaml --out /tmp/huang [--td_ms 50] [--seed 3]
//   vio_sim --scenario configs/sim/euroc_room.yaml --out /tmp/v101 --trajectory gt.txt --start_s 10 --duration_s 30
//
// Paths given on the command line are relative to the working directory; paths inside the scenario
// file are relative to the scenario file.

#include <chrono>
#include <cstdint>
#include <string>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "vio/sim/output.h"
#include "vio/sim/scenario_yaml.h"
#include "vio/sim/simulator.h"

DEFINE_string(scenario, "", "Scenario YAML (configs/sim/*.yaml).");
DEFINE_string(out, "", "Output folder; mav0/ is created inside.");
DEFINE_string(trajectory, "", "Groundtruth file (TUM or EuRoC CSV) driving the motion; overrides the scenario's.");
DEFINE_double(start_s, 0.0, "Groundtruth trajectories: seconds skipped after the file's first pose.");
DEFINE_double(duration_s, 0.0,
              "Sequence length in seconds (groundtruth: 0 = to the end; parametric: replaces the trajectory's "
              "duration, the circle keeping its speed).");
DEFINE_double(td_ms, 0.0, "True time offset of camera 0 in ms: an image stamped t_cam was exposed at IMU time t_cam + td.");
DEFINE_uint64(seed, 1, "Random seed (noise, landmarks, texture).");
DEFINE_bool(features_only, false, "Write IMU, ground truth, truth.yaml and feature observations, no images.");
DEFINE_int32(png_compression, 1, "PNG zlib level 0-9.");

namespace {

bool IsSet(const char* flag) { return !gflags::GetCommandLineFlagInfoOrDie(flag).is_default; }

vio::Status ApplyOverrides(vio::sim::Scenario* scenario) {
  using vio::sim::TrajectoryType;
  vio::sim::TrajectoryOptions& t = scenario->trajectory;
  if (IsSet("trajectory")) {
    t.type = TrajectoryType::kGroundTruth;
    t.groundtruth_path = FLAGS_trajectory;
  }
  if (IsSet("start_s")) {
    if (t.type != TrajectoryType::kGroundTruth) return vio::Status::Error("--start_s: only for groundtruth trajectories");
    t.spline.start_s = FLAGS_start_s;
  }
  if (IsSet("duration_s")) {
    if (!(FLAGS_duration_s > 0.0) && t.type != TrajectoryType::kGroundTruth) {
      return vio::Status::Error("--duration_s: must be > 0");
    }
    switch (t.type) {
      case TrajectoryType::kGroundTruth:
        t.spline.duration_s = FLAGS_duration_s;
        break;
      case TrajectoryType::kHuangCircle:
        t.circle.laps *= FLAGS_duration_s / t.circle.duration_s;
        t.circle.duration_s = FLAGS_duration_s;
        break;
      case TrajectoryType::kRichRotation:
        t.rich_rotation.duration_s = FLAGS_duration_s;
        break;
    }
  }
  if (IsSet("td_ms")) scenario->cameras.at(0).calibration.td = FLAGS_td_ms * 1e-3;
  if (IsSet("seed")) scenario->seed = FLAGS_seed;
  return scenario->Validate();
}

int Run() {
  if (FLAGS_scenario.empty() || FLAGS_out.empty()) {
    LOG(ERROR) << "--scenario and --out are required (see --help)";
    return 2;
  }
  vio::StatusOr<vio::sim::Scenario> scenario = vio::sim::LoadScenario(FLAGS_scenario);
  if (!scenario.ok()) {
    LOG(ERROR) << scenario.status().message();
    return 1;
  }
  if (vio::Status s = ApplyOverrides(&*scenario); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  vio::StatusOr<vio::sim::SimulatedSequence> sequence = vio::sim::SimulateFeatures(*scenario);
  if (!sequence.ok()) {
    LOG(ERROR) << sequence.status().message();
    return 1;
  }
  LOG(INFO) << "simulated " << sequence->trajectory->duration() << " s: " << sequence->imu.size() << " IMU samples, "
            << sequence->frames.size() << " frames, " << sequence->landmarks.size() << " landmarks";
  vio::sim::WriteOptions options;
  options.images = !FLAGS_features_only;
  options.png_compression = FLAGS_png_compression;
  options.render = scenario->render;
  if (vio::Status s = vio::sim::WriteSequence(FLAGS_out, *sequence, options); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  LOG(INFO) << "done in " << elapsed << " s";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_sim --scenario FILE --out DIR [--trajectory FILE] [--start_s S] [--duration_s S] "
                          "[--td_ms MS] [--seed N] [--features_only]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  return Run();
}
