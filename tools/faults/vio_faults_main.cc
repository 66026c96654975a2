// vio_faults: writes a degraded copy of an EuRoC ASL sequence (cam0 and imu0), each fault
// selectable and seeded, and records what it did in faults.json.
//
//   vio_faults --dataset DIR --out DIR --faults LIST [--seed N] [--at_s S] [...]
//
// Faults (--faults, comma-separated; several may be combined):
//   drop_random        drop --drop_fraction of the camera frames at random
//   drop_burst         drop every frame for --burst_s seconds
//   imu_gap_100ms      100 ms between two IMU rows (the rows within removed; at most 100 ms off a grid)
//   imu_gap_500ms      500 ms between two IMU rows
//   imu_nan            IMU values written as nan for --imu_burst_s
//   imu_saturated      IMU values at the sensor's range (--gyro_range, --accel_range) for --imu_burst_s
//   cam_jitter         every camera stamp moved by a uniform draw within +-(--jitter_ms)
//   duplicate_rows     --row_faults rows of imu0 and of cam0 written twice
//   out_of_order_rows  --row_faults adjacent row pairs of imu0 and of cam0 swapped
//   truncated_lines    --row_faults lines of imu0 and of cam0 cut short, and the last line of
//                      each, which is then written without its line end
//   corrupt_png        --png_faults listed PNGs truncated (undecodable)
//   missing_png        --png_faults listed PNGs absent
//   black_frames       every image black for --frame_run_s
//   saturated_frames   every image white (255) for --frame_run_s
// Faults in time (bursts, gaps, runs) start --at_s seconds after the first image (default: the
// middle of the image span); faults at random rows pick from the rows after --random_from_s.
// Images are symlinked to the source (absolute links) except those a fault writes; every other
// entry of mav0/ (groundtruth, truth.yaml, other cameras) and of the root is linked as it is.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vio/core/status.h"
#include "vio/io/json.h"

DEFINE_string(dataset, "", "EuRoC ASL folder to degrade (holding mav0/)");
DEFINE_string(out, "", "Output folder (created; must not hold mav0/ yet)");
DEFINE_string(faults, "", "Comma-separated faults (see the file comment or --help)");
DEFINE_int32(seed, 1, "Seed of every random choice");
DEFINE_double(at_s, -1.0, "Start of the faults in time, s after the first image (-1: the middle of the image span)");
DEFINE_double(random_from_s, 0.0, "Random row faults pick rows stamped at least this long after the first image (s)");
DEFINE_double(drop_fraction, 0.1, "drop_random: fraction of the frames dropped");
DEFINE_double(burst_s, 1.0, "drop_burst: length (s)");
DEFINE_double(imu_burst_s, 0.05, "imu_nan, imu_saturated: length (s)");
DEFINE_double(jitter_ms, 1.0, "cam_jitter: half-width of the uniform stamp error (ms)");
DEFINE_int32(row_faults, 5, "duplicate_rows, out_of_order_rows, truncated_lines: rows per file");
DEFINE_int32(png_faults, 5, "corrupt_png, missing_png: images");
DEFINE_double(frame_run_s, 1.0, "black_frames, saturated_frames: length (s)");
DEFINE_double(gyro_range, 17.45, "imu_saturated: gyro range written (rad/s; EuRoC's ADIS16448: 1000 deg/s)");
DEFINE_double(accel_range, 176.5, "imu_saturated: accelerometer range written (m/s^2; ADIS16448: 18 g)");

namespace {

namespace fs = std::filesystem;
using vio::Status;
using vio::StatusOr;
using vio::io::Json;

constexpr int64_t kNsPerS = 1000000000;

const std::set<std::string>& KnownFaults() {
  static const std::set<std::string> kFaults = {
      "drop_random",   "drop_burst",  "imu_gap_100ms",  "imu_gap_500ms",     "imu_nan",
      "imu_saturated", "cam_jitter",  "duplicate_rows", "out_of_order_rows", "truncated_lines",
      "corrupt_png",   "missing_png", "black_frames",   "saturated_frames"};
  return kFaults;
}

/// A CSV file as lines: the comment header and the data rows, each with its stamp.
struct CsvLines {
  std::vector<std::string> header;
  std::vector<std::string> rows;
  std::vector<int64_t> stamps;  ///< parsed from each row's first field
  bool last_line_ended = true;  ///< false: the last row is written without its '\n'
};

StatusOr<CsvLines> ReadLines(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return Status::Error(path.string() + ": cannot open");
  CsvLines lines;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      lines.header.push_back(line);
      continue;
    }
    try {
      lines.stamps.push_back(std::stoll(line.substr(0, line.find(','))));
    } catch (const std::exception&) {
      return Status::Error(path.string() + ":" + std::to_string(number) + ": timestamp: not an integer");
    }
    lines.rows.push_back(line);
  }
  if (lines.rows.empty()) return Status::Error(path.string() + ": no data rows");
  return lines;
}

Status WriteLines(const fs::path& path, const CsvLines& lines) {
  std::ofstream out(path);
  for (const std::string& h : lines.header) out << h << '\n';
  for (size_t i = 0; i < lines.rows.size(); ++i) {
    out << lines.rows[i];
    if (i + 1 < lines.rows.size() || lines.last_line_ended) out << '\n';
  }
  if (!out) return Status::Error(path.string() + ": write failed");
  return Status::Ok();
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, separator)) parts.push_back(part);
  return parts;
}

/// Rows [first, last) stamped within [t0, t1).
std::pair<size_t, size_t> RowsIn(const CsvLines& lines, int64_t t0, int64_t t1) {
  const size_t first = std::lower_bound(lines.stamps.begin(), lines.stamps.end(), t0) - lines.stamps.begin();
  const size_t last = std::lower_bound(lines.stamps.begin(), lines.stamps.end(), t1) - lines.stamps.begin();
  return {first, std::max(first, last)};
}

void EraseRows(CsvLines* lines, size_t first, size_t last) {
  lines->rows.erase(lines->rows.begin() + first, lines->rows.begin() + last);
  lines->stamps.erase(lines->stamps.begin() + first, lines->stamps.begin() + last);
}

/// `count` distinct row indices from `first` on (fewer when there are fewer rows), ascending.
std::vector<size_t> PickRows(size_t first, size_t size, int count, std::mt19937* rng) {
  std::vector<size_t> all;
  for (size_t i = first; i < size; ++i) all.push_back(i);
  std::shuffle(all.begin(), all.end(), *rng);
  all.resize(std::min(all.size(), static_cast<size_t>(std::max(0, count))));
  std::sort(all.begin(), all.end());
  return all;
}

/// What the faults did; written as faults.json.
class FaultLog {
 public:
  Json& Add(const std::string& name) {
    entries_.push_back(Json::Object());
    entries_.back().Set("fault", name);
    return entries_.back();
  }
  Json ToJson() const {
    Json list = Json::Array();
    for (const Json& e : entries_) list.Append(e);
    return list;
  }

 private:
  std::vector<Json> entries_;
};

double Seconds(int64_t ns) { return static_cast<double>(ns) / kNsPerS; }

/// The degraded copy being built: the two CSVs in memory, and per image file what to write.
struct Degraded {
  CsvLines imu;
  CsvLines cam;
  std::set<std::string> missing_images;              ///< file names not written
  std::map<std::string, std::string> image_content;  ///< file name -> "corrupt" / "black" / "white"
};

void ApplyImuFault(const std::string& name, int64_t t0, double at_s, Degraded* d, FaultLog* log) {
  CsvLines& imu = d->imu;
  if (name == "imu_gap_100ms" || name == "imu_gap_500ms") {
    // The rows after the last one at or before t0, up to the last one that keeps the interval
    // between the samples around the gap within the length (exactly it on a regular grid).
    const int64_t length = name == "imu_gap_100ms" ? kNsPerS / 10 : kNsPerS / 2;
    const size_t first = RowsIn(imu, t0 + 1, t0 + 1).first;
    const int64_t before = imu.stamps[std::max<size_t>(first, 1) - 1];
    const size_t last = std::max(first, RowsIn(imu, before + length + 1, before + length + 1).first - 1);
    const int64_t after = last < imu.stamps.size() ? imu.stamps[last] : before + length;
    EraseRows(&imu, first, last);
    log->Add(name)
        .Set("at_s", at_s)
        .Set("rows_removed", static_cast<int>(last - first))
        .Set("gap_s", Seconds(after - before));
    return;
  }
  // imu_nan, imu_saturated: the rows of a burst rewritten.
  const auto [first, last] = RowsIn(imu, t0, t0 + static_cast<int64_t>(FLAGS_imu_burst_s * kNsPerS));
  for (size_t i = first; i < last; ++i) {
    std::vector<std::string> fields = Split(imu.rows[i], ',');
    for (size_t f = 1; f < fields.size(); ++f) {
      if (name == "imu_nan") {
        fields[f] = "nan";
        continue;
      }
      const double range = f <= 3 ? FLAGS_gyro_range : FLAGS_accel_range;
      fields[f] = std::to_string(std::stod(fields[f]) < 0.0 ? -range : range);
    }
    std::string row = fields[0];
    for (size_t f = 1; f < fields.size(); ++f) row += "," + fields[f];
    imu.rows[i] = row;
  }
  log->Add(name).Set("at_s", at_s).Set("rows_rewritten", static_cast<int>(last - first));
}

void ApplyCameraRunFault(const std::string& name, int64_t t0, double at_s, Degraded* d, FaultLog* log) {
  CsvLines& cam = d->cam;
  if (name == "drop_burst") {
    const auto [first, last] = RowsIn(cam, t0, t0 + static_cast<int64_t>(FLAGS_burst_s * kNsPerS));
    EraseRows(&cam, first, last);
    log->Add(name).Set("at_s", at_s).Set("frames_dropped", static_cast<int>(last - first));
    return;
  }
  // black_frames, saturated_frames.
  const auto [first, last] = RowsIn(cam, t0, t0 + static_cast<int64_t>(FLAGS_frame_run_s * kNsPerS));
  for (size_t i = first; i < last; ++i) {
    d->image_content[Split(cam.rows[i], ',').at(1)] = name == "black_frames" ? "black" : "white";
  }
  log->Add(name).Set("at_s", at_s).Set("frames", static_cast<int>(last - first));
}

/// truncated_lines: cuts a line within, after at least one character.
void CutLine(std::string* line, std::mt19937* rng) {
  std::uniform_int_distribution<size_t> cut(1, line->size() - 1);
  line->resize(cut(*rng));
}

/// Row faults in one file: duplicates, swapped neighbours, cut lines.
void ApplyRowFault(const std::string& name, const std::string& file, size_t first_row, CsvLines* lines,
                   std::mt19937* rng, Json* entry) {
  const std::vector<size_t> rows = PickRows(first_row, lines->rows.size() - 1, FLAGS_row_faults, rng);
  // From the back, so that earlier indices stay valid.
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
    const size_t i = *it;
    if (name == "duplicate_rows") {
      lines->rows.insert(lines->rows.begin() + i + 1, lines->rows[i]);
      lines->stamps.insert(lines->stamps.begin() + i + 1, lines->stamps[i]);
    } else if (name == "out_of_order_rows") {
      std::swap(lines->rows[i], lines->rows[i + 1]);
      std::swap(lines->stamps[i], lines->stamps[i + 1]);
    } else {
      CutLine(&lines->rows[i], rng);
    }
  }
  entry->Set(file + "_rows", static_cast<int>(rows.size()));
  if (name == "truncated_lines") {
    // And the last line, without its line end: a recorder stopped in the middle of a write.
    CutLine(&lines->rows.back(), rng);
    lines->last_line_ended = false;
    entry->Set(file + "_last_line_cut", true);
  }
}

size_t FirstRowAfter(const CsvLines& lines, int64_t t) {
  return std::lower_bound(lines.stamps.begin(), lines.stamps.end(), t) - lines.stamps.begin();
}

Status Apply(const std::vector<std::string>& faults, Degraded* d, FaultLog* log) {
  std::mt19937 rng(static_cast<unsigned>(FLAGS_seed));
  const int64_t image_begin = d->cam.stamps.front(), image_end = d->cam.stamps.back();
  const int64_t t0 = FLAGS_at_s >= 0.0 ? image_begin + static_cast<int64_t>(FLAGS_at_s * kNsPerS)
                                       : image_begin + (image_end - image_begin) / 2;
  const int64_t random_from = image_begin + static_cast<int64_t>(FLAGS_random_from_s * kNsPerS);
  for (const std::string& name : faults) {
    if (name.rfind("imu_", 0) == 0) {
      ApplyImuFault(name, t0, Seconds(t0 - image_begin), d, log);
    } else if (name == "drop_burst" || name == "black_frames" || name == "saturated_frames") {
      ApplyCameraRunFault(name, t0, Seconds(t0 - image_begin), d, log);
    } else if (name == "drop_random") {
      std::bernoulli_distribution drop(FLAGS_drop_fraction);
      CsvLines kept{d->cam.header, {}, {}, d->cam.last_line_ended};
      int dropped = 0;
      for (size_t i = 0; i < d->cam.rows.size(); ++i) {
        if (d->cam.stamps[i] >= random_from && drop(rng)) {
          ++dropped;
          continue;
        }
        kept.rows.push_back(d->cam.rows[i]);
        kept.stamps.push_back(d->cam.stamps[i]);
      }
      d->cam = std::move(kept);
      log->Add(name).Set("fraction", FLAGS_drop_fraction).Set("frames_dropped", dropped);
    } else if (name == "cam_jitter") {
      const int64_t half_width = static_cast<int64_t>(FLAGS_jitter_ms * 1e6);
      std::uniform_int_distribution<int64_t> jitter(-half_width, half_width);
      for (size_t i = 0; i < d->cam.rows.size(); ++i) {
        d->cam.stamps[i] += jitter(rng);
        d->cam.rows[i] = std::to_string(d->cam.stamps[i]) + d->cam.rows[i].substr(d->cam.rows[i].find(','));
      }
      log->Add(name).Set("half_width_ms", FLAGS_jitter_ms).Set("frames", static_cast<int>(d->cam.rows.size()));
    } else if (name == "duplicate_rows" || name == "out_of_order_rows" || name == "truncated_lines") {
      Json& entry = log->Add(name);
      ApplyRowFault(name, "imu0", FirstRowAfter(d->imu, random_from), &d->imu, &rng, &entry);
      ApplyRowFault(name, "cam0", FirstRowAfter(d->cam, random_from), &d->cam, &rng, &entry);
    } else {  // corrupt_png, missing_png
      const std::vector<size_t> rows =
          PickRows(FirstRowAfter(d->cam, random_from), d->cam.rows.size(), FLAGS_png_faults, &rng);
      Json names = Json::Array();
      for (size_t i : rows) {
        const std::string file = Split(d->cam.rows[i], ',').at(1);
        if (name == "missing_png") {
          d->missing_images.insert(file);
        } else {
          d->image_content[file] = "corrupt";
        }
        names.Append(file);
      }
      log->Add(name).Set("images", std::move(names));
    }
  }
  return Status::Ok();
}

Status LinkEntry(const fs::path& target, const fs::path& link) {
  std::error_code error;
  fs::create_symlink(fs::absolute(target), link, error);
  if (error) return Status::Error(link.string() + ": cannot create a symlink: " + error.message());
  return Status::Ok();
}

/// The image `content` ("corrupt", "black", "white") in place of `source`.
Status WriteImage(const fs::path& source, const std::string& content, const fs::path& path) {
  if (content == "corrupt") {
    // The first 40 % of the PNG: a valid signature and header, the image data cut off.
    std::ifstream in(source, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 2 / 5));
    return out ? Status::Ok() : Status::Error(path.string() + ": write failed");
  }
  const cv::Mat original = cv::imread(source.string(), cv::IMREAD_GRAYSCALE);
  if (original.empty()) return Status::Error(source.string() + ": cannot read the image");
  const cv::Mat flat(original.size(), CV_8UC1, cv::Scalar(content == "black" ? 0 : 255));
  if (!cv::imwrite(path.string(), flat)) return Status::Error(path.string() + ": cannot write the image");
  return Status::Ok();
}

Status WriteCopy(const fs::path& in_root, const fs::path& out_root, const Degraded& d) {
  const fs::path in_mav0 = in_root / "mav0", out_mav0 = out_root / "mav0";
  std::error_code error;
  fs::create_directories(out_mav0 / "cam0" / "data", error);
  fs::create_directories(out_mav0 / "imu0", error);
  if (error) return Status::Error(out_mav0.string() + ": cannot create: " + error.message());
  for (const fs::directory_entry& e : fs::directory_iterator(in_root)) {
    if (e.path().filename() == "mav0") continue;
    if (Status s = LinkEntry(e.path(), out_root / e.path().filename()); !s.ok()) return s;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(in_mav0)) {
    const std::string name = e.path().filename().string();
    if (name == "cam0" || name == "imu0") continue;
    if (Status s = LinkEntry(e.path(), out_mav0 / name); !s.ok()) return s;
  }
  for (const std::string sensor : {"cam0", "imu0"}) {
    for (const fs::directory_entry& e : fs::directory_iterator(in_mav0 / sensor)) {
      const std::string name = e.path().filename().string();
      if (name == "data.csv" || name == "data") continue;
      if (Status s = LinkEntry(e.path(), out_mav0 / sensor / name); !s.ok()) return s;
    }
  }
  if (Status s = WriteLines(out_mav0 / "imu0" / "data.csv", d.imu); !s.ok()) return s;
  if (Status s = WriteLines(out_mav0 / "cam0" / "data.csv", d.cam); !s.ok()) return s;
  std::set<std::string> done;
  for (const std::string& row : d.cam.rows) {
    const std::vector<std::string> fields = Split(row, ',');
    if (fields.size() < 2 || d.missing_images.count(fields[1]) || !done.insert(fields[1]).second) continue;
    const fs::path source = in_mav0 / "cam0" / "data" / fields[1];
    if (!fs::exists(source)) continue;  // a cut line's file name, or a file missing in the source already
    const fs::path target = out_mav0 / "cam0" / "data" / fields[1];
    const auto content = d.image_content.find(fields[1]);
    Status s =
        content == d.image_content.end() ? LinkEntry(source, target) : WriteImage(source, content->second, target);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Status Run() {
  if (FLAGS_dataset.empty() || FLAGS_out.empty() || FLAGS_faults.empty()) {
    return Status::Error("--dataset, --out and --faults are required");
  }
  std::vector<std::string> faults = Split(FLAGS_faults, ',');
  for (const std::string& f : faults) {
    if (!KnownFaults().count(f)) {
      std::string known;
      for (const std::string& k : KnownFaults()) known += (known.empty() ? "" : ", ") + k;
      return Status::Error("--faults: unknown fault '" + f + "' (known: " + known + ")");
    }
  }
  if (!(FLAGS_drop_fraction >= 0.0 && FLAGS_drop_fraction <= 1.0)) return Status::Error("--drop_fraction: in [0, 1]");
  for (const auto& [flag, value] : {std::pair<const char*, double>{"--burst_s", FLAGS_burst_s},
                                    {"--imu_burst_s", FLAGS_imu_burst_s},
                                    {"--jitter_ms", FLAGS_jitter_ms},
                                    {"--frame_run_s", FLAGS_frame_run_s},
                                    {"--gyro_range", FLAGS_gyro_range},
                                    {"--accel_range", FLAGS_accel_range}}) {
    if (!(std::isfinite(value) && value >= 0.0)) return Status::Error(std::string(flag) + ": must be finite and >= 0");
  }
  const fs::path in_root =
      fs::path(FLAGS_dataset).filename() == "mav0" ? fs::path(FLAGS_dataset).parent_path() : fs::path(FLAGS_dataset);
  const fs::path out_root(FLAGS_out);
  if (fs::exists(out_root / "mav0")) return Status::Error(out_root.string() + "/mav0 exists already");

  Degraded d;
  StatusOr<CsvLines> imu = ReadLines(in_root / "mav0" / "imu0" / "data.csv");
  if (!imu.ok()) return imu.status();
  StatusOr<CsvLines> cam = ReadLines(in_root / "mav0" / "cam0" / "data.csv");
  if (!cam.ok()) return cam.status();
  d.imu = std::move(imu).value();
  d.cam = std::move(cam).value();
  FaultLog log;
  if (Status s = Apply(faults, &d, &log); !s.ok()) return s;
  if (Status s = WriteCopy(in_root, out_root, d); !s.ok()) return s;

  Json record = Json::Object();
  record.Set("source", fs::absolute(in_root).string())
      .Set("seed", FLAGS_seed)
      .Set("image_span_s", Json::Array({Seconds(d.cam.stamps.front()), Seconds(d.cam.stamps.back())}))
      .Set("faults", log.ToJson());
  if (Status s = vio::io::WriteJsonFile((out_root / "faults.json").string(), record); !s.ok()) return s;
  std::cout << record.Dump() << '\n';
  return Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("vio_faults --dataset DIR --out DIR --faults LIST [--seed N] [--at_s S]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  const Status status = Run();
  if (!status.ok()) {
    LOG(ERROR) << status.message();
    return 1;
  }
  return 0;
}
