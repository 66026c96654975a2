#include "vio/io/euroc.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace vio::io {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr const char* kImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
    "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::string MicroRoot() { return test::SharedDataDir() + "/euroc_micro"; }

// ---------------------------------------------------------------------------------------------
// The real euroc_micro slice (numbers from /work/shared/data/README.md).

TEST(EurocReal, OpensMicroSliceWithCountsAndCalibration) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  auto dataset = EurocDataset::Open(MicroRoot());
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  ASSERT_EQ(dataset->num_cameras(), 2);
  EXPECT_EQ(dataset->imu().size(), 29120u);
  EXPECT_EQ(dataset->images(0).size(), 95u);
  EXPECT_EQ(dataset->images(1).size(), 95u);
  EXPECT_EQ(dataset->groundtruth().size(), 2895u);
  EXPECT_EQ(dataset->imu().front().t_ns, 1403715273262142976);
  EXPECT_EQ(dataset->imu().back().t_ns, 1403715418857143040);
  EXPECT_EQ(dataset->images(0).front().t_ns, 1403715273262142976);
  EXPECT_EQ(dataset->images(0).back().t_ns, 1403715277962142976);
  EXPECT_EQ(dataset->images(1).back().t_ns, 1403715277962142976);
  EXPECT_TRUE(fs::exists(dataset->images(1).back().path));
  EXPECT_EQ(dataset->images(1).back().camera, 1);
  EXPECT_NEAR(dataset->imu().front().gyro.y(), 0.017453292519943295, 0.0);
  EXPECT_NEAR(dataset->imu().front().accel.x(), 9.0874956666666655, 0.0);

  // The 4 listed cam1 rows without a PNG are dropped and reported, never silently.
  const ReadReport& report = dataset->report();
  EXPECT_EQ(report.rows_skipped, 4);
  ASSERT_EQ(report.problems.size(), 4u);
  EXPECT_THAT(report.problems[0],
              AllOf(HasSubstr("cam1/data.csv:97: filename: image file missing"), HasSubstr("1403715278012143104.png")));
  EXPECT_THAT(report.problems[3], HasSubstr("cam1/data.csv:100: filename"));

  const RigCalibration& calib = dataset->calibration();
  ASSERT_EQ(calib.cameras.size(), 2u);
  const CameraCalibration& cam0 = calib.cameras[0];
  EXPECT_EQ(cam0.name, "cam0");
  EXPECT_EQ(calib.cameras[1].name, "cam1");
  EXPECT_EQ(cam0.model, CameraModelType::kPinholeRadtan);
  EXPECT_EQ(cam0.width, 752);
  EXPECT_EQ(cam0.height, 480);
  EXPECT_EQ(cam0.rate_hz, 20.0);
  Eigen::VectorXd params(8);
  params << 458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05;
  EXPECT_EQ(cam0.params, params);
  Eigen::VectorXd params1(8);
  params1 << 457.587, 456.134, 379.999, 255.238, -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05;
  EXPECT_EQ(calib.cameras[1].params, params1);
  Eigen::Matrix3d R;
  R << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008, 0.0149672133247, 0.025715529948,
      -0.0257744366974, 0.00375618835797, 0.999660727178;
  EXPECT_LT((cam0.T_b_c.R() - R).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((cam0.T_b_c.p() - Eigen::Vector3d(-0.0216401454975, -0.064676986768, 0.00981073058949)).norm(), 1e-15);
  EXPECT_EQ(cam0.td, 0.0);

  EXPECT_EQ(calib.imu.rate_hz, 200.0);
  EXPECT_EQ(calib.imu.noise.gyro_noise_density, 1.6968e-04);
  EXPECT_EQ(calib.imu.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_EQ(calib.imu.noise.accel_noise_density, 2.0e-3);
  EXPECT_EQ(calib.imu.noise.accel_random_walk, 3.0e-3);

  const GroundTruthRecord& gt = dataset->groundtruth().front();
  EXPECT_TRUE(gt.has_velocity_and_biases);
  EXPECT_EQ(gt.p_w_b, Eigen::Vector3d(0.878895, 2.1834, 0.948427));
  EXPECT_NEAR(gt.q_w_b.w(), 0.069433, 1e-6);
  EXPECT_NEAR(gt.q_w_b.x(), -0.824237, 1e-6);
  EXPECT_NEAR(gt.q_w_b.norm(), 1.0, 1e-15);
  EXPECT_EQ(gt.ba, Eigen::Vector3d(-0.0180115, 0.0659796, 0.0309774));
}

TEST(EurocReal, OpensMav0DirectlyAndSelectedCameras) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  EurocOpenOptions options;
  options.cameras = {1};
  auto dataset = EurocDataset::Open(MicroRoot() + "/mav0", options);
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  ASSERT_EQ(dataset->num_cameras(), 1);
  EXPECT_EQ(dataset->calibration().cameras[0].name, "cam1");
  EXPECT_EQ(dataset->images(0).size(), 95u);
  EXPECT_EQ(dataset->images(0).front().camera, 0);
  EXPECT_THAT(dataset->images(0).front().path, HasSubstr("cam1/data/1403715273262142976.png"));

  options.cameras = {2};
  auto missing = EurocDataset::Open(MicroRoot(), options);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("cam2: camera folder not found"));
}

TEST(EurocReal, StreamMergesInTimeOrderImuFirstOnTies) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  auto dataset = EurocDataset::Open(MicroRoot());
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  EurocDataset::Stream stream = dataset->MakeStream();
  size_t imu_count = 0;
  size_t image_count[2] = {0, 0};
  TimestampNs last_t = std::numeric_limits<TimestampNs>::min();
  int last_rank = -1;  // 0 = IMU, 1 + camera for images, to check the order at equal stamps
  int ties_checked = 0;
  while (auto m = stream.Next()) {
    const bool is_imu = std::holds_alternative<ImuRecord>(*m);
    const TimestampNs t = is_imu ? std::get<ImuRecord>(*m).t_ns : std::get<ImageRecord>(*m).t_ns;
    const int rank = is_imu ? 0 : 1 + std::get<ImageRecord>(*m).camera;
    ASSERT_GE(t, last_t);
    if (t == last_t) {
      ASSERT_GT(rank, last_rank) << "at t = " << t;
      ++ties_checked;
    }
    if (is_imu) {
      ++imu_count;
    } else {
      ++image_count[std::get<ImageRecord>(*m).camera];
    }
    last_t = t;
    last_rank = rank;
  }
  EXPECT_EQ(imu_count, 29120u);
  EXPECT_EQ(image_count[0], 95u);
  EXPECT_EQ(image_count[1], 95u);
  // Every image shares its stamp with the other camera and, for most frames, with an IMU sample.
  EXPECT_GE(ties_checked, 95);
  EXPECT_FALSE(stream.Next().has_value());

  EurocDataset::Stream again = dataset->MakeStream();
  auto first = again.Next();
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(std::holds_alternative<ImuRecord>(*first));
  auto second = again.Next();
  ASSERT_TRUE(std::holds_alternative<ImageRecord>(*second));
  EXPECT_EQ(std::get<ImageRecord>(*second).camera, 0);
  EXPECT_EQ(std::get<ImageRecord>(*second).t_ns, 1403715273262142976);
}

TEST(EurocReal, ReadsSensorYamlWithOpenCvHeader) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  auto imu = ReadImuSensorYaml(MicroRoot() + "/mav0/imu0/sensor.yaml");
  ASSERT_TRUE(imu.ok()) << imu.status().message();
  EXPECT_EQ(imu->noise.gyro_noise_density, 1.6968e-04);
}

TEST(EurocReal, ReadsGroundTruthOfTheOnlineAlignmentSequence) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  auto dataset = EurocDataset::Open(test::SharedDataDir() + "/kimera_online_alignment");
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  EXPECT_EQ(dataset->num_cameras(), 0);
  EXPECT_EQ(dataset->imu().size(), 7999u);
  EXPECT_EQ(dataset->groundtruth().size(), 3340u);
  EXPECT_EQ(dataset->groundtruth().front().t_ns, 1403715524922140000);
  // That sequence has no imu0/sensor.yaml: defaults are used, and the report says so.
  EXPECT_THAT(dataset->report().problems.at(0), HasSubstr("imu0/sensor.yaml: missing"));
}

// ---------------------------------------------------------------------------------------------
// Broken files: every message names file, line and field.

class EurocBrokenFiles : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::MakeTempDir("euroc_broken"); }
  void TearDown() override { fs::remove_all(dir_); }

  /// IMU file with three good rows, then `row`, then one more good row.
  std::string ImuWith(const std::string& row) {
    std::string path = dir_ + "/imu.csv";
    WriteFile(path, std::string(kImuHeader) +
                        "1000,0.1,0.2,0.3,1,2,3\n"
                        "2000,0.1,0.2,0.3,1,2,3\n"
                        "3000,0.1,0.2,0.3,1,2,3\n" +
                        row + "\n" + "9000,0.1,0.2,0.3,1,2,3\n");
    return path;
  }

  std::string StrictImuError(const std::string& row) {
    auto imu = ReadImuCsv(ImuWith(row));
    EXPECT_FALSE(imu.ok()) << row;
    return imu.ok() ? "" : imu.status().message();
  }

  std::string dir_;
};

TEST_F(EurocBrokenFiles, ImuErrorsNameFileLineAndField) {
  const std::string file = dir_ + "/imu.csv:5: ";
  EXPECT_EQ(StrictImuError("4000,0.1,abc,0.3,1,2,3"), file + "w_RS_S_y [rad s^-1]: not a number: 'abc'");
  EXPECT_EQ(StrictImuError("4000,0.1,0.2,0.3,1,2,nan"), file + "a_RS_S_z [m s^-2]: not a finite number: 'nan'");
  EXPECT_EQ(StrictImuError("4000,0.1,0.2,0.3,-inf,2,3"), file + "a_RS_S_x [m s^-2]: not a finite number: '-inf'");
  EXPECT_EQ(StrictImuError("4000,0.1,0.2,0.3,1,2"), file + "columns: expected 7 columns, got 6");
  EXPECT_EQ(StrictImuError("4000,0.1,0.2,0.3,1,2,3,4"), file + "columns: expected 7 columns, got 8");
  EXPECT_EQ(StrictImuError("4e3,0.1,0.2,0.3,1,2,3"),
            file + "timestamp [ns]: not an integer nanosecond timestamp: '4e3'");
  EXPECT_EQ(StrictImuError("3000,0.1,0.2,0.3,1,2,3"),
            file + "timestamp [ns]: duplicate timestamp 3000 (also at line 4)");
  EXPECT_EQ(StrictImuError("2500,0.1,0.2,0.3,1,2,3"),
            file + "timestamp [ns]: timestamp 2500 is not after 3000 (line 4); stamps must increase strictly");
  EXPECT_EQ(StrictImuError("4000,0.1,0.2,,1,2,3"), file + "w_RS_S_z [rad s^-1]: not a number: ''");
}

TEST_F(EurocBrokenFiles, MissingFileIsNamed) {
  auto imu = ReadImuCsv(dir_ + "/absent.csv");
  ASSERT_FALSE(imu.ok());
  EXPECT_THAT(imu.status().message(), HasSubstr(dir_ + "/absent.csv: cannot open"));
  auto images = ReadImageCsv(dir_ + "/absent_cam.csv", dir_, 0);
  ASSERT_FALSE(images.ok());
  EXPECT_THAT(images.status().message(), HasSubstr("absent_cam.csv"));
  auto dataset = EurocDataset::Open(dir_);
  ASSERT_FALSE(dataset.ok());
  EXPECT_THAT(dataset.status().message(), HasSubstr("not an EuRoC dataset"));
}

TEST_F(EurocBrokenFiles, LenientModeSkipsAndCountsBadRows) {
  const std::string path = dir_ + "/imu.csv";
  WriteFile(path, std::string(kImuHeader) +
                      "1000,0.1,0.2,0.3,1,2,3\n"
                      "2000,0.1,x,0.3,1,2,3\n"      // not a number
                      "2000,0.1,0.2,0.3,1,2,3\n"    // fine: line 3 was skipped
                      "2000,0.1,0.2,0.3,1,2,3\n"    // duplicate
                      "1500,0.1,0.2,0.3,1,2,3\n"    // out of order
                      "3000,0.1,0.2,0.3,1,2\n"      // 6 columns
                      "4000,0.1,0.2,0.3,1,2,inf\n"  // not finite
                      "5000,0.1,0.2,0.3,1,2,3\n");
  ReadReport report;
  auto imu = ReadImuCsv(path, ReadMode::kLenient, &report);
  ASSERT_TRUE(imu.ok()) << imu.status().message();
  ASSERT_EQ(imu->size(), 3u);
  EXPECT_EQ((*imu)[1].t_ns, 2000);
  EXPECT_EQ((*imu)[2].t_ns, 5000);
  EXPECT_EQ(report.rows_read, 3);
  EXPECT_EQ(report.rows_skipped, 5);
  ASSERT_EQ(report.problems.size(), 5u);
  EXPECT_EQ(report.problems[0], path + ":3: w_RS_S_y [rad s^-1]: not a number: 'x'");
  EXPECT_THAT(report.problems[1], HasSubstr(path + ":5: timestamp [ns]: duplicate timestamp 2000"));
  EXPECT_THAT(report.problems[2], HasSubstr(path + ":6: timestamp [ns]: timestamp 1500 is not after 2000"));
  EXPECT_EQ(report.problems[3], path + ":7: columns: expected 7 columns, got 6");
  EXPECT_EQ(report.problems[4], path + ":8: a_RS_S_z [m s^-2]: not a finite number: 'inf'");

  // The same file in strict mode stops at the first bad row.
  auto strict = ReadImuCsv(path);
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.status().message(), report.problems[0]);
}

TEST_F(EurocBrokenFiles, WhitespaceCrlfAndCommentsAreTolerated) {
  const std::string path = dir_ + "/imu.csv";
  WriteFile(path, std::string("#timestamp,wx,wy,wz,ax,ay,az\r\n") + " 1000 , 0.1,0.2 ,0.3,\t1,2,3\r\n\r\n" +
                      "# a comment\r\n2000,0.1,0.2,0.3,1,2,+3.5\r\n");
  auto imu = ReadImuCsv(path);
  ASSERT_TRUE(imu.ok()) << imu.status().message();
  ASSERT_EQ(imu->size(), 2u);
  EXPECT_EQ((*imu)[0].t_ns, 1000);
  EXPECT_EQ((*imu)[0].gyro, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ((*imu)[1].accel, Eigen::Vector3d(1, 2, 3.5));
}

TEST_F(EurocBrokenFiles, ImuGapsAreReportedNotFatal) {
  const std::string path = dir_ + "/imu.csv";
  std::string text = kImuHeader;
  for (int i = 0; i < 10; ++i) {
    const long t = i < 5 ? i * 5'000'000L : (i + 5) * 5'000'000L;  // 30 ms gap before the 6th sample
    text += std::to_string(t) + ",0,0,0,0,0,9.81\n";
  }
  WriteFile(path, text);
  ReadReport report;
  auto imu = ReadImuCsv(path, ReadMode::kStrict, &report);
  ASSERT_TRUE(imu.ok()) << imu.status().message();
  EXPECT_EQ(imu->size(), 10u);
  EXPECT_EQ(report.rows_skipped, 0);
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_THAT(report.problems[0], HasSubstr(path + ":7: timestamp [ns]: IMU gap of 30 ms"));
  EXPECT_THAT(report.problems[0], HasSubstr("median period of 5 ms"));
}

TEST_F(EurocBrokenFiles, ImageStampJitterIsReportedNotADroppedFrame) {
  fs::create_directories(dir_ + "/cam0");
  const std::string path = dir_ + "/cam0/data.csv";
  std::string text = "#timestamp [ns],filename\n";
  for (int i = 0; i < 10; ++i) {
    long t = i * 50'000'000L;
    if (i == 4) t += 1'000'000L;   // 1 ms late: the intervals before and after it are off by +-1 ms
    if (i >= 7) t += 50'000'000L;  // a dropped frame before the 8th: a whole period, not jitter
    text += std::to_string(t) + "," + std::to_string(i) + ".png\n";
  }
  WriteFile(path, text);
  ReadReport report;
  auto images = ReadImageCsv(path, dir_, 0, ReadMode::kStrict, &report, /*check_files=*/false);
  ASSERT_TRUE(images.ok()) << images.status().message();
  EXPECT_EQ(images->size(), 10u);
  EXPECT_EQ(report.rows_skipped, 0);
  EXPECT_EQ(report.counts["cam0/stamp_jitter"], 2);
  ASSERT_EQ(report.problems.size(), 2u);
  EXPECT_THAT(report.problems[0], HasSubstr(path + ":6: timestamp [ns]: stamp interval of 51 ms"));
  EXPECT_THAT(report.problems[1], HasSubstr(path + ":7: timestamp [ns]: stamp interval of 49 ms"));
}

TEST_F(EurocBrokenFiles, ALastLineWithoutLineEndIsReportedAndRead) {
  fs::create_directories(dir_ + "/imu0");
  const std::string path = dir_ + "/imu0/data.csv";
  WriteFile(path, std::string(kImuHeader) + "1000,0,0,0,0,0,9.81\n2000,0,0,0,0,0,9.8");  // cut in "9.81"
  ReadReport report;
  auto imu = ReadImuCsv(path, ReadMode::kLenient, &report);
  ASSERT_TRUE(imu.ok()) << imu.status().message();
  EXPECT_EQ(imu->size(), 2u);  // it parses, so it is kept: a good file may end without a line end too
  EXPECT_EQ(report.rows_skipped, 0);
  EXPECT_EQ(report.counts["imu0/last_line_unterminated"], 1);
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_THAT(report.problems[0], HasSubstr(path + ":3: line end: the last line has no line end"));

  WriteFile(path, std::string(kImuHeader) + "1000,0,0,0,0,0,9.81\n2000,0,0,0,0,0,9.81\n");
  ReadReport whole;
  ASSERT_TRUE(ReadImuCsv(path, ReadMode::kLenient, &whole).ok());
  EXPECT_TRUE(whole.counts.empty());
}

TEST_F(EurocBrokenFiles, ImageCsvErrorsAndMissingFiles) {
  fs::create_directories(dir_ + "/data");
  WriteFile(dir_ + "/data/100.png", "png");
  WriteFile(dir_ + "/data/300.png", "png");
  const std::string csv = dir_ + "/data.csv";
  WriteFile(csv, "#timestamp [ns],filename\n100,100.png\n200,200.png\n300,300.png\n");
  ReadReport report;
  auto images = ReadImageCsv(csv, dir_ + "/data", 3, ReadMode::kStrict, &report);
  ASSERT_TRUE(images.ok()) << images.status().message();
  ASSERT_EQ(images->size(), 2u);
  EXPECT_EQ((*images)[1].t_ns, 300);
  EXPECT_EQ((*images)[1].camera, 3);
  EXPECT_EQ((*images)[1].path, dir_ + "/data/300.png");
  EXPECT_EQ(report.rows_read, 2);
  EXPECT_EQ(report.rows_skipped, 1);
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_EQ(report.problems[0], csv + ":3: filename: image file missing: " + dir_ + "/data/200.png");

  auto unchecked = ReadImageCsv(csv, dir_ + "/data", 0, ReadMode::kStrict, nullptr, /*check_files=*/false);
  ASSERT_TRUE(unchecked.ok());
  EXPECT_EQ(unchecked->size(), 3u);

  WriteFile(csv, "#timestamp [ns],filename\n100,100.png\n100,300.png\n");
  auto dup = ReadImageCsv(csv, dir_ + "/data", 0);
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.status().message(), csv + ":3: timestamp [ns]: duplicate timestamp 100 (also at line 2)");

  WriteFile(csv, "#timestamp [ns],filename\n100\n");
  auto short_row = ReadImageCsv(csv, dir_ + "/data", 0);
  ASSERT_FALSE(short_row.ok());
  EXPECT_EQ(short_row.status().message(), csv + ":2: columns: expected 2 columns, got 1");
}

TEST_F(EurocBrokenFiles, GroundTruthNamesColumnsFromItsHeader) {
  const std::string csv = dir_ + "/gt.csv";
  WriteFile(csv,
            "#time(ns),px,py,pz,qw,qx,qy,qz,vx,vy,vz,bwx,bwy,bwz,bax,bay,baz\n"
            "100,1,2,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n"
            "200,1,two,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  auto gt = ReadGroundTruthCsv(csv);
  ASSERT_FALSE(gt.ok());
  EXPECT_EQ(gt.status().message(), csv + ":3: py: not a number: 'two'");

  WriteFile(csv, "#timestamp, p_RS_R_x [m]\n100,1,2,3,0.5,0,0,0\n");  // header does not fit: EuRoC names
  gt = ReadGroundTruthCsv(csv);
  ASSERT_FALSE(gt.ok());
  EXPECT_EQ(gt.status().message(), csv + ":2: q_RS_w []: quaternion (w, x, y, z) has norm 0.5, expected 1");

  WriteFile(csv, "100,1,2,3,1,0,0,0\n200,1,2,3,0,1,0,0,1,2,3,4,5,6,7,8,9\n300,1,2,3\n");
  ReadReport report;
  gt = ReadGroundTruthCsv(csv, ReadMode::kLenient, &report);
  ASSERT_TRUE(gt.ok()) << gt.status().message();
  ASSERT_EQ(gt->size(), 2u);
  EXPECT_FALSE((*gt)[0].has_velocity_and_biases);
  EXPECT_TRUE((*gt)[1].has_velocity_and_biases);
  EXPECT_EQ((*gt)[1].ba, Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(report.rows_skipped, 1);
  EXPECT_EQ(report.problems.at(0), csv + ":3: columns: expected 17 or 8 columns, got 4");
}

// ---------------------------------------------------------------------------------------------
// sensor.yaml

constexpr const char* kCameraYaml =
    "%YAML:1.0\n"
    "sensor_type: camera\n"
    "comment: test\n"
    "T_BS:\n"
    "  cols: 4\n"
    "  rows: 4\n"
    "  data: [1, 0, 0, 0.1,\n"
    "         0, 1, 0, 0.2,\n"
    "         0, 0, 1, 0.3,\n"
    "         0, 0, 0, 1]\n"
    "rate_hz: 20\n"
    "resolution: [640, 480]\n"
    "camera_model: pinhole\n"
    "intrinsics: [400, 401, 320, 240]\n"
    "distortion_model: equidistant\n"
    "distortion_coefficients: [0.1, 0.01, 0.001, 0.0001]\n";

class EurocSensorYaml : public EurocBrokenFiles {
 protected:
  std::string CameraYamlWith(const std::string& from, const std::string& to) {
    std::string text = kCameraYaml;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    fs::create_directories(dir_ + "/cam0");
    std::string path = dir_ + "/cam0/sensor.yaml";
    WriteFile(path, text);
    return path;
  }
};

TEST_F(EurocSensorYaml, ReadsEquidistantCamera) {
  auto camera = ReadCameraSensorYaml(CameraYamlWith("comment: test", "comment: test"));
  ASSERT_TRUE(camera.ok()) << camera.status().message();
  EXPECT_EQ(camera->name, "cam0");
  EXPECT_EQ(camera->model, CameraModelType::kKannalaBrandt);
  EXPECT_EQ(camera->width, 640);
  EXPECT_EQ(camera->T_b_c.p(), Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(camera->params[7], 0.0001);
}

TEST_F(EurocSensorYaml, BadFieldsNameFileLineAndKey) {
  const std::string path = dir_ + "/cam0/sensor.yaml";
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"rate_hz: 20", "rate_hz: fast", path + ":11: rate_hz: expected a number, got 'fast'"},
      {"rate_hz: 20", "rate_hz: -1", path + ":11: rate_hz: must be > 0, got -1"},
      {"[640, 480]", "[640.5, 480]", path + ":12: resolution: expected [width, height] as two positive integers"},
      {"distortion_model: equidistant", "distortion_model: fisheye",
       path + ":15: distortion_model: unsupported distortion model 'fisheye' (supported: radial-tangential, "
              "equidistant)"},
      {"intrinsics: [400, 401, 320, 240]", "intrinsics: [400, 401, 320]",
       path + ":14: intrinsics: expected [fu, fv, cu, cv], got 3 numbers"},
      {"0, 0, 1, 0.3", "0, 0, 2, 0.3", path + ":4: T_BS: rotation part is not a rotation"},
      {"0, 0, 0, 1]", "0, 0, 0, 2]", path + ":4: T_BS: last row must be [0, 0, 0, 1]"},
      {"rows: 4", "rows: 3", path + ":4: T_BS: expected a 4x4 matrix, got 3x4"},
      {"comment: test", "comentt: test", path + ":3: comentt: unknown key"},
      {"sensor_type: camera", "sensor_type: imu", path + ":2: sensor_type: expected 'camera', got 'imu'"},
      {"camera_model: pinhole\n", "", path + ":2: camera_model: required key is missing"},
      {"[400, 401,", "[400, [401],", path + ":14: intrinsics: element 1: expected a number, got a list"},
      {"rate_hz: 20", "rate_hz: [20", path + ":"},  // syntax error
  };
  for (const Case& c : cases) {
    auto camera = ReadCameraSensorYaml(CameraYamlWith(c.from, c.to));
    ASSERT_FALSE(camera.ok()) << c.to;
    EXPECT_THAT(camera.status().message(), HasSubstr(c.expected)) << c.to;
  }
}

TEST_F(EurocSensorYaml, ImuYamlErrors) {
  const std::string path = dir_ + "/imu.yaml";
  WriteFile(path,
            "%YAML:1.0\nsensor_type: imu\ngyroscope_noise_density: 1e-4\ngyroscope_random_walk: 1e-5\n"
            "accelerometer_noise_density: 0\naccelerometer_random_walk: 1e-3\n");
  auto imu = ReadImuSensorYaml(path);
  ASSERT_FALSE(imu.ok());
  EXPECT_EQ(imu.status().message(), path + ":5: accelerometer_noise_density: must be > 0, got 0");

  WriteFile(path, "%YAML:1.0\n- just\n- a list\n");
  imu = ReadImuSensorYaml(path);
  ASSERT_FALSE(imu.ok());
  EXPECT_THAT(imu.status().message(), HasSubstr(path + ": expected a YAML mapping"));

  WriteFile(path, "%YAML:1.0\nsensor_type: imu\n  bad indent: [\n");
  imu = ReadImuSensorYaml(path);
  ASSERT_FALSE(imu.ok());
  EXPECT_THAT(imu.status().message(), HasSubstr(path + ":"));
  EXPECT_THAT(imu.status().message(), HasSubstr("YAML syntax error"));
}

// ---------------------------------------------------------------------------------------------
// Writers: write -> read gives identical values.

TEST_F(EurocBrokenFiles, WritersRoundTripExactly) {
  std::vector<ImuRecord> imu(3);
  for (int i = 0; i < 3; ++i) {
    imu[i].t_ns = 1403715273262142976 + int64_t{i} * 5'000'001;
    imu[i].gyro = Eigen::Vector3d(0.1 * i + 1e-17, -1.0 / 3.0, 1e-300);
    imu[i].accel = Eigen::Vector3d(9.80665, -2.0 / 7.0 * i, 123456.789);
  }
  ASSERT_TRUE(WriteImuCsv(dir_ + "/imu.csv", imu).ok());
  auto imu_back = ReadImuCsv(dir_ + "/imu.csv");
  ASSERT_TRUE(imu_back.ok()) << imu_back.status().message();
  ASSERT_EQ(imu_back->size(), imu.size());
  for (size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ((*imu_back)[i].t_ns, imu[i].t_ns);
    EXPECT_EQ((*imu_back)[i].gyro, imu[i].gyro);
    EXPECT_EQ((*imu_back)[i].accel, imu[i].accel);
  }

  std::vector<ImageRecord> images = {{0, 5, "/somewhere/else/5.png"}, {0, 1403715273262142976, "b.png"}};
  ASSERT_TRUE(WriteImageCsv(dir_ + "/cam.csv", images).ok());
  auto images_back = ReadImageCsv(dir_ + "/cam.csv", dir_ + "/data", 0, ReadMode::kStrict, nullptr, false);
  ASSERT_TRUE(images_back.ok()) << images_back.status().message();
  ASSERT_EQ(images_back->size(), 2u);
  EXPECT_EQ((*images_back)[0].path, dir_ + "/data/5.png");
  EXPECT_EQ((*images_back)[1].t_ns, 1403715273262142976);

  std::vector<GroundTruthRecord> gt(2);
  gt[0].t_ns = 10;
  gt[0].p_w_b = Eigen::Vector3d(1.0 / 3.0, 2, -3);
  gt[0].q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  gt[0].has_velocity_and_biases = true;
  gt[0].v_w_b = Eigen::Vector3d(0.1, 0.2, 0.3);
  gt[0].bg = Eigen::Vector3d(1e-3, 2e-3, 3e-3);
  gt[0].ba = Eigen::Vector3d(-1e-2, 0, 5e-2);
  gt[1].t_ns = 20;
  ASSERT_TRUE(WriteGroundTruthCsv(dir_ + "/gt.csv", gt).ok());
  auto gt_back = ReadGroundTruthCsv(dir_ + "/gt.csv");
  ASSERT_TRUE(gt_back.ok()) << gt_back.status().message();
  ASSERT_EQ(gt_back->size(), 2u);
  EXPECT_EQ((*gt_back)[0].p_w_b, gt[0].p_w_b);
  EXPECT_LT(((*gt_back)[0].q_w_b.coeffs() - gt[0].q_w_b.coeffs()).norm(), 1e-15);
  EXPECT_EQ((*gt_back)[0].v_w_b, gt[0].v_w_b);
  EXPECT_EQ((*gt_back)[0].bg, gt[0].bg);
  EXPECT_EQ((*gt_back)[0].ba, gt[0].ba);
  EXPECT_TRUE((*gt_back)[1].has_velocity_and_biases);  // 17 columns once any record has them

  gt[0].has_velocity_and_biases = false;
  ASSERT_TRUE(WriteGroundTruthCsv(dir_ + "/gt_pose.csv", gt).ok());
  gt_back = ReadGroundTruthCsv(dir_ + "/gt_pose.csv");
  ASSERT_TRUE(gt_back.ok()) << gt_back.status().message();
  EXPECT_FALSE((*gt_back)[0].has_velocity_and_biases);

  fs::create_directories(dir_ + "/cam3");
  for (const CameraModelType model : {CameraModelType::kPinholeRadtan, CameraModelType::kKannalaBrandt}) {
    CameraCalibration camera;
    camera.name = "cam3";
    camera.model = model;
    camera.width = 1280;
    camera.height = 720;
    camera.params.resize(8);
    camera.params << 700.1, 700.2, 640.3, 360.4, -0.3, 0.1, 1e-4, -2e-5;
    camera.T_b_c = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d(0.2, -1, 0.5).normalized())),
                        Eigen::Vector3d(0.01, -0.02, 0.03));
    camera.rate_hz = 30;
    camera.td = model == CameraModelType::kKannalaBrandt ? -0.0125 : 0.0;
    const std::string path = dir_ + "/cam3/sensor.yaml";
    ASSERT_TRUE(WriteCameraSensorYaml(path, camera).ok());
    std::ifstream in(path);
    std::string first_line;
    std::getline(in, first_line);
    EXPECT_EQ(first_line, "%YAML:1.0");
    auto back = ReadCameraSensorYaml(path);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->name, "cam3");
    EXPECT_EQ(back->model, model);
    EXPECT_EQ(back->width, 1280);
    EXPECT_EQ(back->height, 720);
    EXPECT_EQ(back->params, camera.params);
    EXPECT_EQ(back->rate_hz, 30.0);
    EXPECT_EQ(back->td, camera.td);
    EXPECT_LT((back->T_b_c.R() - camera.T_b_c.R()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(back->T_b_c.p(), camera.T_b_c.p());
  }

  ImuCalibration imu_calib;
  imu_calib.rate_hz = 400;
  imu_calib.noise.gyro_noise_density = 1.1e-4;
  imu_calib.noise.accel_random_walk = 4e-3;
  ASSERT_TRUE(WriteImuSensorYaml(dir_ + "/imu.yaml", imu_calib).ok());
  auto imu_calib_back = ReadImuSensorYaml(dir_ + "/imu.yaml");
  ASSERT_TRUE(imu_calib_back.ok()) << imu_calib_back.status().message();
  EXPECT_EQ(imu_calib_back->rate_hz, 400.0);
  EXPECT_EQ(imu_calib_back->noise.gyro_noise_density, 1.1e-4);
  EXPECT_EQ(imu_calib_back->noise.gyro_random_walk, imu_calib.noise.gyro_random_walk);
  EXPECT_EQ(imu_calib_back->noise.accel_noise_density, imu_calib.noise.accel_noise_density);
  EXPECT_EQ(imu_calib_back->noise.accel_random_walk, 4e-3);
}

TEST_F(EurocBrokenFiles, WritersRefuseWhatReadersWouldReject) {
  std::vector<ImuRecord> imu(2);
  imu[0].t_ns = imu[1].t_ns = 7;
  EXPECT_THAT(WriteImuCsv(dir_ + "/imu.csv", imu).message(), HasSubstr("record 1: timestamp 7 is not after 7"));
  imu[1].t_ns = 8;
  imu[1].gyro.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(WriteImuCsv(dir_ + "/imu.csv", imu).message(), HasSubstr("record 1: gyro is not finite"));
  EXPECT_THAT(WriteImuCsv(dir_ + "/no/such/dir/imu.csv", {}).message(), HasSubstr("cannot open for writing"));
  EXPECT_THAT(WriteImageCsv(dir_ + "/cam.csv", {{0, 1, "a,b.png"}}).message(), HasSubstr("cannot be written"));
}

/// A one-camera sequence written with the writers under `root`/mav0.
void WriteSmallDataset(const std::string& root) {
  const std::string mav0 = root + "/mav0";
  fs::create_directories(mav0 + "/imu0");
  fs::create_directories(mav0 + "/cam0/data");
  std::vector<ImuRecord> imu(20);
  for (int i = 0; i < 20; ++i) imu[i].t_ns = 1'000'000'000 + i * 5'000'000;
  ASSERT_TRUE(WriteImuCsv(mav0 + "/imu0/data.csv", imu).ok());
  ASSERT_TRUE(WriteImuSensorYaml(mav0 + "/imu0/sensor.yaml", ImuCalibration()).ok());
  std::vector<ImageRecord> images;
  for (int i = 0; i < 3; ++i) {
    const TimestampNs t = 1'000'000'000 + i * 50'000'000;
    images.push_back({0, t, std::to_string(t) + ".png"});
    WriteFile(mav0 + "/cam0/data/" + std::to_string(t) + ".png", "png");
  }
  ASSERT_TRUE(WriteImageCsv(mav0 + "/cam0/data.csv", images).ok());
  CameraCalibration camera;
  camera.params = Eigen::VectorXd::Zero(8);
  camera.params.head<4>() << 400, 400, 320, 240;
  ASSERT_TRUE(WriteCameraSensorYaml(mav0 + "/cam0/sensor.yaml", camera).ok());
}

// A whole dataset written with the writers opens again (what the simulator relies on).
TEST_F(EurocBrokenFiles, WrittenDatasetOpens) {
  WriteSmallDataset(dir_ + "/seq");
  auto dataset = EurocDataset::Open(dir_ + "/seq");
  ASSERT_TRUE(dataset.ok()) << dataset.status().message();
  EXPECT_EQ(dataset->num_cameras(), 1);
  EXPECT_EQ(dataset->images(0).size(), 3u);
  EXPECT_TRUE(dataset->groundtruth().empty());
  EXPECT_EQ(dataset->report().rows_skipped, 0);
}

TEST_F(EurocBrokenFiles, OpenFailsStrictlyAndCountsLeniently) {
  WriteSmallDataset(dir_ + "/seq");
  const std::string imu_csv = dir_ + "/seq/mav0/imu0/data.csv";
  std::ofstream(imu_csv, std::ios::app) << "1095000000,0,0,0,0,0\n";  // 6 columns, line 22
  auto strict = EurocDataset::Open(dir_ + "/seq");
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.status().message(), imu_csv + ":22: columns: expected 7 columns, got 6");

  EurocOpenOptions options;
  options.mode = ReadMode::kLenient;
  auto lenient = EurocDataset::Open(dir_ + "/seq", options);
  ASSERT_TRUE(lenient.ok()) << lenient.status().message();
  EXPECT_EQ(lenient->imu().size(), 20u);
  EXPECT_EQ(lenient->report().rows_skipped, 1);
  EXPECT_EQ(lenient->report().rows_read, 20 + 3);
  EXPECT_EQ(lenient->report().problems.at(0), strict.status().message());

  fs::remove(dir_ + "/seq/mav0/cam0/sensor.yaml");
  auto no_yaml = EurocDataset::Open(dir_ + "/seq", options);
  ASSERT_FALSE(no_yaml.ok());
  EXPECT_THAT(no_yaml.status().message(), HasSubstr("cam0/sensor.yaml: missing camera file"));
}

}  // namespace
}  // namespace vio::io
