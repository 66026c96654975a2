#include "vio/sim/output.h"

#include <charconv>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include "vio/io/csv.h"
#include "vio/io/euroc.h"
#include "vio/io/timeshift.h"
#include "vio/io/yaml_util.h"

namespace vio::sim {
namespace {

namespace fs = std::filesystem;
using io::FormatDouble;

std::string FormatList(const double* values, int n) {
  std::string out = "[";
  for (int i = 0; i < n; ++i) out += (i ? ", " : "") + FormatDouble(values[i]);
  return out + "]";
}
std::string FormatVector(const Eigen::VectorXd& v) { return FormatList(v.data(), static_cast<int>(v.size())); }

/// Row-major 4x4 of a pose, as in EuRoC's T_BS.
std::string FormatPose(const Pose& T) {
  const Eigen::Matrix4d m = T.Matrix();
  double data[16];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) data[4 * r + c] = m(r, c);
  }
  return FormatList(data, 16);
}

Status MakeDirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::Error(dir.string() + ": cannot create folder: " + ec.message());
  return Status::Ok();
}

/// Whole-text integer field (int64 stamps and uint64 seeds exceed YamlReader's int).
template <typename T>
Status GetInteger(const io::YamlReader& reader, const std::string& key, T* value) {
  std::string text;
  if (Status s = reader.GetRequired(key, &text); !s.ok()) return s;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (ec != std::errc() || end != text.data() + text.size())
    return reader.Error(key, "expected an integer, got '" + text + "'");
  return Status::Ok();
}

StatusOr<CameraCalibration> ReadTruthCamera(const io::YamlReader& r) {
  CameraCalibration c;
  std::string model;
  Eigen::VectorXd resolution;
  Eigen::MatrixXd T;
  if (Status s = r.CheckKnownKeys({"name", "model", "resolution", "params", "T_b_c", "rate_hz", "td_s"}); !s.ok())
    return s;
  if (Status s = r.GetRequired("name", &c.name); !s.ok()) return s;
  if (Status s = r.GetRequired("model", &model); !s.ok()) return s;
  StatusOr<CameraModelType> type = CameraModelTypeFromString(model);
  if (!type.ok()) return r.Error("model", type.status().message());
  c.model = *type;
  if (Status s = r.Get("resolution", &resolution, 2); !s.ok()) return s;
  if (resolution.size() != 2) return r.Error("resolution", "required key is missing");
  c.width = static_cast<int>(resolution[0]);
  c.height = static_cast<int>(resolution[1]);
  if (Status s = r.GetRequired("params", &c.params); !s.ok()) return s;
  if (Status s = r.GetMatrix("T_b_c", 4, 4, &T); !s.ok()) return s;
  if (T.size() != 16) return r.Error("T_b_c", "required key is missing");
  c.T_b_c = Pose(Eigen::Matrix3d(T.topLeftCorner(3, 3)), Eigen::Vector3d(T.topRightCorner(3, 1)));
  if (Status s = r.GetRequired("rate_hz", &c.rate_hz); !s.ok()) return s;
  if (Status s = r.GetRequired("td_s", &c.td); !s.ok()) return s;
  if (StatusOr<std::unique_ptr<CameraModel>> m = c.MakeModel(); !m.ok()) return r.Error("params", m.status().message());
  return c;
}

Status WriteImages(const fs::path& mav0, const SimulatedSequence& sequence, const WriteOptions& options,
                   std::vector<std::vector<io::ImageRecord>>* records) {
  StatusOr<FrameRenderer> renderer = FrameRenderer::Create(sequence, options.render);
  if (!renderer.ok()) return renderer.status();
  const std::vector<int> png_params = {cv::IMWRITE_PNG_COMPRESSION, options.png_compression};
  cv::Mat image;
  const size_t total = sequence.frames.size();
  const auto start = std::chrono::steady_clock::now();
  size_t next_report = 1;
  for (size_t n = 0; n < total; ++n) {
    const FeatureFrame& frame = sequence.frames[n];
    renderer->Render(frame, &image);
    const fs::path path =
        mav0 / ("cam" + std::to_string(frame.camera)) / "data" / (std::to_string(frame.t_ns) + ".png");
    if (!cv::imwrite(path.string(), image, png_params)) return Status::Error(path.string() + ": cannot write PNG");
    io::ImageRecord record;
    record.camera = frame.camera;
    record.t_ns = frame.t_ns;
    record.path = path.string();
    (*records)[frame.camera].push_back(record);
    if ((n + 1) * 10 >= next_report * total) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      LOG(INFO) << "rendered " << n + 1 << "/" << total << " images (" << elapsed << " s)";
      ++next_report;
    }
  }
  return Status::Ok();
}

}  // namespace

SimTruth MakeTruth(const SimulatedSequence& sequence) {
  SimTruth t;
  t.rig = sequence.truth;
  t.bg0 = sequence.bg0;
  t.ba0 = sequence.ba0;
  t.time_origin_ns = sequence.time_origin_ns;
  t.seed = sequence.seed;
  return t;
}

Status WriteTruth(const std::string& path, const SimTruth& truth) {
  std::ostringstream y;
  y << "# True calibration of a simulated sequence (vio_sim). Frames: T_b_c maps camera points into\n"
       "# the IMU body frame (row-major 4x4); td_s: an image stamped t_cam was exposed at IMU time\n"
       "# t_cam + td_s (vio/core/time.h). Biases: IMU values at the first IMU sample (rad/s, m/s^2).\n";
  y << "scale: " << FormatDouble(truth.scale) << "\n";
  y << "gravity_w: " << FormatVector(truth.gravity_w) << "\n";
  y << "time_origin_ns: " << truth.time_origin_ns << "\n";
  y << "seed: " << truth.seed << "\n";
  y << "imu:\n";
  y << "  rate_hz: " << FormatDouble(truth.rig.imu.rate_hz) << "\n";
  y << "  gyroscope_noise_density: " << FormatDouble(truth.rig.imu.noise.gyro_noise_density) << "\n";
  y << "  gyroscope_random_walk: " << FormatDouble(truth.rig.imu.noise.gyro_random_walk) << "\n";
  y << "  accelerometer_noise_density: " << FormatDouble(truth.rig.imu.noise.accel_noise_density) << "\n";
  y << "  accelerometer_random_walk: " << FormatDouble(truth.rig.imu.noise.accel_random_walk) << "\n";
  y << "  initial_gyro_bias: " << FormatVector(truth.bg0) << "\n";
  y << "  initial_accel_bias: " << FormatVector(truth.ba0) << "\n";
  y << "cameras:\n";
  for (const CameraCalibration& c : truth.rig.cameras) {
    y << "  - name: " << c.name << "\n";
    y << "    model: " << ToString(c.model) << "\n";
    y << "    resolution: [" << c.width << ", " << c.height << "]\n";
    y << "    params: " << FormatVector(c.params) << "\n";
    y << "    T_b_c: " << FormatPose(c.T_b_c) << "\n";
    y << "    rate_hz: " << FormatDouble(c.rate_hz) << "\n";
    y << "    td_s: " << FormatDouble(c.td) << "\n";
  }
  std::ofstream out(path);
  out << y.str();
  if (!out.good()) return Status::Error(path + ": cannot write");
  return Status::Ok();
}

StatusOr<SimTruth> ReadTruth(const std::string& path) {
  StatusOr<YAML::Node> node = io::LoadYamlFile(path);
  if (!node.ok()) return node.status();
  const io::YamlReader r(*node, path);
  if (Status s = r.CheckKnownKeys({"scale", "gravity_w", "time_origin_ns", "seed", "imu", "cameras"}); !s.ok())
    return s;
  SimTruth t;
  Eigen::VectorXd v;
  if (Status s = r.GetRequired("scale", &t.scale); !s.ok()) return s;
  if (Status s = r.Get("gravity_w", &v, 3); !s.ok()) return s;
  if (v.size() == 3) t.gravity_w = v;
  if (Status s = GetInteger(r, "time_origin_ns", &t.time_origin_ns); !s.ok()) return s;
  if (Status s = GetInteger(r, "seed", &t.seed); !s.ok()) return s;
  const io::YamlReader imu = r.Child("imu");
  if (Status s = imu.CheckKnownKeys({"rate_hz", "gyroscope_noise_density", "gyroscope_random_walk",
                                     "accelerometer_noise_density", "accelerometer_random_walk", "initial_gyro_bias",
                                     "initial_accel_bias"});
      !s.ok()) {
    return s;
  }
  ImuNoise& n = t.rig.imu.noise;
  for (const auto& [key, value] :
       std::vector<std::pair<const char*, double*>>{{"rate_hz", &t.rig.imu.rate_hz},
                                                    {"gyroscope_noise_density", &n.gyro_noise_density},
                                                    {"gyroscope_random_walk", &n.gyro_random_walk},
                                                    {"accelerometer_noise_density", &n.accel_noise_density},
                                                    {"accelerometer_random_walk", &n.accel_random_walk}}) {
    if (Status s = imu.GetRequired(key, value); !s.ok()) return s;
  }
  Eigen::VectorXd bg, ba;
  if (Status s = imu.Get("initial_gyro_bias", &bg, 3); !s.ok()) return s;
  if (Status s = imu.Get("initial_accel_bias", &ba, 3); !s.ok()) return s;
  if (bg.size() != 3 || ba.size() != 3) return imu.Error("initial_gyro_bias", "initial biases are required");
  t.bg0 = bg;
  t.ba0 = ba;
  const YAML::Node cameras = r.node()["cameras"];
  if (!cameras.IsSequence() || cameras.size() == 0) return r.Error("cameras", "expected a non-empty list");
  for (size_t i = 0; i < cameras.size(); ++i) {
    StatusOr<CameraCalibration> c =
        ReadTruthCamera(io::YamlReader(cameras[i], path, "cameras[" + std::to_string(i) + "]"));
    if (!c.ok()) return c.status();
    t.rig.cameras.push_back(*c);
  }
  return t;
}

std::string TruthPath(const std::string& root) {
  const fs::path p(root);
  const fs::path mav0 = p.filename() == "mav0" ? p : p / "mav0";
  return (mav0 / "truth.yaml").string();
}

StatusOr<SimTruth> ReadSequenceTruth(const std::string& root) {
  StatusOr<SimTruth> truth = ReadTruth(TruthPath(root));
  if (!truth.ok()) return truth;
  // A shifted copy keeps truth.yaml as it was; its record says how the stamps moved since.
  constexpr int kMaxCopyDepth = 16;
  fs::path copy_root = fs::path(TruthPath(root)).parent_path().parent_path();
  for (int depth = 0; fs::exists(copy_root / io::kTimeShiftRecordFile); ++depth) {
    if (depth == kMaxCopyDepth) {
      return Status::Error(copy_root.string() + ": more than " + std::to_string(kMaxCopyDepth) +
                           " nested time-shifted copies (a record pointing at itself?)");
    }
    const StatusOr<io::TimeShiftRecord> record = io::ReadTimeShiftRecord(copy_root.string());
    if (!record.ok()) return record.status();
    for (CameraCalibration& camera : truth->rig.cameras) {
      if (const io::CameraTimeShift* shift = record->Find(camera.name)) camera.td -= NsToSeconds(shift->shift_ns);
    }
    fs::path source(record->source_dataset);
    copy_root = source.filename() == "mav0" ? source.parent_path() : source;
  }
  return truth;
}

StatusOr<CameraTruth> LookupCameraTruth(const std::string& root, const CameraCalibration& sensor_yaml) {
  if (!fs::exists(TruthPath(root))) return CameraTruth{sensor_yaml.T_b_c, sensor_yaml.td, "sensor_yaml"};
  StatusOr<SimTruth> sim = ReadSequenceTruth(root);
  if (!sim.ok()) return sim.status();
  for (const CameraCalibration& camera : sim->rig.cameras) {
    if (camera.name == sensor_yaml.name) return CameraTruth{camera.T_b_c, camera.td, "sim_truth"};
  }
  return Status::Error(TruthPath(root) + ": cameras: no camera named '" + sensor_yaml.name + "'");
}

Status WriteOptions::Validate() const {
  if (png_compression < 0 || png_compression > 9) return Status::Error("png_compression: must be in [0, 9]");
  return render.Validate();
}

Status WriteFeaturesCsv(const std::string& path, const SimulatedSequence& sequence) {
  std::ofstream out(path);
  out << "#t_ns,camera,landmark_id,u_ideal,v_ideal,u_noisy,v_noisy\n";
  for (const FeatureFrame& f : sequence.frames) {
    for (const FeatureObservation& o : f.obs) {
      out << f.t_ns << ',' << f.camera << ',' << o.landmark_id << ',' << FormatDouble(o.uv_ideal.x()) << ','
          << FormatDouble(o.uv_ideal.y()) << ',' << FormatDouble(o.uv_noisy.x()) << ',' << FormatDouble(o.uv_noisy.y())
          << '\n';
    }
  }
  if (!out.good()) return Status::Error(path + ": cannot write");
  return Status::Ok();
}

Status WriteLandmarksCsv(const std::string& path, const std::vector<Landmark>& landmarks) {
  std::ofstream out(path);
  out << "#landmark_id,x,y,z\n";
  for (const Landmark& l : landmarks) {
    out << l.id << ',' << FormatDouble(l.p_w.x()) << ',' << FormatDouble(l.p_w.y()) << ',' << FormatDouble(l.p_w.z())
        << '\n';
  }
  if (!out.good()) return Status::Error(path + ": cannot write");
  return Status::Ok();
}

Status WriteSequence(const std::string& out_dir, const SimulatedSequence& sequence, const WriteOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  const fs::path mav0 = fs::path(out_dir) / "mav0";
  const int num_cameras = static_cast<int>(sequence.truth.cameras.size());
  for (const char* dir : {"imu0", "state_groundtruth_estimate0"}) {
    if (Status s = MakeDirs(mav0 / dir); !s.ok()) return s;
  }
  // Feature-level mode writes no camera folders: a data.csv listing absent PNGs would not read back.
  for (int c = 0; options.images && c < num_cameras; ++c) {
    if (Status s = MakeDirs(mav0 / ("cam" + std::to_string(c)) / "data"); !s.ok()) return s;
  }
  if (Status s = io::WriteImuCsv((mav0 / "imu0" / "data.csv").string(), sequence.imu); !s.ok()) return s;
  if (Status s = io::WriteImuSensorYaml((mav0 / "imu0" / "sensor.yaml").string(), sequence.truth.imu); !s.ok())
    return s;
  if (Status s =
          io::WriteGroundTruthCsv((mav0 / "state_groundtruth_estimate0" / "data.csv").string(), sequence.groundtruth);
      !s.ok()) {
    return s;
  }
  LOG(INFO) << "wrote " << sequence.imu.size() << " IMU samples and " << sequence.groundtruth.size()
            << " ground-truth rows";
  if (options.images) {
    std::vector<std::vector<io::ImageRecord>> records(num_cameras);
    if (Status s = WriteImages(mav0, sequence, options, &records); !s.ok()) return s;
    for (int c = 0; c < num_cameras; ++c) {
      const fs::path cam_dir = mav0 / ("cam" + std::to_string(c));
      // sensor.yaml carries what EuRoC's does (intrinsics, T_BS, rate); the true td lives in truth.yaml only.
      CameraCalibration nominal = sequence.truth.cameras[c];
      nominal.td = 0.0;
      if (Status s = io::WriteCameraSensorYaml((cam_dir / "sensor.yaml").string(), nominal); !s.ok()) return s;
      if (Status s = io::WriteImageCsv((cam_dir / "data.csv").string(), records[c]); !s.ok()) return s;
    }
  }
  if (Status s = WriteTruth(TruthPath(out_dir), MakeTruth(sequence)); !s.ok()) return s;
  if (options.features) {
    if (Status s = WriteFeaturesCsv((mav0 / "features.csv").string(), sequence); !s.ok()) return s;
    if (Status s = WriteLandmarksCsv((mav0 / "landmarks.csv").string(), sequence.landmarks); !s.ok()) return s;
  }
  LOG(INFO) << "wrote " << sequence.frames.size() << " frames of " << num_cameras << " camera(s) to " << mav0.string();
  return Status::Ok();
}

}  // namespace vio::sim
