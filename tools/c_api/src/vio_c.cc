// The C API over vio::Runtime (vio/c/vio.h): conversions to and from the C structs, errors as codes
// plus a per-thread message, and every C++ exception caught at the boundary.

#include "vio/c/vio.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vio/backend/runtime.h"
#include "vio/io/euroc.h"
#include "vio/io/options_pipeline.h"
#include "vio/io/yaml_util.h"

struct vio_runtime {
  std::unique_ptr<vio::Runtime> runtime;
};

namespace {

/// The calling thread's last error message (vio_last_error).
thread_local std::string last_error;

vio_status Fail(vio_status code, const std::string& message) {
  last_error = message;
  return code;
}

vio_status FromStatus(const vio::Status& status) {
  if (status.ok()) {
    last_error.clear();
    return VIO_OK;
  }
  switch (status.code()) {
    case vio::StatusCode::kOk: break;
    case vio::StatusCode::kInvalidArgument: return Fail(VIO_INVALID_ARGUMENT, status.message());
    case vio::StatusCode::kUnavailable: return Fail(VIO_UNAVAILABLE, status.message());
    case vio::StatusCode::kFailed: return Fail(VIO_FAILED, status.message());
  }
  return Fail(VIO_INTERNAL, status.message());
}

/// Runs `body` (returning a vio_status), turning any exception into VIO_INTERNAL.
template <typename Body>
vio_status Guarded(const char* function, Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    return Fail(VIO_INTERNAL, std::string(function) + ": " + e.what());
  } catch (...) {
    return Fail(VIO_INTERNAL, std::string(function) + ": unknown exception");
  }
}

void CopyQuaternion(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

void CopyVector(const Eigen::Vector3d& v, double out[3]) { std::copy(v.data(), v.data() + 3, out); }

vio_state ToC(const vio::PropagatedState& p) {
  vio_state s{};
  s.t_imu = p.t_imu;
  CopyQuaternion(p.state.q_w_b, s.q_w_b);
  CopyVector(p.state.p_w_b, s.p_w_b);
  CopyVector(p.state.v_w_b, s.v_w_b);
  return s;
}

vio_frame ToC(const vio::PipelineFrameOutput& o) {
  vio_frame f{};
  f.t_cam = o.t_cam;
  f.stage = static_cast<vio_frame_stage>(o.stage);
  f.num_features = o.num_features;
  f.has_estimate = o.estimate ? 1 : 0;
  if (o.estimate) {
    const vio::EstimatorFrameOutput& e = *o.estimate;
    f.t_imu = e.t_imu;
    CopyQuaternion(e.T_w_b.q(), f.q_w_b);
    CopyVector(e.T_w_b.p(), f.p_w_b);
    CopyVector(e.v_w_b, f.v_w_b);
    CopyVector(e.bg, f.bg);
    CopyVector(e.ba, f.ba);
    CopyQuaternion(e.camera0().T_b_c.q(), f.q_b_c);
    CopyVector(e.camera0().T_b_c.p(), f.p_b_c);
    f.td = e.camera0().td;
  }
  return f;
}

vio_health ToC(const vio::RuntimeHealth& h) {
  vio_health c{};
  c.stage = static_cast<vio_stage>(h.stage);
  c.seconds_since_good_estimate = h.seconds_since_good_estimate.value_or(-1.0);
  c.image_queue_depth = h.image_queue_depth;
  c.imu_queue_depth = h.imu_queue_depth;
  c.imu_pushed = h.counters.imu_pushed;
  c.imu_refused_queue_full = h.counters.imu_refused_queue_full;
  c.imu_refused_by_pipeline = h.counters.imu_refused_by_pipeline;
  c.images_pushed = h.counters.images_pushed;
  c.images_dropped_queue_full = h.counters.images_dropped_queue_full;
  c.images_dropped_realtime = h.counters.images_dropped_realtime;
  c.images_refused_by_pipeline = h.counters.images_refused_by_pipeline;
  c.frames_out = h.counters.frames_out;
  c.propagated_out = h.counters.propagated_out;
  c.resets = h.counters.resets;
  c.image_to_pose_median_ms = h.image_to_pose.median_ms;
  c.image_to_pose_p99_ms = h.image_to_pose.p99_ms;
  c.imu_to_propagated_median_ms = h.imu_to_propagated.median_ms;
  c.imu_to_propagated_p99_ms = h.imu_to_propagated.p99_ms;
  c.worker_cpu_s = h.worker_cpu_s;
  if (h.pose_covariance) {
    c.has_pose_covariance = 1;
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(c.pose_covariance) = *h.pose_covariance;
  }
  const size_t n = std::min(h.last_failure.size(), sizeof(c.last_failure) - 1);
  std::memcpy(c.last_failure, h.last_failure.data(), n);
  c.last_failure[n] = '\0';
  return c;
}

vio::StatusOr<vio::PipelineOptions> ReadOptions(const vio_config& config) {
  if (config.options_yaml != nullptr) {
    vio::StatusOr<YAML::Node> node = vio::io::ParseYamlString(config.options_yaml, "options_yaml");
    if (!node.ok()) return node.status();
    vio::PipelineOptions options;
    if (vio::Status s = vio::io::ReadPipelineOptions(vio::io::YamlReader(*node, "options_yaml"), &options); !s.ok())
      return s;
    return options;
  }
  return vio::io::LoadPipelineOptions(config.options_yaml_path != nullptr ? config.options_yaml_path : "");
}

vio::StatusOr<vio::PipelineSensors> ReadSensors(const vio_config& config) {
  if (config.camera_yaml_path == nullptr) return vio::Status::Error("vio_create: camera_yaml_path is required");
  vio::StatusOr<vio::CameraCalibration> camera = vio::io::ReadCameraSensorYaml(config.camera_yaml_path);
  if (!camera.ok()) return camera.status();
  vio::PipelineSensors sensors;
  sensors.cameras = {*camera};
  if (config.imu_yaml_path != nullptr) {
    vio::StatusOr<vio::ImuCalibration> imu = vio::io::ReadImuSensorYaml(config.imu_yaml_path);
    if (!imu.ok()) return imu.status();
    sensors.imu_noise = imu->noise;
  }
  return sensors;
}

}  // namespace

extern "C" {

void vio_config_init(vio_config* config) {
  if (config != nullptr) *config = vio_config{};
}

vio_status vio_create(const vio_config* config, vio_runtime** out) {
  return Guarded("vio_create", [&] {
    if (out == nullptr) return Fail(VIO_INVALID_ARGUMENT, "vio_create: out is NULL");
    *out = nullptr;
    if (config == nullptr) return Fail(VIO_INVALID_ARGUMENT, "vio_create: config is NULL");
    vio::StatusOr<vio::PipelineOptions> options = ReadOptions(*config);
    if (!options.ok()) return FromStatus(options.status());
    vio::StatusOr<vio::PipelineSensors> sensors = ReadSensors(*config);
    if (!sensors.ok()) return FromStatus(sensors.status());
    vio::RuntimeOptions runtime_options;
    if (config->max_queued_images != 0) runtime_options.max_queued_images = config->max_queued_images;
    if (config->max_queued_imu != 0) runtime_options.max_queued_imu = config->max_queued_imu;
    runtime_options.realtime = config->realtime != 0;
    vio::StatusOr<std::unique_ptr<vio::Runtime>> runtime = vio::Runtime::Create(*options, *sensors, runtime_options);
    if (!runtime.ok()) return FromStatus(runtime.status());
    *out = new vio_runtime{std::move(runtime).value()};
    return FromStatus(vio::Status::Ok());
  });
}

vio_status vio_set_callbacks(vio_runtime* vio, vio_state_callback on_state, vio_frame_callback on_frame,
                             vio_health_callback on_health, void* user) {
  return Guarded("vio_set_callbacks", [&] {
    if (vio == nullptr) return Fail(VIO_INVALID_ARGUMENT, "vio_set_callbacks: runtime is NULL");
    vio::RuntimeCallbacks callbacks;
    // Each callback catches nothing: a C callback cannot throw.
    if (on_state != nullptr) {
      callbacks.on_propagated = [on_state, user](const vio::PropagatedState& p) {
        const vio_state s = ToC(p);
        on_state(&s, user);
      };
    }
    if (on_frame != nullptr) {
      callbacks.on_frame = [on_frame, user](const vio::PipelineFrameOutput& o) {
        const vio_frame f = ToC(o);
        on_frame(&f, user);
      };
    }
    if (on_health != nullptr) {
      callbacks.on_health = [on_health, user](const vio::RuntimeHealth& h) {
        const vio_health c = ToC(h);
        on_health(&c, user);
      };
    }
    return FromStatus(vio->runtime->SetCallbacks(std::move(callbacks)));
  });
}

vio_status vio_start(vio_runtime* vio) {
  return Guarded("vio_start", [&] {
    if (vio == nullptr) return Fail(VIO_INVALID_ARGUMENT, "vio_start: runtime is NULL");
    return FromStatus(vio->runtime->Start());
  });
}

vio_status vio_push_imu(vio_runtime* vio, double t, const double gyro[3], const double accel[3]) {
  return Guarded("vio_push_imu", [&] {
    if (vio == nullptr || gyro == nullptr || accel == nullptr) {
      return Fail(VIO_INVALID_ARGUMENT, "vio_push_imu: runtime, gyro or accel is NULL");
    }
    vio::ImuSample sample;
    sample.t = t;
    sample.gyro = Eigen::Vector3d(gyro[0], gyro[1], gyro[2]);
    sample.accel = Eigen::Vector3d(accel[0], accel[1], accel[2]);
    return FromStatus(vio->runtime->PushImu(sample));
  });
}

vio_status vio_push_image(vio_runtime* vio, double t_cam, const uint8_t* pixels, int width, int height,
                          size_t stride_bytes) {
  return Guarded("vio_push_image", [&] {
    if (vio == nullptr || pixels == nullptr)
      return Fail(VIO_INVALID_ARGUMENT, "vio_push_image: runtime or pixels is NULL");
    if (width <= 0 || height <= 0 || stride_bytes < static_cast<size_t>(width)) {
      return Fail(VIO_INVALID_ARGUMENT, "vio_push_image: width " + std::to_string(width) + ", height " +
                                            std::to_string(height) + ", stride " + std::to_string(stride_bytes) +
                                            ": need width, height > 0 and stride >= width");
    }
    // A view of the caller's pixels; PushImage copies them before returning.
    const cv::Mat view(height, width, CV_8UC1, const_cast<uint8_t*>(pixels), stride_bytes);
    return FromStatus(vio->runtime->PushImage(t_cam, view));
  });
}

vio_status vio_get_health(const vio_runtime* vio, vio_health* out) {
  return Guarded("vio_get_health", [&] {
    if (vio == nullptr || out == nullptr) return Fail(VIO_INVALID_ARGUMENT, "vio_get_health: runtime or out is NULL");
    *out = ToC(vio->runtime->health());
    return FromStatus(vio::Status::Ok());
  });
}

vio_status vio_stop(vio_runtime* vio) {
  return Guarded("vio_stop", [&] {
    if (vio == nullptr) return Fail(VIO_INVALID_ARGUMENT, "vio_stop: runtime is NULL");
    vio->runtime->Stop();
    return FromStatus(vio::Status::Ok());
  });
}

void vio_destroy(vio_runtime* vio) {
  Guarded("vio_destroy", [&] {
    delete vio;
    return VIO_OK;
  });
}

const char* vio_last_error(void) { return last_error.c_str(); }

}  // extern "C"
