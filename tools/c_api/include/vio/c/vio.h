/* The C API of vio: a vio::Runtime (the pipeline on a worker thread, bounded queues, callbacks and
 * a health report; vio/backend/runtime.h) for autopilot code and other languages.
 *
 *   vio_config config;
 *   vio_config_init(&config);
 *   config.options_yaml_path = "configs/euroc_mono.yaml";
 *   config.camera_yaml_path = "mav0/cam0/sensor.yaml";
 *   vio_runtime* vio = NULL;
 *   if (vio_create(&config, &vio) != VIO_OK) fprintf(stderr, "%s\n", vio_last_error());
 *   vio_set_callbacks(vio, on_state, on_frame, on_health, user);
 *   vio_start(vio);
 *   ... vio_push_imu(vio, t, gyro, accel); vio_push_image(vio, t_cam, pixels, w, h, stride); ...
 *   vio_destroy(vio);   (stops: processes what is queued, delivers every output, joins the worker)
 *
 * Every function returns a vio_status; on an error, vio_last_error() gives the message (per calling
 * thread, valid until that thread's next vio_ call). No C++ exception crosses this API.
 * Threads: vio_push_* and vio_get_health may be called from any thread; callbacks run on the
 * runtime's worker thread and must not call vio_stop or vio_destroy.
 * Units and frames: seconds; IMU body frame b, world w z up (gravity -z); quaternions Hamilton,
 * stored w, x, y, z; T_a_b maps points from b into a (p_w_b: origin of b in w). Camera time t_cam
 * and IMU time: an image stamped t_cam was taken at IMU time t_cam + td. */
#ifndef VIO_C_VIO_H_
#define VIO_C_VIO_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vio_status {
  VIO_OK = 0,
  VIO_INVALID_ARGUMENT = 1, /* bad input or configuration */
  VIO_UNAVAILABLE = 2,      /* not now: a full IMU queue, a stopped runtime, callbacks after start */
  VIO_FAILED = 3,           /* the estimation failed */
  VIO_INTERNAL = 4          /* an unexpected error inside (message says what) */
} vio_status;

/* Where the estimate stands (vio::RuntimeStage). */
typedef enum vio_stage {
  VIO_STAGE_INITIALIZING = 0,
  VIO_STAGE_TRACKING = 1,
  VIO_STAGE_RESET = 2,
  VIO_STAGE_LOST = 3
} vio_stage;

/* What happened to one frame (vio::PipelineStage). */
typedef enum vio_frame_stage {
  VIO_FRAME_INITIALIZING = 0,
  VIO_FRAME_TRACKING = 1,
  VIO_FRAME_RESET = 2,
  VIO_FRAME_REJECTED = 3
} vio_frame_stage;

typedef struct vio_runtime vio_runtime;

typedef struct vio_config {
  const char* options_yaml_path; /* PipelineOptions YAML (configs/euroc_mono.yaml layout), or NULL */
  const char* options_yaml;      /* the YAML text itself, or NULL; neither: the code defaults */
  const char* camera_yaml_path;  /* camera 0's sensor.yaml (EuRoC layout, T_BS = T_b_c); required */
  const char* imu_yaml_path;     /* imu0's sensor.yaml (noise densities), or NULL: the defaults */
  int max_queued_images;         /* 0: the default (4); the oldest image is dropped when full */
  int max_queued_imu;            /* 0: the default (2000); a full queue refuses the sample */
  int realtime;                  /* nonzero: skip an image when a newer one waits */
} vio_config;

/* The IMU-rate propagated state, stamped with its IMU sample's time. */
typedef struct vio_state {
  double t_imu;
  double q_w_b[4]; /* w, x, y, z */
  double p_w_b[3];
  double v_w_b[3];
} vio_state;

/* One frame's outcome; the estimate fields are valid when has_estimate. */
typedef struct vio_frame {
  double t_cam;
  vio_frame_stage stage;
  int num_features;
  int has_estimate;
  double t_imu; /* IMU time of the state: t_cam + td */
  double q_w_b[4];
  double p_w_b[3];
  double v_w_b[3];
  double bg[3];    /* gyro bias, rad/s */
  double ba[3];    /* accel bias, m/s^2 */
  double q_b_c[4]; /* camera 0's extrinsic and time offset */
  double p_b_c[3];
  double td; /* s */
} vio_frame;

typedef struct vio_health {
  vio_stage stage;
  double seconds_since_good_estimate; /* wall clock; < 0: none yet */
  int image_queue_depth;
  int imu_queue_depth;
  int64_t imu_pushed;
  int64_t imu_refused_queue_full;
  int64_t imu_refused_by_pipeline;
  int64_t images_pushed;
  int64_t images_dropped_queue_full;
  int64_t images_dropped_realtime;
  int64_t images_refused_by_pipeline;
  int64_t frames_out;
  int64_t propagated_out;
  int64_t resets;
  double image_to_pose_median_ms;
  double image_to_pose_p99_ms;
  double imu_to_propagated_median_ms;
  double imu_to_propagated_p99_ms;
  double worker_cpu_s;        /* processor time of the worker thread so far */
  int has_pose_covariance;    /* 0: the estimator gives none */
  double pose_covariance[36]; /* row-major 6x6, [dtheta, dp] */
  char last_failure[256];     /* truncated, NUL-terminated */
} vio_health;

typedef void (*vio_state_callback)(const vio_state* state, void* user);
typedef void (*vio_frame_callback)(const vio_frame* frame, void* user);
typedef void (*vio_health_callback)(const vio_health* health, void* user);

/* Zeroes *config: default options, no paths. */
void vio_config_init(vio_config* config);
/* Builds a runtime (not started); *out is NULL on an error. */
vio_status vio_create(const vio_config* config, vio_runtime** out);
/* Before vio_start only; any callback may be NULL; `user` is passed back to each. */
vio_status vio_set_callbacks(vio_runtime* vio, vio_state_callback on_state, vio_frame_callback on_frame,
                             vio_health_callback on_health, void* user);
vio_status vio_start(vio_runtime* vio);
/* One IMU sample: time (s, IMU clock, strictly increasing), gyro (rad/s) and accel (m/s^2) in b. */
vio_status vio_push_imu(vio_runtime* vio, double t, const double gyro[3], const double accel[3]);
/* An 8-bit grey image of camera 0 (row r starts at pixels + r * stride_bytes); copied. */
vio_status vio_push_image(vio_runtime* vio, double t_cam, const uint8_t* pixels, int width, int height,
                          size_t stride_bytes);
vio_status vio_get_health(const vio_runtime* vio, vio_health* out);
/* Processes what is queued, delivers every output and joins the worker; idempotent. */
vio_status vio_stop(vio_runtime* vio);
/* Stops and frees; NULL is allowed. */
void vio_destroy(vio_runtime* vio);
/* The message of this thread's last error ("" after a success). */
const char* vio_last_error(void);

#ifdef __cplusplus
}
#endif

#endif /* VIO_C_VIO_H_ */
