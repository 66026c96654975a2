#include "vio/core/imu.h"

#include <cmath>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vio {
namespace {

using ::testing::HasSubstr;

TEST(ImuNoiseTest, DiscreteSigmasFollowTheDensities) {
  ImuNoise noise;
  noise.gyro_noise_density = 2e-4;
  noise.gyro_random_walk = 3e-5;
  noise.accel_noise_density = 4e-3;
  noise.accel_random_walk = 5e-4;
  const double dt = 0.005;  // 200 Hz
  EXPECT_DOUBLE_EQ(noise.GyroSampleSigma(dt), 2e-4 * std::sqrt(200.0));
  EXPECT_DOUBLE_EQ(noise.AccelSampleSigma(dt), 4e-3 * std::sqrt(200.0));
  EXPECT_DOUBLE_EQ(noise.GyroBiasStepSigma(dt), 3e-5 * std::sqrt(dt));
  EXPECT_DOUBLE_EQ(noise.AccelBiasStepSigma(dt), 5e-4 * std::sqrt(dt));
  // Halving the interval: white noise grows by sqrt(2), bias steps shrink by sqrt(2).
  EXPECT_NEAR(noise.GyroSampleSigma(dt / 2.0) / noise.GyroSampleSigma(dt), std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(noise.AccelBiasStepSigma(dt) / noise.AccelBiasStepSigma(dt / 2.0), std::sqrt(2.0), 1e-14);
}

TEST(ImuNoiseTest, BiasRandomWalkVarianceGrowsLinearlyWithTime) {
  // Summing N bias steps of dt must give the variance of one step of N dt.
  const ImuNoise noise;
  const double dt = 0.005;
  const int steps = 200;
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, noise.GyroBiasStepSigma(dt));
  const int trials = 2000;
  double sum_squares = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    double bias = 0.0;
    for (int i = 0; i < steps; ++i) bias += normal(rng);
    sum_squares += bias * bias;
  }
  const double expected_sigma = noise.GyroBiasStepSigma(steps * dt);
  // 2000 trials: the sample standard deviation is within about 5% (3.2 sigma) of the truth.
  EXPECT_NEAR(std::sqrt(sum_squares / trials) / expected_sigma, 1.0, 0.05);
}

TEST(ImuNoiseTest, ValidateNamesTheBadField) {
  EXPECT_TRUE(ImuNoise().Validate().ok());
  const auto message_with = [](double ImuNoise::*field, double value) {
    ImuNoise noise;
    noise.*field = value;
    const Status status = noise.Validate();
    EXPECT_FALSE(status.ok());
    return status.message();
  };
  EXPECT_THAT(message_with(&ImuNoise::gyro_noise_density, 0.0), HasSubstr("gyro_noise_density"));
  EXPECT_THAT(message_with(&ImuNoise::gyro_random_walk, -1e-5), HasSubstr("gyro_random_walk"));
  EXPECT_THAT(message_with(&ImuNoise::accel_noise_density, std::numeric_limits<double>::quiet_NaN()),
              HasSubstr("accel_noise_density"));
  EXPECT_THAT(message_with(&ImuNoise::accel_random_walk, std::numeric_limits<double>::infinity()),
              HasSubstr("accel_random_walk"));
  EXPECT_THAT(message_with(&ImuNoise::accel_random_walk, -2.0), HasSubstr("got -2"));
}

TEST(InterpolateImuTest, IsLinearInTimeAndExactAtTheEnds) {
  ImuSample a;
  a.t = 10.0;
  a.gyro = Eigen::Vector3d(0.1, -0.2, 0.3);
  a.accel = Eigen::Vector3d(0.0, 0.5, 9.81);
  ImuSample b;
  b.t = 10.005;
  b.gyro = Eigen::Vector3d(0.3, 0.2, -0.1);
  b.accel = Eigen::Vector3d(1.0, -0.5, 9.0);

  const ImuSample at_a = InterpolateImu(a, b, a.t);
  EXPECT_EQ(at_a.t, a.t);
  EXPECT_EQ(at_a.gyro, a.gyro);
  EXPECT_EQ(at_a.accel, a.accel);
  const ImuSample at_b = InterpolateImu(a, b, b.t);
  EXPECT_LT((at_b.gyro - b.gyro).norm(), 1e-15);
  EXPECT_LT((at_b.accel - b.accel).norm(), 1e-15);

  const double t = 10.002;
  const ImuSample m = InterpolateImu(a, b, t);
  EXPECT_EQ(m.t, t);
  const double alpha = 0.4;
  EXPECT_LT((m.gyro - (a.gyro + alpha * (b.gyro - a.gyro))).norm(), 1e-12);
  EXPECT_LT((m.accel - (a.accel + alpha * (b.accel - a.accel))).norm(), 1e-12);
}

TEST(InterpolateImuDeathTest, OutOfRangeTimesAreBrokenInvariants) {
  // gtest's default "fast" style (fork, no re-exec; this program starts no thread): "threadsafe"
  // re-executes the binary, which qemu-user cannot do for an aarch64 one without binfmt_misc.
  ImuSample a;
  a.t = 1.0;
  ImuSample b;
  b.t = 2.0;
  EXPECT_DEATH(InterpolateImu(a, b, 2.5), "outside");
  EXPECT_DEATH(InterpolateImu(b, a, 1.5), "strictly increasing");
  EXPECT_DEATH(ImuNoise().GyroSampleSigma(0.0), "positive");
}

}  // namespace
}  // namespace vio
