#include "vio/sim/scenario_yaml.h"

#include <charconv>
#include <filesystem>

namespace vio::sim {
namespace {

namespace fs = std::filesystem;
using io::YamlReader;

// Each parser reads the keys of one mapping into a struct that already holds the defaults.

Status GetVector3(const YamlReader& r, const std::string& key, Eigen::Vector3d* value) {
  Eigen::VectorXd v;
  if (Status s = r.Get(key, &v, 3); !s.ok()) return s;
  if (v.size() == 3) *value = v;
  return Status::Ok();
}

/// Every listed key of `r` must parse; fields keep their defaults when the key is absent.
Status GetDoubles(const YamlReader& r, const std::vector<std::pair<const char*, double*>>& fields) {
  for (const auto& [key, value] : fields) {
    if (Status s = r.Get(key, value); !s.ok()) return s;
  }
  return Status::Ok();
}

Status GetVectors(const YamlReader& r, const std::vector<std::pair<const char*, Eigen::Vector3d*>>& fields) {
  for (const auto& [key, value] : fields) {
    if (Status s = GetVector3(r, key, value); !s.ok()) return s;
  }
  return Status::Ok();
}

/// Runs a struct's Validate() and reports its message at the mapping that holds the struct.
Status Checked(const YamlReader& r, const Status& status) {
  if (status.ok()) return status;
  return Status::Error(r.source() + ": " + (r.key_path().empty() ? "" : r.key_path() + ": ") + status.message());
}

Status ParseCircle(const YamlReader& r, CircleTrajectoryOptions* o) {
  if (Status s =
          r.CheckKnownKeys({"radius_m", "center_w", "vertical_amplitude_m", "vertical_cycles", "laps", "duration_s",
                            "roll_amplitude_rad", "roll_period_s", "pitch_amplitude_rad", "pitch_period_s"});
      !s.ok()) {
    return s;
  }
  if (Status s = GetVector3(r, "center_w", &o->center_w); !s.ok()) return s;
  if (Status s = GetDoubles(r, {{"radius_m", &o->radius_m},
                                {"vertical_amplitude_m", &o->vertical_amplitude_m},
                                {"vertical_cycles", &o->vertical_cycles},
                                {"laps", &o->laps},
                                {"duration_s", &o->duration_s},
                                {"roll_amplitude_rad", &o->roll_amplitude_rad},
                                {"roll_period_s", &o->roll_period_s},
                                {"pitch_amplitude_rad", &o->pitch_amplitude_rad},
                                {"pitch_period_s", &o->pitch_period_s}});
      !s.ok()) {
    return s;
  }
  return Checked(r, o->Validate());
}

Status ParseRichRotation(const YamlReader& r, RichRotationTrajectoryOptions* o) {
  if (Status s = r.CheckKnownKeys({"center_w", "amplitude_m", "period_s", "phase_rad", "angle_amplitude_rad",
                                   "angle_period_s", "angle_phase_rad", "duration_s"});
      !s.ok()) {
    return s;
  }
  if (Status s = GetVectors(r, {{"center_w", &o->center_w},
                                {"amplitude_m", &o->amplitude_m},
                                {"period_s", &o->period_s},
                                {"phase_rad", &o->phase_rad},
                                {"angle_amplitude_rad", &o->angle_amplitude_rad},
                                {"angle_period_s", &o->angle_period_s},
                                {"angle_phase_rad", &o->angle_phase_rad}});
      !s.ok()) {
    return s;
  }
  if (Status s = r.Get("duration_s", &o->duration_s); !s.ok()) return s;
  return Checked(r, o->Validate());
}

Status ParseTrajectory(const YamlReader& r, const std::string& base_dir, TrajectoryOptions* o) {
  if (Status s = r.CheckKnownKeys({"type", "huang_circle", "rich_rotation", "groundtruth"}); !s.ok()) return s;
  std::string type = ToString(o->type);
  if (Status s = r.Get("type", &type); !s.ok()) return s;
  StatusOr<TrajectoryType> parsed = TrajectoryTypeFromString(type);
  if (!parsed.ok()) return r.Error("type", parsed.status().message());
  o->type = *parsed;
  if (Status s = ParseCircle(r.Child("huang_circle"), &o->circle); !s.ok()) return s;
  if (Status s = ParseRichRotation(r.Child("rich_rotation"), &o->rich_rotation); !s.ok()) return s;
  const YamlReader g = r.Child("groundtruth");
  if (Status s = g.CheckKnownKeys({"path", "knot_spacing_s", "start_s", "duration_s"}); !s.ok()) return s;
  std::string path;
  if (Status s = g.Get("path", &path); !s.ok()) return s;
  if (!path.empty())
    o->groundtruth_path = fs::path(path).is_absolute() ? path : (fs::path(base_dir) / path).lexically_normal().string();
  if (Status s = GetDoubles(g, {{"knot_spacing_s", &o->spline.knot_spacing_s},
                                {"start_s", &o->spline.start_s},
                                {"duration_s", &o->spline.duration_s}});
      !s.ok()) {
    return s;
  }
  if (o->type == TrajectoryType::kGroundTruth && o->groundtruth_path.empty()) {
    return g.Error("path", "required when trajectory.type is groundtruth");
  }
  return Checked(g, o->spline.Validate());
}

Status ParseVibration(const YamlReader& r, std::vector<VibrationMode>* modes) {
  if (!r.Has("vibration")) return Status::Ok();
  const YAML::Node list = r.node()["vibration"];
  if (!list.IsSequence()) return r.Error("vibration", "expected a list of modes");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string key = (r.key_path().empty() ? "" : r.key_path() + ".") + "vibration[" + std::to_string(i) + "]";
    const YamlReader m(list[i], r.source(), key);
    if (Status s = m.CheckKnownKeys({"frequency_hz", "bandwidth_hz", "gyro_std", "accel_std"}); !s.ok()) return s;
    VibrationMode mode;
    if (Status s = m.GetRequired("frequency_hz", &mode.frequency_hz); !s.ok()) return s;
    if (Status s = m.GetRequired("bandwidth_hz", &mode.bandwidth_hz); !s.ok()) return s;
    if (Status s = GetVectors(m, {{"gyro_std", &mode.gyro_std}, {"accel_std", &mode.accel_std}}); !s.ok()) return s;
    modes->push_back(mode);
  }
  return Status::Ok();
}

Status ParseBiasInstability(const YamlReader& r, BiasInstability* o) {
  if (Status s = r.CheckKnownKeys({"correlation_time_s", "gyro_std", "accel_std"}); !s.ok()) return s;
  if (Status s = r.Get("correlation_time_s", &o->correlation_time_s); !s.ok()) return s;
  return GetVectors(r, {{"gyro_std", &o->gyro_std}, {"accel_std", &o->accel_std}});
}

Status ParseImu(const YamlReader& r, ImuSimOptions* o) {
  if (Status s = r.CheckKnownKeys({"rate_hz", "gyroscope_noise_density", "gyroscope_random_walk",
                                   "accelerometer_noise_density", "accelerometer_random_walk", "add_noise",
                                   "add_bias_random_walk", "initial_gyro_bias", "initial_accel_bias", "vibration",
                                   "bias_instability"});
      !s.ok()) {
    return s;
  }
  if (Status s = GetDoubles(r, {{"rate_hz", &o->rate_hz},
                                {"gyroscope_noise_density", &o->noise.gyro_noise_density},
                                {"gyroscope_random_walk", &o->noise.gyro_random_walk},
                                {"accelerometer_noise_density", &o->noise.accel_noise_density},
                                {"accelerometer_random_walk", &o->noise.accel_random_walk}});
      !s.ok()) {
    return s;
  }
  if (Status s = r.Get("add_noise", &o->add_noise); !s.ok()) return s;
  if (Status s = r.Get("add_bias_random_walk", &o->add_bias_random_walk); !s.ok()) return s;
  if (Status s = GetVectors(r, {{"initial_gyro_bias", &o->bg0}, {"initial_accel_bias", &o->ba0}}); !s.ok()) return s;
  if (Status s = ParseVibration(r, &o->vibration); !s.ok()) return s;
  if (Status s = ParseBiasInstability(r.Child("bias_instability"), &o->bias_instability); !s.ok()) return s;
  return Checked(r, o->Validate());
}

Status ParseCamera(const YamlReader& r, int index, SimCamera* camera) {
  if (Status s = r.CheckKnownKeys({"name", "model", "resolution", "params", "T_b_c", "rate_hz", "td_s", "phase_s"});
      !s.ok()) {
    return s;
  }
  CameraCalibration& c = camera->calibration;
  c.name = "cam" + std::to_string(index);
  if (Status s = r.Get("name", &c.name); !s.ok()) return s;
  std::string model = ToString(c.model);
  if (Status s = r.Get("model", &model); !s.ok()) return s;
  StatusOr<CameraModelType> type = CameraModelTypeFromString(model);
  if (!type.ok()) return r.Error("model", type.status().message());
  c.model = *type;
  Eigen::VectorXd resolution;
  if (Status s = r.Get("resolution", &resolution, 2); !s.ok()) return s;
  if (resolution.size() == 2) {
    if (resolution[0] != std::floor(resolution[0]) || resolution[1] != std::floor(resolution[1])) {
      return r.Error("resolution", "expected two integers");
    }
    c.width = static_cast<int>(resolution[0]);
    c.height = static_cast<int>(resolution[1]);
  }
  if (Status s = r.GetRequired("params", &c.params); !s.ok()) return s;
  Eigen::MatrixXd T;
  if (Status s = r.GetMatrix("T_b_c", 4, 4, &T); !s.ok()) return s;
  if (T.size() == 16) {
    const Eigen::Matrix3d R = T.topLeftCorner(3, 3);
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0.0) {
      return r.Error("T_b_c", "the rotation block is not a rotation matrix");
    }
    c.T_b_c = Pose(R, Eigen::Vector3d(T.topRightCorner(3, 1)));
  }
  if (Status s = GetDoubles(r, {{"rate_hz", &c.rate_hz}, {"td_s", &c.td}, {"phase_s", &camera->phase_s}}); !s.ok()) {
    return s;
  }
  if (StatusOr<std::unique_ptr<CameraModel>> m = c.MakeModel(); !m.ok()) return r.Error("params", m.status().message());
  return Status::Ok();
}

Status ParseScene(const YamlReader& r, SceneOptions* o) {
  if (Status s = r.CheckKnownKeys({"kind", "min_size_m", "margin_m", "floor_clearance_m", "texture"}); !s.ok())
    return s;
  std::string kind = ToString(o->kind);
  if (Status s = r.Get("kind", &kind); !s.ok()) return s;
  StatusOr<SceneKind> parsed = SceneKindFromString(kind);
  if (!parsed.ok()) return r.Error("kind", parsed.status().message());
  o->kind = *parsed;
  if (Status s = GetVector3(r, "min_size_m", &o->min_size_m); !s.ok()) return s;
  if (Status s = GetDoubles(r, {{"margin_m", &o->margin_m}, {"floor_clearance_m", &o->floor_clearance_m}}); !s.ok()) {
    return s;
  }
  const YamlReader t = r.Child("texture");
  if (Status s = t.CheckKnownKeys({"base_cell_m", "levels", "level_ratio", "level_gain", "min_grey", "max_grey"});
      !s.ok()) {
    return s;
  }
  if (Status s = t.Get("levels", &o->texture.levels); !s.ok()) return s;
  if (Status s = GetDoubles(t, {{"base_cell_m", &o->texture.base_cell_m},
                                {"level_ratio", &o->texture.level_ratio},
                                {"level_gain", &o->texture.level_gain},
                                {"min_grey", &o->texture.min_grey},
                                {"max_grey", &o->texture.max_grey}});
      !s.ok()) {
    return s;
  }
  return Checked(r, o->Validate());
}

Status ParseRender(const YamlReader& r, RenderOptions* o) {
  if (Status s = r.CheckKnownKeys({"pixel_noise_sigma", "blur_sigma_px", "exposure_amplitude", "exposure_period_s"});
      !s.ok()) {
    return s;
  }
  if (Status s = GetDoubles(r, {{"pixel_noise_sigma", &o->pixel_noise_sigma},
                                {"blur_sigma_px", &o->blur_sigma_px},
                                {"exposure_amplitude", &o->exposure_amplitude},
                                {"exposure_period_s", &o->exposure_period_s}});
      !s.ok()) {
    return s;
  }
  return Checked(r, o->Validate());
}

Status ParseFeatures(const YamlReader& r, FeatureOptions* o) {
  if (Status s =
          r.CheckKnownKeys({"landmarks_per_m2", "max_per_frame", "pixel_noise_sigma", "border_px", "min_depth_m"});
      !s.ok()) {
    return s;
  }
  if (Status s = r.Get("max_per_frame", &o->max_per_frame); !s.ok()) return s;
  if (Status s = GetDoubles(r, {{"landmarks_per_m2", &o->landmarks_per_m2},
                                {"pixel_noise_sigma", &o->pixel_noise_sigma},
                                {"border_px", &o->border_px},
                                {"min_depth_m", &o->min_depth_m}});
      !s.ok()) {
    return s;
  }
  return Checked(r, o->Validate());
}

template <typename T>
Status GetUnsigned(const YamlReader& r, const std::string& key, T* value) {
  std::string text;
  if (Status s = r.Get(key, &text); !s.ok() || text.empty()) return s;
  T parsed = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (ec != std::errc() || end != text.data() + text.size())
    return r.Error(key, "expected an integer, got '" + text + "'");
  *value = parsed;
  return Status::Ok();
}

}  // namespace

StatusOr<Scenario> ParseScenario(const YamlReader& r, const std::string& base_dir) {
  if (Status s = r.CheckKnownKeys({"seed", "time_origin_ns", "camera_margin_s", "groundtruth_rate", "trajectory", "imu",
                                   "cameras", "scene", "render", "features"});
      !s.ok()) {
    return s;
  }
  Scenario sc;
  if (Status s = GetUnsigned(r, "seed", &sc.seed); !s.ok()) return s;
  if (Status s = GetUnsigned(r, "time_origin_ns", &sc.time_origin_ns); !s.ok()) return s;
  if (Status s = r.Get("camera_margin_s", &sc.camera_margin_s); !s.ok()) return s;
  std::string rate = "imu";
  if (Status s = r.Get("groundtruth_rate", &rate); !s.ok()) return s;
  if (rate != "imu" && rate != "camera")
    return r.Error("groundtruth_rate", "expected imu or camera, got '" + rate + "'");
  sc.groundtruth_rate = rate == "imu" ? GroundTruthRate::kImu : GroundTruthRate::kCamera;
  if (Status s = ParseTrajectory(r.Child("trajectory"), base_dir, &sc.trajectory); !s.ok()) return s;
  if (Status s = ParseImu(r.Child("imu"), &sc.imu); !s.ok()) return s;
  const YAML::Node cameras = r.node()["cameras"];
  if (!cameras.IsSequence() || cameras.size() == 0) return r.Error("cameras", "expected a non-empty list of cameras");
  for (size_t i = 0; i < cameras.size(); ++i) {
    SimCamera camera;
    const YamlReader cr(cameras[i], r.source(), "cameras[" + std::to_string(i) + "]");
    if (Status s = ParseCamera(cr, static_cast<int>(i), &camera); !s.ok()) return s;
    sc.cameras.push_back(camera);
  }
  if (Status s = ParseScene(r.Child("scene"), &sc.scene); !s.ok()) return s;
  if (Status s = ParseRender(r.Child("render"), &sc.render); !s.ok()) return s;
  if (Status s = ParseFeatures(r.Child("features"), &sc.features); !s.ok()) return s;
  if (Status s = sc.Validate(); !s.ok()) return Status::Error(r.source() + ": " + s.message());
  return sc;
}

StatusOr<Scenario> LoadScenario(const std::string& path) {
  StatusOr<YAML::Node> node = io::LoadYamlFile(path);
  if (!node.ok()) return node.status();
  return ParseScenario(YamlReader(*node, path), fs::path(path).parent_path().string());
}

}  // namespace vio::sim
