// TUM / EuRoC trajectory files: exact stamps, round trips, format detection, error messages.

#include <cstdint>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_trajectory.h"
#include "test_util.h"
#include "vio/io/euroc.h"
#include "vio/io/trajectory.h"

namespace vio::io {
namespace {

using ::testing::HasSubstr;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TimestampNs ParseOk(const std::string& text) {
  const StatusOr<TimestampNs> t = ParseSecondsToNs(text);
  EXPECT_TRUE(t.ok()) << text << ": " << t.status().message();
  return t.ok() ? *t : -12345;
}

TEST(ParseSecondsToNs, ParsesDecimalAndScientificTextExactly) {
  EXPECT_EQ(ParseOk("1403715273.26214"), 1403715273262140000);
  // A double holds this stamp only to ~240 ns; the text is exact.
  EXPECT_EQ(ParseOk("1.403715278862139940e+09"), 1403715278862139940);
  EXPECT_EQ(ParseOk("12"), 12'000'000'000);
  EXPECT_EQ(ParseOk("+2."), 2'000'000'000);
  EXPECT_EQ(ParseOk(".5"), 500'000'000);
  EXPECT_EQ(ParseOk("-1.5"), -1'500'000'000);
  EXPECT_EQ(ParseOk("1e-9"), 1);
  EXPECT_EQ(ParseOk("1.5E3"), 1'500'000'000'000);
  EXPECT_EQ(ParseOk("0000.000000001000"), 1);
  EXPECT_EQ(ParseOk("0"), 0);
  EXPECT_EQ(ParseOk("0e999"), 0);
  EXPECT_EQ(ParseOk("9.2e9"), 9'200'000'000'000'000'000);
}

TEST(ParseSecondsToNs, RoundsHalfAwayFromZero) {
  EXPECT_EQ(ParseOk("0.0000000005"), 1);
  EXPECT_EQ(ParseOk("0.00000000049999"), 0);
  EXPECT_EQ(ParseOk("-0.0000000005"), -1);
  EXPECT_EQ(ParseOk("1.0000000015"), 1'000'000'002);
  EXPECT_EQ(ParseOk("5e-10"), 1);
  EXPECT_EQ(ParseOk("4e-10"), 0);
  EXPECT_EQ(ParseOk("1e-30"), 0);
}

TEST(ParseSecondsToNs, RejectsMalformedAndOutOfRangeText) {
  for (const char* bad : {"", "abc", "1.2.3", "1e", "1e+", "--1", "nan", "inf", "0x10", "1,5", " 1", "1s"}) {
    const StatusOr<TimestampNs> t = ParseSecondsToNs(bad);
    EXPECT_FALSE(t.ok()) << "'" << bad << "' parsed as " << (t.ok() ? *t : 0);
  }
  const StatusOr<TimestampNs> overflow = ParseSecondsToNs("9.3e9");
  ASSERT_FALSE(overflow.ok());
  EXPECT_THAT(overflow.status().message(), HasSubstr("out of range"));
  EXPECT_FALSE(ParseSecondsToNs("1e30").ok());
  EXPECT_FALSE(ParseSecondsToNs("9223372036.8547758075").ok());  // rounds up past INT64_MAX
  EXPECT_EQ(ParseOk("9223372036.854775807"), std::numeric_limits<std::int64_t>::max());
}

TEST(FormatNsAsSeconds, WritesNineExactFractionalDigitsThatParseBack) {
  EXPECT_EQ(FormatNsAsSeconds(1403715273262140000), "1403715273.262140000");
  EXPECT_EQ(FormatNsAsSeconds(0), "0.000000000");
  EXPECT_EQ(FormatNsAsSeconds(-1), "-0.000000001");
  EXPECT_EQ(FormatNsAsSeconds(std::numeric_limits<std::int64_t>::min()), "-9223372036.854775808");
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const auto t = static_cast<TimestampNs>(rng());
    EXPECT_EQ(ParseOk(FormatNsAsSeconds(t)), t);
  }
}

void ExpectSamePoses(const Trajectory& expected, const Trajectory& actual, double tolerance) {
  ASSERT_EQ(expected.size(), actual.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(expected[i].t_ns, actual[i].t_ns) << i;
    EXPECT_LE((expected[i].T_w_b.p() - actual[i].T_w_b.p()).norm(), tolerance) << i;
    EXPECT_LE((expected[i].T_w_b.q().coeffs() - actual[i].T_w_b.q().coeffs()).norm(), tolerance) << i;
  }
}

TEST(TrajectoryFiles, TumWriteReadRoundTripIsExact) {
  const std::string dir = test::MakeTempDir("tum_round_trip");
  const Trajectory trajectory = eval::testing::MakeLissajousTrajectory(200, 1403715273262140123);
  const std::string path = dir + "/trajectory.txt";
  ASSERT_TRUE(WriteTum(path, trajectory).ok());
  const StatusOr<TrajectoryFormat> format = DetectTrajectoryFormat(path);
  ASSERT_TRUE(format.ok());
  EXPECT_EQ(*format, TrajectoryFormat::kTum);
  const StatusOr<Trajectory> read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  // Shortest round-trip printing; only re-normalizing the quaternion may move the last bit.
  ExpectSamePoses(trajectory, *read, 1e-15);
}

TEST(TrajectoryFiles, EurocPoseColumnsRoundTrip) {
  const std::string dir = test::MakeTempDir("euroc_round_trip");
  const Trajectory trajectory = eval::testing::MakeLissajousTrajectory(200);
  const std::string path = dir + "/data.csv";
  ASSERT_TRUE(WriteEurocCsv(path, trajectory).ok());
  const StatusOr<TrajectoryFormat> format = DetectTrajectoryFormat(path);
  ASSERT_TRUE(format.ok());
  EXPECT_EQ(*format, TrajectoryFormat::kEurocCsv);
  const StatusOr<Trajectory> read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  ExpectSamePoses(trajectory, *read, 1e-15);
  const StatusOr<std::vector<GroundTruthRecord>> records = ReadGroundTruthCsv(path);
  ASSERT_TRUE(records.ok());
  EXPECT_FALSE(records->front().has_velocity_and_biases);
}

TEST(TrajectoryFiles, EurocWritesAllColumnsWhenStatesAreGiven) {
  const std::string dir = test::MakeTempDir("euroc_states");
  const Trajectory trajectory = eval::testing::MakeLissajousTrajectory(50);
  std::vector<VelocityAndBiases> states(trajectory.size());
  for (size_t i = 0; i < states.size(); ++i) {
    states[i].v_w_b = Eigen::Vector3d(0.1 * i, -0.2, 0.3);
    states[i].bg = Eigen::Vector3d(1e-3, 2e-3, -3e-3 * i);
    states[i].ba = Eigen::Vector3d(-0.05, 0.01 * i, 0.02);
  }
  const std::string path = dir + "/data.csv";
  ASSERT_TRUE(WriteEurocCsv(path, trajectory, states).ok());
  const StatusOr<std::vector<GroundTruthRecord>> records = ReadGroundTruthCsv(path);
  ASSERT_TRUE(records.ok()) << records.status().message();
  ASSERT_EQ(records->size(), trajectory.size());
  for (size_t i = 0; i < states.size(); ++i) {
    const GroundTruthRecord& r = (*records)[i];
    ASSERT_TRUE(r.has_velocity_and_biases);
    EXPECT_EQ(r.v_w_b, states[i].v_w_b);
    EXPECT_EQ(r.bg, states[i].bg);
    EXPECT_EQ(r.ba, states[i].ba);
  }
  const StatusOr<Trajectory> read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok());
  ExpectSamePoses(trajectory, *read, 1e-15);

  states.pop_back();
  const Status mismatch = WriteEurocCsv(path, trajectory, states);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_THAT(mismatch.message(), HasSubstr("49 velocity/bias states for 50 poses"));
}

TEST(TrajectoryFiles, WritersRefuseWhatReadersReject) {
  const std::string dir = test::MakeTempDir("refuse");
  Trajectory trajectory = eval::testing::MakeLissajousTrajectory(3);
  trajectory[2].t_ns = trajectory[1].t_ns;
  EXPECT_THAT(WriteTum(dir + "/a.txt", trajectory).message(), HasSubstr("pose 2: timestamp"));
  trajectory = eval::testing::MakeLissajousTrajectory(3);
  trajectory[1].T_w_b = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, std::nan(""), 0.0));
  EXPECT_THAT(WriteTum(dir + "/b.txt", trajectory).message(), HasSubstr("pose 1: not finite"));
}

struct MalformedCase {
  const char* text;
  const char* expected;  ///< After "<path>:"
};

TEST(TrajectoryFiles, MalformedTumNamesFileLineAndField) {
  const std::string dir = test::MakeTempDir("malformed_tum");
  const std::string good = "1.0 0 0 0 0 0 0 1\n";
  const MalformedCase cases[] = {
      {"# header\n1.0 0 0 0 0 0 0 1\n2.0 0 0\n", ":3: tz: missing (3 of 8 TUM columns)"},
      {"1.0 0 0 0 0 0 0 1\n\n2.0 0 0 0 0 x 0 1\n", ":3: qy: not a finite number: 'x'"},
      {"1.0 0 0 0 0 0 0 1\n2.0 0 nan 0 0 0 0 1\n", ":2: ty: not a finite number"},
      {"1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n", ":2: timestamp: stamp 1.000000000 is not after 1.000000000 (line 1)"},
      {"2.0 0 0 0 0 0 0 1\n1.5 0 0 0 0 0 0 1\n", ":2: timestamp: stamp 1.500000000 is not after"},
      {"1.0 0 0 0 0 0 0 2\n", ":1: qx qy qz qw: quaternion norm 2, expected 1"},
      {"1.0.0 0 0 0 0 0 0 1\n", ":1: timestamp: not a number: '1.0.0'"},
      {"# only a comment\n\n", ": no poses"},
  };
  for (size_t i = 0; i < std::size(cases); ++i) {
    const std::string path = dir + "/case" + std::to_string(i) + ".txt";
    WriteText(path, cases[i].text);
    const StatusOr<Trajectory> read = ReadTrajectory(path);
    ASSERT_FALSE(read.ok()) << cases[i].text;
    EXPECT_THAT(read.status().message(), HasSubstr(path + cases[i].expected)) << read.status().message();
  }
  WriteText(dir + "/good.txt", good);
  EXPECT_TRUE(ReadTrajectory(dir + "/good.txt").ok());
  EXPECT_THAT(ReadTrajectory(dir + "/missing.txt").status().message(), HasSubstr(dir + "/missing.txt"));
}

TEST(TrajectoryFiles, MalformedEurocNamesFileLineAndField) {
  const std::string dir = test::MakeTempDir("malformed_euroc");
  const std::string path = dir + "/data.csv";
  WriteText(path, "#timestamp,px,py,pz,qw,qx,qy,qz\n100,0,0,0,1,0,0,0\n200,0,zero,0,1,0,0,0\n");
  const StatusOr<Trajectory> read = ReadTrajectory(path);
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.status().message(), HasSubstr(path + ":3: py: not a number: 'zero'"));
  WriteText(path, "#timestamp,px,py,pz,qw,qx,qy,qz\n200,0,0,0,1,0,0,0\n100,0,0,0,1,0,0,0\n");
  EXPECT_THAT(ReadTrajectory(path).status().message(), HasSubstr(path + ":3: timestamp"));
}

TEST(TrajectoryFiles, TumExtraColumnsAreIgnored) {
  const std::string dir = test::MakeTempDir("tum_extra");
  const std::string path = dir + "/sim.txt";
  WriteText(path, "# t x y z qx qy qz qw P1 P2\n1.5 1 2 3 0 0 0 1 0 0\n2.5 4 5 6 0 0 1 0 0 0\n");
  const StatusOr<Trajectory> read = ReadTrajectory(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_EQ(read->size(), 2u);
  EXPECT_EQ((*read)[1].t_ns, 2'500'000'000);
  EXPECT_EQ((*read)[1].T_w_b.p(), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ((*read)[1].T_w_b.q().coeffs(), Eigen::Vector4d(0, 0, 1, 0));
}

TEST(TrajectoryFiles, ReadsTheSharedReferenceFiles) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const std::string dir = test::SharedDataDir();
  const StatusOr<Trajectory> gt = ReadTrajectory(dir + "/reference_estimates/V101_gt.txt");
  ASSERT_TRUE(gt.ok()) << gt.status().message();
  EXPECT_EQ(gt->size(), 2895u);
  EXPECT_EQ(gt->front().t_ns, 1403715273262140000);
  const StatusOr<Trajectory> estimate = ReadTrajectory(dir + "/reference_estimates/V101_openvins.txt");
  ASSERT_TRUE(estimate.ok()) << estimate.status().message();
  EXPECT_EQ(estimate->size(), 2776u);
  EXPECT_EQ(estimate->front().t_ns, 1403715278862139940);
  EXPECT_NEAR(estimate->front().T_w_b.p().z(), 9.410999999999999921e-02, 1e-17);

  const std::string csv = dir + "/euroc_micro/mav0/state_groundtruth_estimate0/data.csv";
  const StatusOr<TrajectoryFormat> format = DetectTrajectoryFormat(csv);
  ASSERT_TRUE(format.ok());
  EXPECT_EQ(*format, TrajectoryFormat::kEurocCsv);
  const StatusOr<Trajectory> gt_csv = ReadTrajectory(csv);
  ASSERT_TRUE(gt_csv.ok()) << gt_csv.status().message();
  EXPECT_EQ(gt_csv->size(), 2895u);
}

}  // namespace
}  // namespace vio::io
