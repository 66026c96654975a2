// vio_init_bench --dataset DIR [--dataset DIR ...] --time_shifts_ms LIST --start_every_s S --out DIR
//
// For every sequence, tracks cam0 once (frontend section of --config, else defaults), then for
// every camera-stamp shift X (ms) and start time (while a whole --window_s remains) replays those
// frames and the IMU into the initializer alone from that start for at most --window_s, and writes
// <out>/runs.csv (one row per run) and <out>/summary.json (per shift and overall). Shifting the
// camera stamps by +X ms changes the true td by -X ms (vio/core/time.h). Truth: the simulator's
// truth.yaml when present, else the sequence's sensor.yaml (EuRoC is hardware-synchronized, td 0).
// Bias errors compare the estimate with the groundtruth row nearest the newest keyframe's IMU time
// (EuRoC-format groundtruth carries bg and ba; without them the columns are NaN / null).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include "vio/core/covariance.h"
#include "vio/core/imu_buffer.h"
#include "vio/core/so3.h"
#include "vio/core/stats.h"
#include "vio/frontend/feature_tracker.h"
#include "vio/initializer/initializer.h"
#include "vio/io/csv.h"
#include "vio/io/euroc.h"
#include "vio/io/json.h"
#include "vio/io/options_pipeline.h"
#include "vio/sim/output.h"

DEFINE_string(dataset, "", "EuRoC ASL sequence root; comma-separated for several");
DEFINE_string(time_shifts_ms, "0", "comma-separated camera-stamp shifts (ms)");
DEFINE_double(start_every_s, 2.0, "a run starts every this many seconds of the sequence while --window_s remain");
DEFINE_double(first_start_s, 0.0,
              "seconds after the first image of the first start (e.g. the end of a static start; starts then follow "
              "every --start_every_s)");
DEFINE_double(window_s, 10.0, "data allowed per run (s); success must come within it");
DEFINE_string(out, "", "output folder");
DEFINE_string(config, "",
              "pipeline YAML (configs/euroc_mono.yaml): its frontend and initializer sections; empty = code defaults");
DEFINE_double(max_scale_err_pct, 5.0, "success: scale error below (%)");
DEFINE_double(max_gravity_err_deg, 2.0, "success: gravity error below (deg)");
DEFINE_double(max_rot_err_deg, 2.0, "success: extrinsic rotation error below (deg)");
DEFINE_double(max_trans_err_m, 0.05, "success: extrinsic translation error below (m)");
DEFINE_double(max_td_err_ms, 5.0, "success: time-offset error below (ms)");

namespace {

struct Row {
  std::string dataset;
  double shift_ms = 0.0;
  double start_s = 0.0;
  bool initialized = false;
  bool success = false;
  std::string reason;
  std::string message;  ///< The initializer's last message (log only).
  int attempts = 0;
  double data_s = 0.0;
  double compute_ms = 0.0;
  double sfm_ms = 0, gyro_ms = 0, joint_ms = 0, linear_ms = 0, refine_ms = 0;
  double rot_err_deg = NAN, trans_err_m = NAN, td_err_ms = NAN, scale_err_pct = NAN, gravity_err_deg = NAN;
  /// Estimated over true distance between the first and the last keyframe (scale_err_pct is |this - 1|).
  double scale_ratio = NAN;
  /// Bias errors at the hand-off keyframe (the newest); NaN when the groundtruth carries no biases.
  double bg_err_rad_s = NAN, ba_err_m_s2 = NAN;
  /// The initializer's own standard deviations at hand-off (largest axis; log only).
  double rot_sigma_deg = NAN, td_sigma_ms = NAN, trans_sigma_m = NAN, gravity_sigma_deg = NAN;
  int keyframes = 0;
};

// Groundtruth pose nearest to IMU time t (s).
const vio::io::GroundTruthRecord* Nearest(const std::vector<vio::io::GroundTruthRecord>& gt, double t) {
  if (gt.empty()) return nullptr;
  const vio::TimestampNs t_ns = vio::SecondsToNs(t);
  auto it = std::lower_bound(gt.begin(), gt.end(), t_ns,
                             [](const vio::io::GroundTruthRecord& r, vio::TimestampNs v) { return r.t_ns < v; });
  if (it == gt.end()) return &gt.back();
  if (it != gt.begin() && (t_ns - std::prev(it)->t_ns) < (it->t_ns - t_ns)) --it;
  return &*it;
}

// cam0 tracked once over the whole sequence, camera stamps unshifted: every run replays these
// frames (the tracks a frontend started before the run's start are what a running system has too).
struct TrackedSequence {
  std::vector<vio::TrackedFrame> frames;
};

vio::StatusOr<TrackedSequence> TrackSequence(const vio::io::EurocDataset& data, const vio::FrontendOptions& frontend) {
  const vio::CameraCalibration& cam = data.calibration().cameras[0];
  vio::StatusOr<std::unique_ptr<vio::CameraModel>> camera = cam.MakeModel();
  if (!camera.ok()) return camera.status();
  vio::StatusOr<vio::FeatureTracker> tracker = vio::FeatureTracker::Create(frontend, **camera);
  if (!tracker.ok()) return tracker.status();
  TrackedSequence out;
  for (const vio::io::ImageRecord& image : data.images(0)) {
    const cv::Mat gray = cv::imread(image.path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      LOG(WARNING) << image.path << ": unreadable image skipped";
      continue;
    }
    vio::StatusOr<vio::TrackedFrame> frame = tracker->Process(vio::NsToSeconds(image.t_ns), gray);
    if (!frame.ok()) {
      LOG(WARNING) << image.path << ": " << frame.status().message();
      continue;
    }
    out.frames.push_back(std::move(*frame));
  }
  return out;
}

Row RunOnce(const vio::io::EurocDataset& data, const TrackedSequence& tracked, const vio::sim::CameraTruth& truth,
            const vio::InitializerOptions& initializer, const vio::ImuNoiseScale& noise_scale, const std::string& name,
            double shift_s, double start_s) {
  Row row;
  row.dataset = name;
  row.shift_ms = shift_s * 1e3;
  row.start_s = start_s;
  vio::InitializerSensors sensors;
  // Camera 0 with no prior: identity extrinsic guess, td guess 0.
  sensors.cameras = {data.calibration().cameras[0]};
  sensors.cameras[0].T_b_c = vio::Pose();
  sensors.cameras[0].td = 0.0;
  sensors.imu_noise = noise_scale.Apply(data.calibration().imu.noise);
  vio::InitializerOptions options = initializer;
  options.convergence.max_data_time_s = FLAGS_window_s;
  vio::StatusOr<vio::Initializer> init = vio::Initializer::Create(options, sensors);
  CHECK(init.ok()) << init.status().message();
  const double t0 = vio::NsToSeconds(data.images(0).front().t_ns) + start_s;
  size_t next_imu = 0;
  const auto& imu = data.imu();
  vio::ImuBuffer buffer;
  for (const vio::TrackedFrame& tracked_frame : tracked.frames) {
    // A start selects frames by their recorded stamps, so that every shift replays the same images
    // and only the time offset differs between them.
    if (tracked_frame.t < t0) continue;
    const double t_cam = tracked_frame.t + shift_s;
    while (next_imu < imu.size() && vio::NsToSeconds(imu[next_imu].t_ns) <= t_cam) {
      if (vio::NsToSeconds(imu[next_imu].t_ns) >= t0 - 1.0) {
        vio::ImuSample s;
        s.t = vio::NsToSeconds(imu[next_imu].t_ns);
        s.gyro = imu[next_imu].gyro;
        s.accel = imu[next_imu].accel;
        const vio::Status added = buffer.Add(s);
        if (!added.ok()) LOG(WARNING) << added.message();
      }
      ++next_imu;
    }
    vio::TrackedFrame frame = tracked_frame;
    frame.t = t_cam;
    init->AddFrame(frame, buffer);
    if (init->done()) break;
  }
  const vio::InitResult& r = init->result();
  row.data_s = r.data_time_s;
  row.compute_ms = r.total_compute_ms;
  row.sfm_ms = r.last_attempt_times.sfm_ms;
  row.gyro_ms = r.last_attempt_times.gyro_ms;
  row.joint_ms = r.last_attempt_times.joint_ms;
  row.linear_ms = r.last_attempt_times.linear_ms;
  row.refine_ms = r.last_attempt_times.refine_ms;
  row.message = r.message;
  row.attempts = r.attempts;
  row.keyframes = r.num_keyframes;
  row.reason = r.status == vio::InitStatus::kSucceeded ? "none" : vio::ToString(r.reason);
  if (r.status != vio::InitStatus::kSucceeded) return row;
  row.initialized = true;
  const vio::InitEstimate& e = *r.estimate;
  row.rot_sigma_deg = vio::LargestSigma(e.R_b_c_covariance) * 180.0 / M_PI;
  row.td_sigma_ms = std::sqrt(std::max(0.0, e.td_variance)) * 1e3;
  row.trans_sigma_m = vio::LargestSigma(e.p_b_c_covariance);
  row.gravity_sigma_deg = vio::LargestSigma(e.gravity_covariance) * 180.0 / M_PI;
  const double true_td = truth.td - shift_s;
  row.rot_err_deg = vio::so3::AngularDistance(e.T_b_c.q(), truth.T_b_c.q()) * 180.0 / M_PI;
  row.trans_err_m = (e.T_b_c.p() - truth.T_b_c.p()).norm();
  row.td_err_ms = std::abs(e.td - true_td) * 1e3;
  const auto* g0 = Nearest(data.groundtruth(), e.keyframes.front().t_cam + true_td);
  const auto* g1 = Nearest(data.groundtruth(), e.keyframes.back().t_cam + true_td);
  if (g0 != nullptr && g1 != nullptr && (g1->p_w_b - g0->p_w_b).norm() > 0.0) {
    const double est = (e.keyframes.back().T_w_b.p() - e.keyframes.front().T_w_b.p()).norm();
    row.scale_ratio = est / (g1->p_w_b - g0->p_w_b).norm();
    row.scale_err_pct = std::abs(row.scale_ratio - 1.0) * 100.0;
    const Eigen::Vector3d up_est = e.keyframes.front().T_w_b.q().conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_true = g0->q_w_b.conjugate() * Eigen::Vector3d::UnitZ();
    row.gravity_err_deg = std::atan2(up_est.cross(up_true).norm(), up_est.dot(up_true)) * 180.0 / M_PI;
  }
  // The biases the backend starts from, against the truth at the newest keyframe (IMU time): the
  // estimate is one value for the window, the truth drifts by its random walk meanwhile.
  if (g1 != nullptr && g1->has_velocity_and_biases) {
    row.bg_err_rad_s = (e.bg - g1->bg).norm();
    row.ba_err_m_s2 = (e.ba - g1->ba).norm();
  }
  row.success = row.data_s <= FLAGS_window_s && row.rot_err_deg < FLAGS_max_rot_err_deg &&
                row.trans_err_m < FLAGS_max_trans_err_m && row.td_err_ms < FLAGS_max_td_err_ms &&
                row.scale_err_pct < FLAGS_max_scale_err_pct && row.gravity_err_deg < FLAGS_max_gravity_err_deg;
  return row;
}

/// Median of the finite values; NaN (written as null) when there are none.
double FiniteMedian(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  return vio::Percentile(std::move(v), 0.5);
}

vio::io::Json Summary(const std::vector<const Row*>& rows) {
  std::vector<double> t, rot, trans, td, scale, grav, bg, ba;
  int ok = 0;
  for (const Row* r : rows) {
    ok += r->success ? 1 : 0;
    if (!r->initialized) continue;
    t.push_back(r->data_s);
    rot.push_back(r->rot_err_deg);
    trans.push_back(r->trans_err_m);
    td.push_back(r->td_err_ms);
    scale.push_back(r->scale_err_pct);
    grav.push_back(r->gravity_err_deg);
    bg.push_back(r->bg_err_rad_s);
    ba.push_back(r->ba_err_m_s2);
  }
  vio::io::Json summary = vio::io::Json::Object();
  summary.Set("runs", rows.size())
      .Set("success_rate", rows.empty() ? NAN : static_cast<double>(ok) / rows.size())
      .Set("time_to_init_s_median", FiniteMedian(t))
      .Set("rot_err_deg", FiniteMedian(rot))
      .Set("trans_err_m", FiniteMedian(trans))
      .Set("td_err_ms", FiniteMedian(td))
      .Set("scale_err_pct", FiniteMedian(scale))
      .Set("gravity_err_deg", FiniteMedian(grav))
      .Set("bg_err_rad_s", FiniteMedian(bg))
      .Set("ba_err_m_s2", FiniteMedian(ba));
  return summary;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_init_bench --dataset DIR[,DIR] --time_shifts_ms LIST --start_every_s S --out DIR");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  if (FLAGS_dataset.empty() || FLAGS_out.empty()) {
    LOG(ERROR) << "--dataset and --out are required";
    return 2;
  }
  if (!(FLAGS_first_start_s >= 0.0) || !(FLAGS_start_every_s > 0.0)) {
    LOG(ERROR) << "--first_start_s must be >= 0 and --start_every_s > 0";
    return 2;
  }
  const vio::StatusOr<vio::PipelineOptions> config = vio::io::LoadPipelineOptions(FLAGS_config);
  if (!config.ok()) {
    LOG(ERROR) << config.status().message();
    return 2;
  }
  std::filesystem::create_directories(FLAGS_out);
  std::vector<Row> rows;
  const vio::StatusOr<std::vector<double>> shifts_ms =
      vio::io::ParseNumberList(FLAGS_time_shifts_ms, "--time_shifts_ms");
  if (!shifts_ms.ok()) {
    LOG(ERROR) << shifts_ms.status().message();
    return 2;
  }
  for (const std::string& root : vio::io::SplitCsvLine(FLAGS_dataset, ',')) {
    vio::io::EurocOpenOptions open;
    open.mode = vio::io::ReadMode::kLenient;
    open.cameras = {0};
    vio::StatusOr<vio::io::EurocDataset> data = vio::io::EurocDataset::Open(root, open);
    if (!data.ok()) {
      LOG(ERROR) << data.status().message();
      return 1;
    }
    const vio::StatusOr<vio::sim::CameraTruth> truth =
        vio::sim::LookupCameraTruth(root, data->calibration().cameras[0]);
    if (!truth.ok()) {
      LOG(ERROR) << truth.status().message();
      return 1;
    }
    const vio::StatusOr<TrackedSequence> tracked = TrackSequence(*data, config->frontend);
    if (!tracked.ok()) {
      LOG(ERROR) << root << ": " << tracked.status().message();
      return 1;
    }
    const double duration =
        vio::NsToSeconds(data->images(0).back().t_ns) - vio::NsToSeconds(data->images(0).front().t_ns);
    for (const double shift_ms : *shifts_ms) {
      // Only starts with a whole window of data left: a run cut short by the end of the sequence
      // says nothing about the initializer.
      for (double start = FLAGS_first_start_s; start + FLAGS_window_s <= duration + 1e-9;
           start += FLAGS_start_every_s) {
        rows.push_back(RunOnce(*data, *tracked, *truth, config->initializer, config->imu_noise_scale, root,
                               shift_ms * 1e-3, start));
        const Row& r = rows.back();
        LOG(INFO) << root << " shift " << r.shift_ms << " ms start " << r.start_s << " s: " << r.reason
                  << (r.success ? " success" : "") << " after " << r.data_s << " s, " << r.attempts
                  << " attempts: " << r.message;
      }
    }
  }
  std::ofstream csv(FLAGS_out + "/runs.csv");
  csv << "dataset,shift_ms,start_s,success,reason,data_s,compute_ms,sfm_ms,gyro_ms,joint_ms,linear_ms,refine_ms,"
         "rot_err_deg,trans_err_m,td_err_ms,scale_err_pct,gravity_err_deg,bg_err_rad_s,ba_err_m_s2,attempts,"
         "keyframes,rot_sigma_deg,td_sigma_ms,trans_sigma_m,gravity_sigma_deg,scale_ratio\n";
  std::map<double, std::vector<const Row*>> by_shift;
  std::vector<const Row*> all;
  for (const Row& r : rows) {
    csv << r.dataset << ',' << r.shift_ms << ',' << r.start_s << ',' << (r.success ? 1 : 0) << ',' << r.reason << ','
        << r.data_s << ',' << r.compute_ms << ',' << r.sfm_ms << ',' << r.gyro_ms << ',' << r.joint_ms << ','
        << r.linear_ms << ',' << r.refine_ms << ',' << r.rot_err_deg << ',' << r.trans_err_m << ',' << r.td_err_ms
        << ',' << r.scale_err_pct << ',' << r.gravity_err_deg << ',' << r.bg_err_rad_s << ',' << r.ba_err_m_s2 << ','
        << r.attempts << ',' << r.keyframes << ',' << r.rot_sigma_deg << ',' << r.td_sigma_ms << ',' << r.trans_sigma_m
        << ',' << r.gravity_sigma_deg << ',' << r.scale_ratio << '\n';
    by_shift[r.shift_ms].push_back(&r);
    all.push_back(&r);
  }
  vio::io::Json per_shift = vio::io::Json::Object();
  for (const auto& [shift_ms, shift_rows] : by_shift) {
    std::ostringstream key;
    key << shift_ms;
    per_shift.Set(key.str(), Summary(shift_rows));
  }
  vio::io::Json summary = vio::io::Json::Object();
  summary.Set("per_shift_ms", std::move(per_shift)).Set("overall", Summary(all));
  if (const vio::Status s = vio::io::WriteJsonFile(FLAGS_out + "/summary.json", summary); !s.ok()) {
    LOG(ERROR) << s.message();
    return 1;
  }
  LOG(INFO) << "overall: " << Summary(all).Dump(0);
  return 0;
}
