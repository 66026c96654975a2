#include "vio/io/timeshift.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"
#include "vio/io/euroc.h"

namespace vio::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// A small two-camera sequence written with the EuRoC writers; cam1 lists one image it lacks.
std::string MakeSequence(const std::string& dir) {
  const std::string mav0 = dir + "/mav0";
  fs::create_directories(mav0 + "/imu0");
  std::vector<ImuRecord> imu(40);
  for (int i = 0; i < 40; ++i) imu[i].t_ns = 1'000'000'000 + i * 5'000'000;
  EXPECT_TRUE(WriteImuCsv(mav0 + "/imu0/data.csv", imu).ok());
  EXPECT_TRUE(WriteImuSensorYaml(mav0 + "/imu0/sensor.yaml", ImuCalibration()).ok());
  for (int c = 0; c < 2; ++c) {
    const std::string cam = mav0 + "/cam" + std::to_string(c);
    fs::create_directories(cam + "/data");
    std::vector<ImageRecord> images;
    for (int i = 0; i < 4; ++i) {
      const TimestampNs t = 1'000'000'000 + i * 50'000'000;
      images.push_back({c, t, std::to_string(t) + ".png"});
      if (c == 0 || i < 3) WriteFile(cam + "/data/" + std::to_string(t) + ".png", "image " + std::to_string(t));
    }
    EXPECT_TRUE(WriteImageCsv(cam + "/data.csv", images).ok());
    CameraCalibration camera;
    camera.name = "cam" + std::to_string(c);
    camera.params = Eigen::VectorXd::Zero(8);
    camera.params.head<4>() << 400, 400, 320, 240;
    EXPECT_TRUE(WriteCameraSensorYaml(cam + "/sensor.yaml", camera).ok());
  }
  fs::create_directories(mav0 + "/state_groundtruth_estimate0");
  std::vector<GroundTruthRecord> gt(3);
  for (int i = 0; i < 3; ++i) gt[i].t_ns = 1'000'000'000 + i * 10'000'000;
  EXPECT_TRUE(WriteGroundTruthCsv(mav0 + "/state_groundtruth_estimate0/data.csv", gt).ok());
  WriteFile(mav0 + "/body.yaml", "%YAML:1.0\ncomment: test rig\n");
  return dir;
}

class TimeShift : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::MakeTempDir("timeshift");
    source_ = MakeSequence(dir_ + "/source");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string dir_;
  std::string source_;
};

TEST_F(TimeShift, ShiftsAllCamerasLinksImagesAndRecordsTdChange) {
  const std::string out = dir_ + "/plus";
  const Status s = ShiftCameraStamps(source_, out, 12.5);
  ASSERT_TRUE(s.ok()) << s.message();

  auto record = ReadTimeShiftRecord(out);
  ASSERT_TRUE(record.ok()) << record.status().message();
  EXPECT_EQ(record->source_dataset, source_);
  ASSERT_EQ(record->cameras.size(), 2u);
  for (const CameraTimeShift& c : record->cameras) {
    EXPECT_EQ(c.shift_ns, 12'500'000);
    EXPECT_EQ(c.shift_ms, 12.5);
    EXPECT_EQ(c.td_change_ms, -12.5);
  }
  ASSERT_NE(record->Find("cam1"), nullptr);
  EXPECT_EQ(record->Find("cam7"), nullptr);

  auto original = EurocDataset::Open(source_);
  auto shifted = EurocDataset::Open(out);
  ASSERT_TRUE(original.ok()) << original.status().message();
  ASSERT_TRUE(shifted.ok()) << shifted.status().message();
  ASSERT_EQ(shifted->num_cameras(), 2);
  for (int c = 0; c < 2; ++c) {
    ASSERT_EQ(shifted->images(c).size(), original->images(c).size());
    for (size_t i = 0; i < original->images(c).size(); ++i) {
      const ImageRecord& a = original->images(c)[i];
      const ImageRecord& b = shifted->images(c)[i];
      EXPECT_EQ(b.t_ns, a.t_ns + 12'500'000);
      EXPECT_EQ(fs::path(b.path).filename().string(), std::to_string(b.t_ns) + ".png");
      EXPECT_TRUE(fs::is_symlink(b.path));
      EXPECT_EQ(fs::read_symlink(b.path), fs::canonical(a.path));
      EXPECT_EQ(ReadAll(b.path), ReadAll(a.path));  // the link resolves to the original image
    }
  }
  // cam1's listed-but-missing image stays listed (and missing), as in the source.
  EXPECT_EQ(shifted->images(1).size(), 3u);
  EXPECT_EQ(shifted->report().rows_skipped, 1);

  // IMU, ground truth and sensor files are byte copies.
  for (const char* file : {"imu0/data.csv", "imu0/sensor.yaml", "state_groundtruth_estimate0/data.csv",
                           "cam0/sensor.yaml", "cam1/sensor.yaml", "body.yaml"}) {
    EXPECT_EQ(ReadAll(out + "/mav0/" + file), ReadAll(source_ + "/mav0/" + file)) << file;
    EXPECT_FALSE(fs::is_symlink(out + "/mav0/" + file)) << file;
  }
  EXPECT_EQ(shifted->imu().size(), 40u);
}

TEST_F(TimeShift, RoundTripRestoresTheOriginalStamps) {
  ASSERT_TRUE(ShiftCameraStamps(source_, dir_ + "/plus", 7.25).ok());
  const Status s = ShiftCameraStamps(dir_ + "/plus", dir_ + "/back", -7.25);
  ASSERT_TRUE(s.ok()) << s.message();
  auto record = ReadTimeShiftRecord(dir_ + "/back");
  ASSERT_TRUE(record.ok()) << record.status().message();
  EXPECT_EQ(record->cameras.at(0).td_change_ms, 7.25);

  for (int c = 0; c < 2; ++c) {
    const std::string cam = "/mav0/cam" + std::to_string(c) + "/data.csv";
    EXPECT_EQ(ReadAll(dir_ + "/back" + cam), ReadAll(source_ + cam)) << cam;
  }
  auto back = EurocDataset::Open(dir_ + "/back");
  ASSERT_TRUE(back.ok()) << back.status().message();
  // Links of a shifted copy of a shifted copy still point at the original files.
  EXPECT_EQ(fs::read_symlink(back->images(0).front().path), fs::canonical(source_ + "/mav0/cam0/data/1000000000.png"));
}

TEST_F(TimeShift, ShiftsOnlyTheChosenCamera) {
  const std::string out = dir_ + "/cam1_only";
  ASSERT_TRUE(ShiftCameraStamps(source_ + "/mav0", out, -3.3, 1).ok());
  auto record = ReadTimeShiftRecord(out);
  ASSERT_TRUE(record.ok()) << record.status().message();
  EXPECT_EQ(record->Find("cam0")->shift_ns, 0);
  EXPECT_EQ(record->Find("cam0")->td_change_ms, 0.0);
  EXPECT_EQ(record->Find("cam1")->shift_ns, -3'300'000);
  EXPECT_EQ(record->Find("cam1")->td_change_ms, 3.3);
  auto shifted = EurocDataset::Open(out);
  ASSERT_TRUE(shifted.ok()) << shifted.status().message();
  EXPECT_EQ(shifted->images(0).front().t_ns, 1'000'000'000);
  EXPECT_EQ(shifted->images(1).front().t_ns, 1'000'000'000 - 3'300'000);
}

TEST_F(TimeShift, RefusesBadRequestsAndLeavesNothingBehind) {
  Status s = ShiftCameraStamps(source_, dir_ + "/x", 1.0, 5);
  EXPECT_THAT(s.message(), HasSubstr("no camera cam5 to shift (has: cam0, cam1)"));
  EXPECT_FALSE(fs::exists(dir_ + "/x/mav0"));

  s = ShiftCameraStamps(source_, dir_ + "/x", std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(s.message(), HasSubstr("not a usable number"));

  ASSERT_TRUE(ShiftCameraStamps(source_, dir_ + "/x", 1.0).ok());
  s = ShiftCameraStamps(source_, dir_ + "/x", 1.0);
  EXPECT_THAT(s.message(), HasSubstr("already exists"));

  WriteFile(source_ + "/mav0/cam1/data.csv", "#timestamp [ns],filename\n5,5.png\n4,4.png\n");
  s = ShiftCameraStamps(source_, dir_ + "/y", 1.0);
  EXPECT_THAT(s.message(), HasSubstr("cam1/data.csv:3: timestamp [ns]"));
  EXPECT_FALSE(fs::exists(dir_ + "/y/mav0"));
  EXPECT_FALSE(fs::exists(dir_ + "/y/timeshift.yaml"));
}

TEST_F(TimeShift, RecordReaderChecksConsistency) {
  fs::create_directories(dir_ + "/r");
  WriteFile(dir_ + "/r/timeshift.yaml",
            "source_dataset: /a\ncameras:\n  - camera: cam0\n    shift_ms: 5\n    shift_ns: 5000000\n"
            "    td_change_ms: 5\n");
  auto record = ReadTimeShiftRecord(dir_ + "/r");
  ASSERT_FALSE(record.ok());
  EXPECT_EQ(record.status().message(), dir_ + "/r/timeshift.yaml:6: cameras[0].td_change_ms: must be -shift_ms");
  EXPECT_THAT(ReadTimeShiftRecord(dir_ + "/none").status().message(), HasSubstr("none/timeshift.yaml"));
}

TEST(TimeShiftReal, ShiftsTheMicroSlice) {
  VIO_SKIP_WITHOUT_SHARED_DATA();
  const std::string out = test::MakeTempDir("timeshift_real");
  ASSERT_TRUE(ShiftCameraStamps(test::SharedDataDir() + "/euroc_micro", out, 20.0, 0).ok());
  auto shifted = EurocDataset::Open(out);
  ASSERT_TRUE(shifted.ok()) << shifted.status().message();
  EXPECT_EQ(shifted->images(0).size(), 95u);
  EXPECT_EQ(shifted->images(1).size(), 95u);
  EXPECT_EQ(shifted->report().rows_skipped, 4);  // cam1's 4 missing PNGs stay missing
  EXPECT_EQ(shifted->images(0).front().t_ns, 1403715273262142976 + 20'000'000);
  EXPECT_EQ(shifted->images(1).front().t_ns, 1403715273262142976);
  EXPECT_EQ(shifted->imu().size(), 29120u);
  EXPECT_EQ(shifted->groundtruth().size(), 2895u);
  fs::remove_all(out);
}

}  // namespace
}  // namespace vio::io
