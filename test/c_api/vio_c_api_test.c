/* The C API used from C (compiled as C99): errors with codes and messages, a runtime created from
 * a YAML file and from YAML text, images with a row stride, IMU, callbacks, health, stop, destroy.
 * Arguments: the options YAML file (configs/euroc_mono.yaml) and a scratch folder. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vio/c/vio.h"

static int failures = 0;
static int checks = 0;

#define CHECK(cond)                                                      \
  do {                                                                   \
    ++checks;                                                            \
    if (!(cond)) {                                                       \
      ++failures;                                                        \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                    \
  } while (0)

typedef struct counts {
  int frames;
  int states;
  int health_changes;
  double last_t_cam;
  int frames_in_order;
} counts;

static void on_state(const vio_state* state, void* user) {
  (void)state;
  ((counts*)user)->states++;
}

static void on_frame(const vio_frame* frame, void* user) {
  counts* c = (counts*)user;
  if (c->frames > 0 && !(frame->t_cam > c->last_t_cam)) c->frames_in_order = 0;
  c->last_t_cam = frame->t_cam;
  c->frames++;
}

static void on_health(const vio_health* health, void* user) {
  (void)health;
  ((counts*)user)->health_changes++;
}

/* EuRoC's cam0 sensor.yaml (V1_01), written where the test may write. */
static int write_camera_yaml(const char* path) {
  FILE* f = fopen(path, "w");
  if (f == NULL) return 0;
  fputs(
      "%YAML:1.0\n"
      "sensor_type: camera\n"
      "comment: VI-Sensor cam0 (MT9M034)\n"
      "T_BS:\n"
      "  cols: 4\n"
      "  rows: 4\n"
      "  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
      "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
      "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
      "         0.0, 0.0, 0.0, 1.0]\n"
      "rate_hz: 20\n"
      "resolution: [752, 480]\n"
      "camera_model: pinhole\n"
      "intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
      "distortion_model: radial-tangential\n"
      "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n",
      f);
  return fclose(f) == 0;
}

/* A textured image (blocks of pseudo-random grey) with `stride` bytes per row. */
static unsigned char* make_image(int width, int height, size_t stride) {
  unsigned char* pixels = (unsigned char*)malloc(stride * (size_t)height);
  unsigned int seed = 12345u;
  int r, c;
  for (r = 0; r < height; ++r) {
    for (c = 0; c < (int)stride; ++c) {
      const unsigned int block = (unsigned int)((r / 8) * 1000 + (c / 8));
      seed = block * 2654435761u;
      pixels[(size_t)r * stride + (size_t)c] = (unsigned char)(c < width ? (seed >> 24) : 0);
    }
  }
  return pixels;
}

static void test_errors(const char* camera_yaml) {
  vio_config config;
  vio_runtime* vio = (vio_runtime*)1;
  vio_config_init(&config);
  /* No camera. */
  CHECK(vio_create(&config, &vio) == VIO_INVALID_ARGUMENT);
  CHECK(vio == NULL);
  CHECK(strstr(vio_last_error(), "camera_yaml_path") != NULL);
  /* An unknown key in the YAML text: named in the message. */
  config.camera_yaml_path = camera_yaml;
  config.options_yaml = "frontend:\n  no_such_key: 3\n";
  CHECK(vio_create(&config, &vio) == VIO_INVALID_ARGUMENT);
  CHECK(strstr(vio_last_error(), "no_such_key") != NULL);
  /* Broken YAML. */
  config.options_yaml = "frontend: [\n";
  CHECK(vio_create(&config, &vio) == VIO_INVALID_ARGUMENT);
  CHECK(strlen(vio_last_error()) > 0);
  /* A missing file. */
  config.options_yaml = NULL;
  config.options_yaml_path = "/nonexistent/options.yaml";
  CHECK(vio_create(&config, &vio) == VIO_INVALID_ARGUMENT);
  CHECK(strstr(vio_last_error(), "/nonexistent/options.yaml") != NULL);
  /* Valid YAML text. */
  config.options_yaml_path = NULL;
  config.options_yaml = "frontend:\n  max_features: 120\n";
  CHECK(vio_create(&config, &vio) == VIO_OK);
  CHECK(vio != NULL);
  CHECK(vio_push_imu(NULL, 0.0, NULL, NULL) == VIO_INVALID_ARGUMENT);
  vio_destroy(vio);
  vio_destroy(NULL);
}

static void test_run(const char* options_yaml_path, const char* camera_yaml) {
  const int width = 752, height = 480;
  const size_t stride = 800; /* padded rows */
  const double gyro[3] = {0.0, 0.0, 0.0};
  const double accel[3] = {0.0, 0.0, 9.81};
  const int imu_per_frame = 10, frames = 30;
  unsigned char* pixels = make_image(width, height, stride);
  vio_config config;
  vio_runtime* vio = NULL;
  vio_health health;
  counts c;
  int i, k, images = 0;
  memset(&c, 0, sizeof(c));
  c.frames_in_order = 1;
  vio_config_init(&config);
  config.options_yaml_path = options_yaml_path;
  config.camera_yaml_path = camera_yaml;
  config.max_queued_images = 1000;
  CHECK(vio_create(&config, &vio) == VIO_OK);
  if (vio == NULL) {
    fprintf(stderr, "vio_create: %s\n", vio_last_error());
    free(pixels);
    return;
  }
  CHECK(vio_set_callbacks(vio, on_state, on_frame, on_health, &c) == VIO_OK);
  CHECK(vio_start(vio) == VIO_OK);
  CHECK(vio_set_callbacks(vio, NULL, NULL, NULL, NULL) == VIO_UNAVAILABLE);
  CHECK(vio_push_image(vio, 0.0, pixels, width, height, (size_t)width - 1) == VIO_INVALID_ARGUMENT);
  for (i = 0; i < frames; ++i) {
    for (k = 0; k < imu_per_frame; ++k) {
      const double t = (i * imu_per_frame + k) * 0.005;
      CHECK(vio_push_imu(vio, t, gyro, accel) == VIO_OK);
    }
    if (vio_push_image(vio, i * 0.05 + 0.001, pixels, width, height, stride) == VIO_OK) ++images;
  }
  CHECK(images == frames);
  CHECK(vio_get_health(vio, &health) == VIO_OK);
  CHECK(health.images_pushed == frames);
  CHECK(vio_stop(vio) == VIO_OK);
  CHECK(vio_push_imu(vio, 100.0, gyro, accel) == VIO_UNAVAILABLE);
  CHECK(strstr(vio_last_error(), "stopped") != NULL);
  CHECK(vio_get_health(vio, &health) == VIO_OK);
  /* Every image gave one frame output, in order; a static rig does not initialize. */
  CHECK(health.frames_out == frames);
  CHECK(c.frames == frames);
  CHECK(c.frames_in_order == 1);
  CHECK(c.states == 0);
  CHECK(health.stage == VIO_STAGE_INITIALIZING);
  CHECK(health.imu_pushed == frames * imu_per_frame);
  CHECK(health.images_dropped_queue_full == 0);
  CHECK(health.has_pose_covariance == 0);
  CHECK(health.worker_cpu_s > 0.0);
  CHECK(health.seconds_since_good_estimate < 0.0);
  vio_destroy(vio);
  free(pixels);
}

int main(int argc, char** argv) {
  char camera_yaml[4096];
  if (argc != 3) {
    fprintf(stderr, "usage: %s OPTIONS_YAML SCRATCH_DIR\n", argv[0]);
    return 2;
  }
  snprintf(camera_yaml, sizeof(camera_yaml), "%s/vio_c_api_test_cam0.yaml", argv[2]);
  if (!write_camera_yaml(camera_yaml)) {
    fprintf(stderr, "cannot write %s\n", camera_yaml);
    return 2;
  }
  test_errors(camera_yaml);
  test_run(argv[1], camera_yaml);
  printf("%d passed, %d failed\n", checks - failures, failures);
  return failures == 0 ? 0 : 1;
}
