#include "vio/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "random.h"

namespace vio::sim {
namespace {

// Independent random streams derived from the scenario seed.
enum Stream : uint64_t {
  kImuStream = 1,
  kLandmarkStream = 2,
  kFeatureNoiseStream = 3,
  kPixelNoiseStream = 4,
  kSceneStream = 5,
  kImuErrorStream = 6
};

Status CameraError(int index, const std::string& what) {
  return Status::Error("cameras[" + std::to_string(index) + "]: " + what);
}

Status ValidateCamera(const SimCamera& camera, int index) {
  const CameraCalibration& c = camera.calibration;
  if (StatusOr<std::unique_ptr<CameraModel>> model = c.MakeModel(); !model.ok()) {
    return CameraError(index, model.status().message());
  }
  if (!(c.rate_hz > 0.0) || !std::isfinite(c.rate_hz)) return CameraError(index, "rate_hz: must be > 0");
  if (!std::isfinite(c.td)) return CameraError(index, "td: must be finite");
  if (!(camera.phase_s >= 0.0 && camera.phase_s < 1.0 / c.rate_hz)) {
    return CameraError(index, "phase_s: must be in [0, 1 / rate_hz)");
  }
  if (!c.T_b_c.p().allFinite() || !c.T_b_c.q().coeffs().allFinite()) return CameraError(index, "T_b_c: must be finite");
  return Status::Ok();
}

StatusOr<std::unique_ptr<Trajectory>> MakeTrajectory(const TrajectoryOptions& options, TimestampNs* origin_ns) {
  switch (options.type) {
    case TrajectoryType::kHuangCircle: return MakeCircleTrajectory(options.circle);
    case TrajectoryType::kRichRotation: return MakeRichRotationTrajectory(options.rich_rotation);
    case TrajectoryType::kGroundTruth: return LoadSplineTrajectory(options.groundtruth_path, options.spline, origin_ns);
  }
  return Status::Error("unknown trajectory type");
}

/// Simulated IMU measurements and the true biases at each sample.
struct ImuStream {
  std::vector<TimestampNs> t_ns;
  std::vector<io::ImuRecord> records;
  std::vector<Eigen::Vector3d> bg, ba;
};

/// One axis of a vibration mode: y_k = a1 y_{k-1} + a2 y_{k-2} + g (w_k - w_{k-2}), w white unit:
/// zeros at DC and at the Nyquist rate keep the skirts of a mode out of the other bands.
class Resonator {
 public:
  Resonator(const VibrationMode& mode, double dt) {
    const double r = std::exp(-M_PI * mode.bandwidth_hz * dt);
    a1_ = 2.0 * r * std::cos(2.0 * M_PI * mode.frequency_hz * dt);
    a2_ = -r * r;
    // Unit-gain output variance: energy of the response to w = (1, 0, 0, ...), i.e. input (1, 0, -1, 0, ...).
    double h2 = 0.0, h1 = 1.0, energy = 1.0;
    for (int k = 1; k < 1'000'000 && (k < 3 || std::abs(h1) + std::abs(h2) > 1e-12); ++k) {
      const double h = a1_ * h1 + a2_ * h2 - (k == 2 ? 1.0 : 0.0);
      energy += h * h;
      h2 = h1;
      h1 = h;
    }
    unit_gain_ = 1.0 / std::sqrt(energy);
    // Start stationary: run the transient out (ten amplitude time constants) before the first sample.
    warmup_samples_ = static_cast<int>(std::ceil(10.0 / (M_PI * mode.bandwidth_hz * dt)));
  }
  int warmup_samples() const { return warmup_samples_; }
  /// Next unit-variance output for white input w.
  double Next(double w) {
    const double y = a1_ * y1_ + a2_ * y2_ + unit_gain_ * (w - w2_);
    y2_ = y1_;
    y1_ = y;
    w2_ = w1_;
    w1_ = w;
    return y;
  }

 private:
  double a1_ = 0.0, a2_ = 0.0, unit_gain_ = 0.0;
  double y1_ = 0.0, y2_ = 0.0, w1_ = 0.0, w2_ = 0.0;
  int warmup_samples_ = 0;
};

/// The errors of ImuSimOptions::vibration and bias_instability, sample by sample.
class ImuErrorModel {
 public:
  ImuErrorModel(const ImuSimOptions& options, uint64_t seed)
      : options_(options), rng_(internal::DeriveSeed(seed, kImuErrorStream)) {
    const double dt = 1.0 / options.rate_hz;
    for (const VibrationMode& mode : options.vibration) {
      for (int i = 0; i < 6; ++i) resonators_.emplace_back(mode, dt);  // gyro x y z, accel x y z
      for (int k = 0; k < resonators_.back().warmup_samples(); ++k) NextVibration();
    }
    const BiasInstability& b = options.bias_instability;
    phi_ = std::exp(-dt / b.correlation_time_s);
    gm_gyro_ = b.gyro_std.cwiseProduct(Normal3());
    gm_accel_ = b.accel_std.cwiseProduct(Normal3());
  }
  bool enabled() const {
    const BiasInstability& b = options_.bias_instability;
    return !options_.vibration.empty() || !b.gyro_std.isZero() || !b.accel_std.isZero();
  }
  /// Adds the error at this sample and steps the processes.
  void Apply(io::ImuRecord* record) {
    Eigen::Vector3d gyro, accel;
    std::tie(gyro, accel) = NextVibration();
    record->gyro += gyro + gm_gyro_;
    record->accel += accel + gm_accel_;
    const double innovation = std::sqrt(1.0 - phi_ * phi_);
    gm_gyro_ = phi_ * gm_gyro_ + innovation * options_.bias_instability.gyro_std.cwiseProduct(Normal3());
    gm_accel_ = phi_ * gm_accel_ + innovation * options_.bias_instability.accel_std.cwiseProduct(Normal3());
  }

 private:
  Eigen::Vector3d Normal3() { return rng_.Normal3(); }
  /// Sum over the modes (gyro, accel); every resonator is stepped.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> NextVibration() {
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero(), accel = Eigen::Vector3d::Zero();
    for (size_t m = 0; 6 * m < resonators_.size(); ++m) {
      const VibrationMode& mode = options_.vibration[m];
      for (int a = 0; a < 3; ++a) {
        gyro[a] += mode.gyro_std[a] * resonators_[6 * m + a].Next(rng_.Normal());
        accel[a] += mode.accel_std[a] * resonators_[6 * m + 3 + a].Next(rng_.Normal());
      }
    }
    return {gyro, accel};
  }

  const ImuSimOptions& options_;
  internal::Random rng_;
  std::vector<Resonator> resonators_;
  double phi_ = 0.0;
  Eigen::Vector3d gm_gyro_ = Eigen::Vector3d::Zero(), gm_accel_ = Eigen::Vector3d::Zero();
};

ImuStream SimulateImu(const ImuSimOptions& options, const Trajectory& trajectory, TimestampNs origin_ns,
                      uint64_t seed) {
  internal::Random rng(internal::DeriveSeed(seed, kImuStream));
  const double dt = 1.0 / options.rate_hz;
  const ImuNoise& noise = options.noise;
  const double gyro_sigma = options.add_noise ? noise.GyroSampleSigma(dt) : 0.0;
  const double accel_sigma = options.add_noise ? noise.AccelSampleSigma(dt) : 0.0;
  const double gyro_step = options.add_bias_random_walk ? noise.GyroBiasStepSigma(dt) : 0.0;
  const double accel_step = options.add_bias_random_walk ? noise.AccelBiasStepSigma(dt) : 0.0;
  auto normal3 = [&rng]() { return rng.Normal3(); };
  ImuErrorModel errors(options, seed);
  const bool add_errors = errors.enabled();

  ImuStream out;
  Eigen::Vector3d bg = options.bg0, ba = options.ba0;
  const TimestampNs begin_ns = origin_ns + SecondsToNs(trajectory.t_begin());
  const TimestampNs end_ns = origin_ns + SecondsToNs(trajectory.t_end());
  for (int64_t k = 0;; ++k) {
    const TimestampNs t_ns = begin_ns + SecondsToNs(static_cast<double>(k) * dt);
    if (t_ns > end_ns) break;
    const ImuSample ideal = trajectory.IdealImu(NsToSeconds(t_ns - origin_ns));
    io::ImuRecord record;
    record.t_ns = t_ns;
    record.gyro = ideal.gyro + bg + gyro_sigma * normal3();
    record.accel = ideal.accel + ba + accel_sigma * normal3();
    if (add_errors) errors.Apply(&record);
    out.records.push_back(record);
    out.bg.push_back(bg);
    out.ba.push_back(ba);
    bg += gyro_step * normal3();
    ba += accel_step * normal3();
  }
  return out;
}

/// The recorded samples within the trajectory's span, with their biases. The span must be covered
/// to within one sample period at each end, at the scenario's rate.
StatusOr<ImuStream> TakeRecordedImu(const RecordedImu& recorded, const ImuSimOptions& options,
                                    const Trajectory& trajectory, TimestampNs origin_ns) {
  const std::vector<io::ImuRecord>& r = recorded.records;
  const double period = 1.0 / options.rate_hz;
  const TimestampNs begin_ns = origin_ns + SecondsToNs(trajectory.t_begin());
  const TimestampNs end_ns = origin_ns + SecondsToNs(trajectory.t_end());
  auto stamp_s = [](TimestampNs t) { return std::to_string(NsToSeconds(t)); };
  if (r.size() < 2 || r.front().t_ns > begin_ns + SecondsToNs(period) || r.back().t_ns < end_ns - SecondsToNs(period)) {
    return Status::Error(
        "recorded IMU: covers " +
        (r.empty() ? std::string("nothing") : stamp_s(r.front().t_ns) + " to " + stamp_s(r.back().t_ns) + " s") +
        " but the rendered span is " + stamp_s(begin_ns) + " to " + stamp_s(end_ns) +
        " s (absolute stamps): a shorter --duration_s or another IMU file");
  }
  const double rate = static_cast<double>(r.size() - 1) / NsToSeconds(r.back().t_ns - r.front().t_ns);
  if (std::abs(rate - options.rate_hz) > 0.01 * options.rate_hz) {
    return Status::Error("recorded IMU: " + std::to_string(rate) + " Hz, but imu.rate_hz is " +
                         std::to_string(options.rate_hz));
  }
  ImuStream out;
  for (const io::ImuRecord& record : r) {
    if (record.t_ns < begin_ns || record.t_ns > end_ns) continue;
    Eigen::Vector3d bg, ba;
    recorded.BiasesAt(record.t_ns, &bg, &ba);
    out.records.push_back(record);
    out.bg.push_back(bg);
    out.ba.push_back(ba);
  }
  return out;
}

io::GroundTruthRecord MakeGroundTruth(const Trajectory& trajectory, double t, TimestampNs t_ns,
                                      const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  const TrajectoryState s = trajectory.Evaluate(t);
  io::GroundTruthRecord r;
  r.t_ns = t_ns;
  r.p_w_b = s.T_w_b.p();
  r.q_w_b = s.T_w_b.q();
  r.has_velocity_and_biases = true;
  r.v_w_b = s.v_w_b;
  r.bg = bg;
  r.ba = ba;
  return r;
}

/// Landmarks spread uniformly over the walls (density per m^2), and a random priority order.
void SampleLandmarks(const Scene& scene, const FeatureOptions& options, uint64_t seed, std::vector<Landmark>* landmarks,
                     std::vector<int64_t>* priority_order) {
  internal::Random rng(internal::DeriveSeed(seed, kLandmarkStream));
  for (int f = 0; f < Scene::kNumFaces; ++f) {
    const SceneFace& face = scene.face(f);
    const int64_t count = std::llround(options.landmarks_per_m2 * face.size_a * face.size_b);
    for (int64_t n = 0; n < count; ++n) {
      Landmark l;
      l.id = static_cast<int64_t>(landmarks->size());
      l.face = f;
      // Drawn b first, each in its own statement (see Random::Normal3).
      const double b = rng.Uniform() * face.size_b;
      const double a = rng.Uniform() * face.size_a;
      l.p_w = scene.FacePoint(f, a, b);
      landmarks->push_back(l);
    }
  }
  std::vector<double> priority(landmarks->size());
  for (double& p : priority) p = rng.Uniform();
  priority_order->resize(landmarks->size());
  std::iota(priority_order->begin(), priority_order->end(), 0);
  std::sort(priority_order->begin(), priority_order->end(),
            [&priority](int64_t a, int64_t b) { return priority[a] < priority[b]; });
}

void Observe(const CameraModel& model, const FeatureOptions& options, const std::vector<Landmark>& landmarks,
             const std::vector<int64_t>& priority_order, uint64_t noise_seed, FeatureFrame* frame) {
  internal::Random rng(noise_seed);
  const Pose T_c_w = frame->T_w_c.Inverse();
  for (const int64_t id : priority_order) {
    if (static_cast<int>(frame->obs.size()) >= options.max_per_frame) break;
    const Eigen::Vector3d p_c = T_c_w * landmarks[id].p_w;
    if (p_c.z() < options.min_depth_m) continue;
    Eigen::Vector2d uv;
    if (!model.Project(p_c, &uv) || !model.InImage(uv, options.border_px)) continue;
    FeatureObservation obs;
    obs.landmark_id = id;
    obs.uv_ideal = uv;
    obs.uv_noisy = uv + options.pixel_noise_sigma * rng.Normal2();
    frame->obs.push_back(obs);
  }
}

}  // namespace

const char* ToString(TrajectoryType type) {
  switch (type) {
    case TrajectoryType::kHuangCircle: return "huang_circle";
    case TrajectoryType::kRichRotation: return "rich_rotation";
    case TrajectoryType::kGroundTruth: return "groundtruth";
  }
  return "unknown";
}

StatusOr<TrajectoryType> TrajectoryTypeFromString(const std::string& name) {
  for (TrajectoryType t : {TrajectoryType::kHuangCircle, TrajectoryType::kRichRotation, TrajectoryType::kGroundTruth}) {
    if (name == ToString(t)) return t;
  }
  return Status::Error("unknown trajectory type '" + name + "' (expected huang_circle, rich_rotation or groundtruth)");
}

Status TrajectoryOptions::Validate() const {
  switch (type) {
    case TrajectoryType::kHuangCircle: return circle.Validate();
    case TrajectoryType::kRichRotation: return rich_rotation.Validate();
    case TrajectoryType::kGroundTruth:
      if (groundtruth_path.empty()) return Status::Error("trajectory.groundtruth.path: required for groundtruth");
      return spline.Validate();
  }
  return Status::Error("trajectory.type: unknown");
}

Status ImuSimOptions::Validate() const {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return Status::Error("imu.rate_hz: must be > 0");
  if (Status s = noise.Validate(); !s.ok()) return Status::Error("imu: " + s.message());
  if (!bg0.allFinite() || !ba0.allFinite()) return Status::Error("imu.initial biases: must be finite");
  auto non_negative = [](const Eigen::Vector3d& v) { return v.allFinite() && v.minCoeff() >= 0.0; };
  for (size_t m = 0; m < vibration.size(); ++m) {
    const VibrationMode& v = vibration[m];
    const std::string at = "imu.vibration[" + std::to_string(m) + "].";
    if (!(v.frequency_hz > 0.0 && v.frequency_hz < rate_hz / 2.0)) {
      return Status::Error(at + "frequency_hz: must be in (0, rate_hz / 2)");
    }
    if (!(v.bandwidth_hz > 0.0) || !std::isfinite(v.bandwidth_hz))
      return Status::Error(at + "bandwidth_hz: must be > 0");
    if (!non_negative(v.gyro_std) || !non_negative(v.accel_std))
      return Status::Error(at + "gyro_std, accel_std: must be >= 0");
  }
  const BiasInstability& b = bias_instability;
  if (!(b.correlation_time_s > 0.0) || !std::isfinite(b.correlation_time_s)) {
    return Status::Error("imu.bias_instability.correlation_time_s: must be > 0");
  }
  if (!non_negative(b.gyro_std) || !non_negative(b.accel_std)) {
    return Status::Error("imu.bias_instability.gyro_std, accel_std: must be >= 0");
  }
  return Status::Ok();
}

Status FeatureOptions::Validate() const {
  if (!(landmarks_per_m2 > 0.0) || !std::isfinite(landmarks_per_m2)) {
    return Status::Error("features.landmarks_per_m2: must be > 0");
  }
  if (max_per_frame < 1) return Status::Error("features.max_per_frame: must be >= 1");
  if (!(pixel_noise_sigma >= 0.0) || !std::isfinite(pixel_noise_sigma)) {
    return Status::Error("features.pixel_noise_sigma: must be >= 0");
  }
  if (!(border_px >= 0.0) || !std::isfinite(border_px)) return Status::Error("features.border_px: must be >= 0");
  if (!(min_depth_m > 0.0) || !std::isfinite(min_depth_m)) return Status::Error("features.min_depth_m: must be > 0");
  return Status::Ok();
}

namespace {

/// Everything a scenario holds besides its trajectory kind.
Status ValidateAllButTrajectory(const Scenario& scenario) {
  if (Status s = scenario.imu.Validate(); !s.ok()) return s;
  if (scenario.cameras.empty()) return Status::Error("cameras: at least one camera is required");
  for (size_t i = 0; i < scenario.cameras.size(); ++i) {
    const SimCamera& camera = scenario.cameras[i];
    if (Status s = ValidateCamera(camera, static_cast<int>(i)); !s.ok()) return s;
    if (std::abs(camera.calibration.td) > scenario.camera_margin_s) {
      return CameraError(static_cast<int>(i), "td: |td| must not exceed camera_margin_s (" +
                                                  std::to_string(scenario.camera_margin_s) + " s)");
    }
  }
  if (Status s = scenario.scene.Validate(); !s.ok()) return s;
  if (Status s = scenario.render.Validate(); !s.ok()) return s;
  if (Status s = scenario.features.Validate(); !s.ok()) return s;
  if (!(scenario.camera_margin_s >= 0.0) || !std::isfinite(scenario.camera_margin_s)) {
    return Status::Error("camera_margin_s: must be >= 0");
  }
  return Status::Ok();
}

}  // namespace

Status Scenario::Validate() const {
  if (Status s = trajectory.Validate(); !s.ok()) return s;
  return ValidateAllButTrajectory(*this);
}

SimCamera EurocCam0() {
  SimCamera c;
  c.calibration.name = "cam0";
  c.calibration.model = CameraModelType::kPinholeRadtan;
  c.calibration.width = 752;
  c.calibration.height = 480;
  c.calibration.params.resize(8);
  c.calibration.params << 458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05;
  Eigen::Matrix4d T;
  T << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,  //
      0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,       //
      -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,   //
      0.0, 0.0, 0.0, 1.0;
  c.calibration.T_b_c = Pose(Eigen::Matrix3d(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>()));
  c.calibration.rate_hz = 20.0;
  return c;
}

SimCamera EurocCam1() {
  SimCamera c = EurocCam0();
  c.calibration.name = "cam1";
  c.calibration.params << 457.587, 456.134, 379.999, 255.238, -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05;
  Eigen::Matrix4d T;
  T << 0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,  //
      0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,     //
      -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038,   //
      0.0, 0.0, 0.0, 1.0;
  c.calibration.T_b_c = Pose(Eigen::Matrix3d(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>()));
  return c;
}

Scenario HuangCircleScenario(double td_s, uint64_t seed) {
  Scenario s;
  s.trajectory.type = TrajectoryType::kHuangCircle;
  s.imu.rate_hz = 200.0;
  s.imu.noise.gyro_noise_density = 0.00017;
  s.imu.noise.accel_noise_density = 0.002;
  s.imu.noise.gyro_random_walk = 0.00002;
  s.imu.noise.accel_random_walk = 0.003;
  s.imu.bg0 = Eigen::Vector3d(-0.0023, 0.0249, 0.0817);
  s.imu.ba0 = Eigen::Vector3d(-0.0236, 0.1210, 0.0748);
  SimCamera cam;
  cam.calibration.name = "cam0";
  cam.calibration.model = CameraModelType::kPinholeRadtan;
  cam.calibration.width = 640;
  cam.calibration.height = 640;
  cam.calibration.params.resize(8);
  cam.calibration.params << 460.0, 460.0, 255.0, 255.0, 0.0, 0.0, 0.0, 0.0;
  cam.calibration.T_b_c =
      Pose(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())), Eigen::Vector3d(0.1, 0.04, 0.03));
  cam.calibration.rate_hz = 20.0;
  cam.calibration.td = td_s;
  s.cameras.push_back(cam);
  s.scene.kind = SceneKind::kRoom;
  s.seed = seed;
  return s;
}

Scenario EurocRoomScenario(const std::string& groundtruth_path, double td_s, uint64_t seed) {
  Scenario s;
  s.trajectory.type = TrajectoryType::kGroundTruth;
  s.trajectory.groundtruth_path = groundtruth_path;
  s.imu.bg0 = Eigen::Vector3d(-0.0023, 0.0249, 0.0817);
  s.imu.ba0 = Eigen::Vector3d(-0.0236, 0.1210, 0.0748);
  SimCamera cam = EurocCam0();
  cam.calibration.td = td_s;
  s.cameras.push_back(cam);
  s.scene.kind = SceneKind::kRoom;
  s.seed = seed;
  return s;
}

void RecordedImu::BiasesAt(TimestampNs t_ns, Eigen::Vector3d* bg, Eigen::Vector3d* ba) const {
  if (biases.empty()) {
    bg->setZero();
    ba->setZero();
    return;
  }
  const auto after = std::upper_bound(biases.begin(), biases.end(), t_ns,
                                      [](TimestampNs t, const io::GroundTruthRecord& r) { return t < r.t_ns; });
  if (after == biases.begin() || after == biases.end()) {
    const io::GroundTruthRecord& end = after == biases.begin() ? biases.front() : biases.back();
    *bg = end.bg;
    *ba = end.ba;
    return;
  }
  const io::GroundTruthRecord& a = *(after - 1);
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(after->t_ns - a.t_ns);
  *bg = (1.0 - alpha) * a.bg + alpha * after->bg;
  *ba = (1.0 - alpha) * a.ba + alpha * after->ba;
}

std::vector<ImuSample> SimulatedSequence::ImuSamples() const {
  std::vector<ImuSample> samples(imu.size());
  for (size_t k = 0; k < imu.size(); ++k) {
    samples[k].t = ToSeconds(imu[k].t_ns);
    samples[k].gyro = imu[k].gyro;
    samples[k].accel = imu[k].accel;
  }
  return samples;
}

std::vector<const FeatureFrame*> SimulatedSequence::CameraFrames(int camera) const {
  std::vector<const FeatureFrame*> out;
  for (const FeatureFrame& f : frames) {
    if (f.camera == camera) out.push_back(&f);
  }
  return out;
}

StatusOr<SimulatedSequence> SimulateFeatures(const Scenario& scenario) {
  if (Status s = scenario.Validate(); !s.ok()) return s;
  TimestampNs origin_ns = scenario.time_origin_ns;
  StatusOr<std::unique_ptr<Trajectory>> trajectory = MakeTrajectory(scenario.trajectory, &origin_ns);
  if (!trajectory.ok()) return trajectory.status();
  Scenario with_origin = scenario;
  with_origin.time_origin_ns = origin_ns;
  return SimulateFeatures(with_origin, std::shared_ptr<const Trajectory>(std::move(trajectory).value()));
}

StatusOr<SimulatedSequence> SimulateFeatures(const Scenario& scenario, std::shared_ptr<const Trajectory> trajectory,
                                             const RecordedImu* recorded_imu) {
  if (trajectory == nullptr) return Status::Error("trajectory: null");
  if (Status s = ValidateAllButTrajectory(scenario); !s.ok()) return s;
  SimulatedSequence seq;
  seq.seed = scenario.seed;
  seq.time_origin_ns = scenario.time_origin_ns;
  seq.trajectory = std::move(trajectory);
  const Trajectory& traj = *seq.trajectory;
  if (traj.duration() <= 2.0 * scenario.camera_margin_s) {
    return Status::Error("trajectory: " + std::to_string(traj.duration()) +
                         " s is too short for camera_margin_s = " + std::to_string(scenario.camera_margin_s));
  }
  StatusOr<Scene> scene =
      Scene::FitToTrajectory(scenario.scene, traj, internal::DeriveSeed(scenario.seed, kSceneStream));
  if (!scene.ok()) return scene.status();
  seq.scene = std::make_shared<const Scene>(std::move(scene).value());

  seq.truth.imu.noise = scenario.imu.noise;
  seq.truth.imu.rate_hz = scenario.imu.rate_hz;
  ImuStream imu;
  if (recorded_imu != nullptr) {
    StatusOr<ImuStream> taken = TakeRecordedImu(*recorded_imu, scenario.imu, traj, seq.time_origin_ns);
    if (!taken.ok()) return taken.status();
    imu = std::move(taken).value();
  } else {
    imu = SimulateImu(scenario.imu, traj, seq.time_origin_ns, scenario.seed);
  }
  seq.bg0 = imu.bg.front();
  seq.ba0 = imu.ba.front();
  seq.imu = imu.records;

  std::vector<int64_t> priority_order;
  SampleLandmarks(*seq.scene, scenario.features, scenario.seed, &seq.landmarks, &priority_order);

  const double first_exposure = traj.t_begin() + scenario.camera_margin_s;
  const double last_exposure = traj.t_end() - scenario.camera_margin_s;
  for (size_t c = 0; c < scenario.cameras.size(); ++c) {
    const SimCamera& camera = scenario.cameras[c];
    seq.truth.cameras.push_back(camera.calibration);
    const std::unique_ptr<CameraModel> model = camera.calibration.MakeModel().value();
    const double td = camera.calibration.td;
    const double rate = camera.calibration.rate_hz;
    // Camera-clock stamp grid phase + k / rate; exposure = stamp + td.
    const int64_t k_begin = static_cast<int64_t>(std::ceil((first_exposure - td - camera.phase_s) * rate));
    int index = 0;
    for (int64_t k = k_begin;; ++k) {
      FeatureFrame frame;
      frame.camera = static_cast<int>(c);
      frame.t_ns = seq.time_origin_ns + SecondsToNs(camera.phase_s) + SecondsToNs(static_cast<double>(k) / rate);
      frame.t_exposure = CameraToImuTime(seq.ToSeconds(frame.t_ns), td);
      if (frame.t_exposure < first_exposure) continue;
      if (frame.t_exposure > last_exposure) break;
      frame.index = index++;
      frame.T_w_c = traj.T_w_b(frame.t_exposure) * camera.calibration.T_b_c;
      const uint64_t noise_seed = internal::DeriveSeed(scenario.seed, kFeatureNoiseStream, (c << 32) | frame.index);
      Observe(*model, scenario.features, seq.landmarks, priority_order, noise_seed, &frame);
      seq.frames.push_back(std::move(frame));
    }
  }
  std::stable_sort(seq.frames.begin(), seq.frames.end(), [](const FeatureFrame& a, const FeatureFrame& b) {
    return std::tie(a.t_ns, a.camera) < std::tie(b.t_ns, b.camera);
  });

  if (scenario.groundtruth_rate == GroundTruthRate::kImu) {
    for (size_t k = 0; k < imu.records.size(); ++k) {
      const TimestampNs t_ns = imu.records[k].t_ns;
      seq.groundtruth.push_back(MakeGroundTruth(traj, seq.ToSeconds(t_ns), t_ns, imu.bg[k], imu.ba[k]));
    }
  } else {
    for (const FeatureFrame* frame : seq.CameraFrames(0)) {
      // Biases of the IMU sample at or just before the exposure.
      const TimestampNs t_ns = seq.ToNs(frame->t_exposure);
      const auto after = std::upper_bound(imu.records.begin(), imu.records.end(), t_ns,
                                          [](TimestampNs t, const io::ImuRecord& r) { return t < r.t_ns; });
      const size_t k = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (after - imu.records.begin()) - 1));
      seq.groundtruth.push_back(MakeGroundTruth(traj, frame->t_exposure, t_ns, imu.bg[k], imu.ba[k]));
    }
  }
  return seq;
}

bool ProjectToFrame(const SimulatedSequence& sequence, const FeatureFrame& frame, const Eigen::Vector3d& p_w,
                    Eigen::Vector2d* uv) {
  StatusOr<std::unique_ptr<CameraModel>> model = sequence.truth.cameras.at(frame.camera).MakeModel();
  if (!model.ok()) return false;
  const Eigen::Vector3d p_c = frame.T_w_c.Inverse() * p_w;
  if (p_c.z() <= 0.0) return false;
  return (*model)->Project(p_c, uv) && (*model)->InImage(*uv);
}

bool BackProjectFromFrame(const SimulatedSequence& sequence, const FeatureFrame& frame, const Eigen::Vector2d& uv,
                          Eigen::Vector3d* p_w) {
  StatusOr<std::unique_ptr<CameraModel>> model = sequence.truth.cameras.at(frame.camera).MakeModel();
  Eigen::Vector3d bearing;
  if (!model.ok() || !(*model)->Unproject(uv, &bearing)) return false;
  return sequence.scene->Intersect(frame.T_w_c.p(), frame.T_w_c.q() * bearing, p_w);
}

StatusOr<FrameRenderer> FrameRenderer::Create(const SimulatedSequence& sequence, const RenderOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  if (sequence.scene == nullptr) return Status::Error("FrameRenderer: the sequence has no scene");
  FrameRenderer r;
  r.scene_ = sequence.scene;
  r.seed_ = sequence.seed;
  r.options_ = options;
  for (const CameraCalibration& camera : sequence.truth.cameras) {
    StatusOr<Renderer> renderer = Renderer::Create(camera);
    if (!renderer.ok()) return renderer.status();
    r.renderers_.push_back(std::move(renderer).value());
  }
  return r;
}

void FrameRenderer::Render(const FeatureFrame& frame, cv::Mat* image) const {
  CHECK(frame.camera >= 0 && frame.camera < static_cast<int>(renderers_.size())) << "camera " << frame.camera;
  const double gain =
      1.0 + options_.exposure_amplitude * std::sin(2.0 * M_PI * frame.t_exposure / options_.exposure_period_s);
  renderers_[frame.camera].Render(*scene_, frame.T_w_c, image, gain);
  if (options_.blur_sigma_px > 0.0) cv::GaussianBlur(*image, *image, cv::Size(0, 0), options_.blur_sigma_px);
  if (options_.pixel_noise_sigma > 0.0) {
    internal::Random rng(internal::DeriveSeed(
        seed_, kPixelNoiseStream, (static_cast<uint64_t>(frame.camera) << 32) | static_cast<uint64_t>(frame.index)));
    for (int v = 0; v < image->rows; ++v) {
      uint8_t* row = image->ptr<uint8_t>(v);
      for (int u = 0; u < image->cols; ++u) {
        const double value = row[u] + options_.pixel_noise_sigma * rng.Normal() + 0.5;
        row[u] = static_cast<uint8_t>(std::clamp(value, 0.0, 255.0));
      }
    }
  }
}

}  // namespace vio::sim
