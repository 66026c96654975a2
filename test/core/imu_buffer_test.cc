#include "vio/core/imu_buffer.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vio/core/preintegration.h"

namespace vio {
namespace {

using ::testing::HasSubstr;

/// Gyro and accel affine in time, so linear interpolation is exact: gyro = (1 + t, 2 - t, 3 t).
ImuSample AffineSample(double t) {
  ImuSample s;
  s.t = t;
  s.gyro = Eigen::Vector3d(1.0 + t, 2.0 - t, 3.0 * t);
  s.accel = Eigen::Vector3d(0.5 * t, -1.0, 9.81 + t);
  return s;
}

/// Samples every 5 ms (200 Hz, the simulator's rate) from 0 to `n - 1` steps.
ImuBuffer Uniform(int n, double dt = 0.005) {
  ImuBuffer buffer;
  for (int i = 0; i < n; ++i) CHECK(buffer.Add(AffineSample(i * dt)).ok());
  return buffer;
}

std::vector<double> Stamps(const std::vector<ImuSample>& samples) {
  std::vector<double> t;
  t.reserve(samples.size());
  for (const ImuSample& s : samples) t.push_back(s.t);
  return t;
}

TEST(ImuBufferTest, AddRejectsNonFiniteValuesNamingTheField) {
  ImuBuffer buffer;
  ImuSample s = AffineSample(1.0);
  s.gyro.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(buffer.Add(s).message(), HasSubstr("gyro is not finite"));
  s = AffineSample(1.0);
  s.accel.z() = std::numeric_limits<double>::infinity();
  EXPECT_THAT(buffer.Add(s).message(), HasSubstr("accel is not finite"));
  s = AffineSample(1.0);
  s.t = std::numeric_limits<double>::quiet_NaN();
  const Status nan_time = buffer.Add(s);
  EXPECT_EQ(nan_time.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(nan_time.message(), HasSubstr("time is not finite"));
  EXPECT_TRUE(buffer.empty());
}

TEST(ImuBufferTest, AddRejectsRepeatedAndEarlierStampsAndKeepsTheBuffer) {
  ImuBuffer buffer;
  ASSERT_TRUE(buffer.Add(AffineSample(1.0)).ok());
  const Status repeated = buffer.Add(AffineSample(1.0));
  EXPECT_FALSE(repeated.ok());
  EXPECT_THAT(repeated.message(), HasSubstr("not after the previous one (1.000000000 s)"));
  EXPECT_FALSE(buffer.Add(AffineSample(0.5)).ok());
  ASSERT_EQ(buffer.size(), 1u);
  EXPECT_TRUE(buffer.Add(AffineSample(1.0 + 1e-9)).ok());
  EXPECT_EQ(buffer.size(), 2u);
}

TEST(ImuBufferTest, FromSamplesNamesTheBadSample) {
  std::vector<ImuSample> samples = {AffineSample(0.0), AffineSample(0.1), AffineSample(0.05)};
  const StatusOr<ImuBuffer> buffer = ImuBuffer::FromSamples(samples);
  ASSERT_FALSE(buffer.ok());
  EXPECT_THAT(buffer.status().message(), HasSubstr("sample 2"));
}

TEST(ImuBufferTest, CoversIsInclusiveAtBothEnds) {
  const ImuBuffer buffer = Uniform(11);  // 0 .. 0.05 s
  EXPECT_TRUE(buffer.Covers(0.0));
  EXPECT_TRUE(buffer.Covers(buffer.back().t));
  EXPECT_TRUE(buffer.Covers(0.0123));
  EXPECT_FALSE(buffer.Covers(-1e-9));
  EXPECT_FALSE(buffer.Covers(buffer.back().t + 1e-9));
  EXPECT_FALSE(ImuBuffer().Covers(0.0));
}

TEST(ImuBufferTest, SliceBracketsTheSpan) {
  const ImuBuffer buffer = Uniform(11);
  // Between stamps: the sample before t0 to the sample after t1.
  EXPECT_EQ(Stamps(buffer.Slice(0.012, 0.021)), Stamps({buffer[2], buffer[3], buffer[4], buffer[5]}));
  // Clipped to the buffer.
  EXPECT_EQ(buffer.Slice(-1.0, 0.003).front().t, 0.0);
  EXPECT_EQ(buffer.Slice(0.047, 5.0).back().t, buffer.back().t);
  EXPECT_TRUE(ImuBuffer().Slice(0.0, 1.0).empty());
}

TEST(ImuBufferTest, SliceAtExactStampTiesStartsAtTheTiedSample) {
  const ImuBuffer buffer = Uniform(11);
  const double t0 = buffer[2].t, t1 = buffer[5].t;
  // A sample stamped exactly t0 starts the slice; one stamped exactly t1 ends it.
  EXPECT_EQ(Stamps(buffer.Slice(t0, t1)), Stamps({buffer[2], buffer[3], buffer[4], buffer[5]}));
  // A zero-length span at a stamp: that sample alone; between stamps: the two around it.
  EXPECT_EQ(Stamps(buffer.Slice(t0, t0)), Stamps({buffer[2]}));
  EXPECT_EQ(Stamps(buffer.Slice(t0 + 0.001, t0 + 0.001)), Stamps({buffer[2], buffer[3]}));
}

TEST(ImuBufferTest, PreintegrationIsIdenticalWithOrWithoutTheSampleBeforeATiedStart) {
  // gyro_alignment.cc sliced from the last sample strictly before t0 (one earlier at a tie):
  // preintegration must not see the difference, to the bit.
  const ImuBuffer buffer = Uniform(41);
  const double t0 = buffer[10].t, t1 = buffer[30].t + 0.0021;
  const std::vector<ImuSample> slice = buffer.Slice(t0, t1);
  ASSERT_EQ(slice.front().t, t0);
  std::vector<ImuSample> one_earlier = slice;
  one_earlier.insert(one_earlier.begin(), buffer[9]);
  const ImuNoise noise;
  const Eigen::Vector3d bg(0.01, -0.02, 0.03), ba(0.1, 0.0, -0.1);
  const StatusOr<ImuPreintegration> a = ImuPreintegration::Create(slice, t0, t1, noise, bg, ba);
  const StatusOr<ImuPreintegration> b = ImuPreintegration::Create(one_earlier, t0, t1, noise, bg, ba);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->delta_p(), b->delta_p());
  EXPECT_EQ(a->delta_v(), b->delta_v());
  EXPECT_EQ(a->delta_q().coeffs(), b->delta_q().coeffs());
  EXPECT_EQ(a->covariance(), b->covariance());
}

TEST(ImuBufferTest, AfterIsTheFirstSampleStampedLater) {
  const ImuBuffer buffer = Uniform(11);
  EXPECT_EQ(buffer.After(buffer[3].t)->t, buffer[4].t);  // a tie is not "after"
  EXPECT_EQ(buffer.After(0.0123)->t, buffer[3].t);
  EXPECT_EQ(buffer.After(-1.0)->t, buffer[0].t);
  EXPECT_TRUE(buffer.After(buffer.back().t) == buffer.end());
}

TEST(ImuBufferTest, SampleAtInterpolatesAgainstTheAnalyticValue) {
  const ImuBuffer buffer = Uniform(11);
  for (double t : {0.0, 0.0031, 0.0125, 0.049, buffer.back().t}) {
    const std::optional<ImuSample> s = buffer.SampleAt(t);
    ASSERT_TRUE(s.has_value()) << t;
    const ImuSample expected = AffineSample(t);
    EXPECT_EQ(s->t, t);
    EXPECT_TRUE(s->gyro.isApprox(expected.gyro, 1e-12)) << t << ": " << s->gyro.transpose();
    EXPECT_TRUE(s->accel.isApprox(expected.accel, 1e-12)) << t;
  }
  // At a stamp, the stored sample itself.
  EXPECT_EQ(buffer.SampleAt(buffer[4].t)->gyro, buffer[4].gyro);
  EXPECT_FALSE(buffer.SampleAt(-0.001).has_value());
  EXPECT_FALSE(buffer.SampleAt(1.0).has_value());
}

TEST(ImuBufferTest, LongestGapCountsAGapStraddlingTheSpanWhole) {
  ImuBuffer buffer;
  for (double t : {0.0, 0.005, 0.010, 0.060, 0.065, 0.070, 0.075}) ASSERT_TRUE(buffer.Add(AffineSample(t)).ok());
  EXPECT_NEAR(buffer.LongestGap(0.0, 0.010), 0.005, 1e-12);
  EXPECT_NEAR(buffer.LongestGap(0.0, 0.075), 0.050, 1e-12);
  // Both ends inside the gap: still the whole gap.
  EXPECT_NEAR(buffer.LongestGap(0.02, 0.03), 0.050, 1e-12);
  EXPECT_NEAR(buffer.LongestGap(0.065, 0.075), 0.005, 1e-12);
  EXPECT_EQ(ImuBuffer().LongestGap(0.0, 1.0), 0.0);
}

TEST(ImuBufferTest, IntegrateRotationMatchesAConstantRate) {
  // Constant rate w less bias: q_0_1 = Exp((w - bg) (t1 - t0)).
  const Eigen::Vector3d w(0.3, -0.2, 0.5), bg(0.01, 0.02, -0.03);
  ImuBuffer buffer;
  for (int i = 0; i <= 100; ++i) {
    ImuSample s;
    s.t = 0.005 * i;
    s.gyro = w;
    ASSERT_TRUE(buffer.Add(s).ok());
  }
  const double t0 = 0.0123, t1 = 0.3777;
  const std::optional<Eigen::Quaterniond> q = buffer.IntegrateRotation(t0, t1, bg);
  ASSERT_TRUE(q.has_value());
  const Eigen::Vector3d phi = (w - bg) * (t1 - t0);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
  EXPECT_LT(q->angularDistance(expected), 1e-12);
  EXPECT_FALSE(buffer.IntegrateRotation(t1, t0, bg).has_value());
  EXPECT_FALSE(buffer.IntegrateRotation(-0.001, t1, bg).has_value());
  EXPECT_FALSE(buffer.IntegrateRotation(t0, 0.6, bg).has_value());
}

TEST(ImuBufferTest, IntegrateRotationFollowsAVaryingRateAboutOneAxis) {
  // Rate about z growing linearly, w(t) = a t: angle = a (t1^2 - t0^2) / 2, exact for the midpoint
  // rule on a linear rate with interpolated ends.
  const double a = 2.0;
  ImuBuffer buffer;
  for (int i = 0; i <= 100; ++i) {
    ImuSample s;
    s.t = 0.005 * i;
    s.gyro = Eigen::Vector3d(0.0, 0.0, a * s.t);
    ASSERT_TRUE(buffer.Add(s).ok());
  }
  const double t0 = 0.1, t1 = 0.4321;
  const std::optional<Eigen::Quaterniond> q = buffer.IntegrateRotation(t0, t1, Eigen::Vector3d::Zero());
  ASSERT_TRUE(q.has_value());
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(0.5 * a * (t1 * t1 - t0 * t0), Eigen::Vector3d::UnitZ()));
  EXPECT_LT(q->angularDistance(expected), 1e-12);
}

TEST(ImuBufferTest, TrimBeforeKeepsTheSampleThatCoversTheTime) {
  ImuBuffer buffer = Uniform(11);
  buffer.TrimBefore(0.0123);  // between 0.010 and 0.015
  EXPECT_EQ(buffer.front().t, buffer.Slice(0.0123, 0.0123).front().t);
  EXPECT_DOUBLE_EQ(buffer.front().t, 0.010);
  EXPECT_TRUE(buffer.Covers(0.0123));
  buffer.TrimBefore(0.020);  // at a stamp: that sample stays first
  EXPECT_DOUBLE_EQ(buffer.front().t, 0.020);
  EXPECT_TRUE(buffer.Covers(0.020));
  buffer.TrimBefore(10.0);  // past the end: the newest sample stays
  ASSERT_EQ(buffer.size(), 1u);
  EXPECT_DOUBLE_EQ(buffer.front().t, 0.050);
}

TEST(ImuBufferTest, ImuNeededFromSubtractsTheTimeOffsetBoundsAndTheMargin) {
  EXPECT_DOUBLE_EQ(ImuNeededFrom(10.0, -0.05, 0.2), 10.0 - 0.05 - 0.2 - kImuRetentionMargin);
  EXPECT_DOUBLE_EQ(ImuNeededFrom(10.0, 0.05, 0.2), 10.0 - 0.05 - 0.2 - kImuRetentionMargin);
}

}  // namespace
}  // namespace vio
