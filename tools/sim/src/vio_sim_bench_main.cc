// vio_sim_bench: speed of the simulator on this machine (single thread).
//   1. rendering frames/s at 752x480 (EuRoC cam0 model, room scene, moving camera);
//   2. wall time to simulate and write a 60 s, 20 Hz monocular sequence with PNGs.
// Targets (issue 3): >= 30 frames/s, < 60 s.

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/core.hpp>

#include "vio/sim/output.h"
#include "vio/sim/simulator.h"

DEFINE_int32(render_frames, 300, "Frames rendered for the frames/s figure.");
DEFINE_double(sequence_s, 60.0, "Length of the written sequence (s).");
DEFINE_string(out, "", "Folder for the written sequence (default: a fresh temporary folder, removed afterwards).");
DEFINE_int32(png_compression, 1, "PNG zlib level 0-9.");

namespace {

// Wall time and process CPU time: on a shared machine the CPU time is the single-core figure.
struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  double WallSeconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count(); }
  double CpuSeconds() const { return static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC; }
};

/// EuRoC cam0 and IMU on the rich-rotation trajectory: a 752x480 distorted camera seeing walls
/// at all distances and angles.
vio::sim::Scenario BenchScenario(double duration_s) {
  vio::sim::Scenario s;
  s.trajectory.type = vio::sim::TrajectoryType::kRichRotation;
  s.trajectory.rich_rotation.duration_s = duration_s + 2.0 * s.camera_margin_s;
  s.cameras.push_back(vio::sim::EurocCam0());
  return s;
}

int Run() {
  cv::setNumThreads(1);
  // 1. Rendering speed.
  vio::StatusOr<vio::sim::SimulatedSequence> seq =
      vio::sim::SimulateFeatures(BenchScenario(FLAGS_render_frames / 20.0));
  if (!seq.ok()) {
    LOG(ERROR) << seq.status().message();
    return 1;
  }
  vio::StatusOr<vio::sim::FrameRenderer> renderer = vio::sim::FrameRenderer::Create(*seq, {});
  if (!renderer.ok()) {
    LOG(ERROR) << renderer.status().message();
    return 1;
  }
  cv::Mat image;
  const Timer render_timer;
  double checksum = 0.0;
  for (const vio::sim::FeatureFrame& frame : seq->frames) {
    renderer->Render(frame, &image);
    checksum += cv::mean(image)[0];
  }
  const double render_wall = render_timer.WallSeconds();
  const double render_cpu = render_timer.CpuSeconds();
  const double fps = seq->frames.size() / render_cpu;
  std::printf(
      "render: %zu frames 752x480: %.1f frames/s CPU time (%.3f s), %.1f frames/s wall (%.3f s); "
      "single thread, mean grey %.1f\n",
      seq->frames.size(), fps, render_cpu, seq->frames.size() / render_wall, render_wall,
      checksum / seq->frames.size());

  // 2. A whole sequence written to disk.
  const bool temporary = FLAGS_out.empty();
  const std::string out = temporary ? (std::filesystem::temp_directory_path() / "vio_sim_bench").string() : FLAGS_out;
  std::filesystem::remove_all(out);
  const Timer write_timer;
  vio::StatusOr<vio::sim::SimulatedSequence> sequence = vio::sim::SimulateFeatures(BenchScenario(FLAGS_sequence_s));
  if (!sequence.ok()) {
    LOG(ERROR) << sequence.status().message();
    return 1;
  }
  vio::sim::WriteOptions options;
  options.png_compression = FLAGS_png_compression;
  if (vio::Status s = vio::sim::WriteSequence(out, *sequence, options); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  const double write_cpu = write_timer.CpuSeconds();
  const double write_wall = write_timer.WallSeconds();
  std::printf(
      "sequence: %.0f s at 20 Hz (%zu frames, %zu IMU samples, PNG level %d) written in %.2f s CPU, %.2f s wall\n",
      FLAGS_sequence_s, sequence->frames.size(), sequence->imu.size(), FLAGS_png_compression, write_cpu, write_wall);
  if (temporary) std::filesystem::remove_all(out);
  // The write target scales with the sequence length: 60 s of data in under 60 s.
  std::printf("targets (CPU time): render >= 30 frames/s: %s; written faster than real time: %s\n",
              fps >= 30.0 ? "met" : "MISSED", write_cpu < FLAGS_sequence_s ? "met" : "MISSED");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  return Run();
}
