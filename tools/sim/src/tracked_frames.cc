#include "vio/sim/tracked_frames.h"

#include <algorithm>
#include <memory>
#include <unordered_map>

#include <glog/logging.h>

namespace vio::sim {

TrackedFrame ToTrackedFrame(const SimulatedSequence& sequence, const FeatureFrame& frame, const CameraModel& camera,
                            PixelSource source, const TrackedFrame* previous) {
  TrackedFrame out;
  out.t = sequence.ToSeconds(frame.t_ns);
  std::unordered_map<FeatureId, const vio::FeatureObservation*> before;
  if (previous != nullptr) {
    for (const vio::FeatureObservation& f : previous->features) before[f.id] = &f;
  }
  for (const FeatureObservation& o : frame.obs) {
    vio::FeatureObservation f;
    f.id = o.landmark_id;
    f.pixel = source == PixelSource::kNoisy ? o.uv_noisy : o.uv_ideal;
    if (!camera.PixelToNormalized(f.pixel, &f.normalized)) continue;
    if (const auto it = before.find(f.id); it != before.end() && out.t > previous->t) {
      f.track_length = it->second->track_length + 1;
      f.velocity = (f.normalized - it->second->normalized) / (out.t - previous->t);
    }
    out.features.push_back(f);
  }
  std::sort(out.features.begin(), out.features.end(),
            [](const vio::FeatureObservation& a, const vio::FeatureObservation& b) { return a.id < b.id; });
  return out;
}

std::vector<TrackedFrame> ToTrackedFrames(const SimulatedSequence& sequence, int camera, PixelSource source) {
  CHECK(camera >= 0 && camera < static_cast<int>(sequence.truth.cameras.size())) << "no camera " << camera;
  StatusOr<std::unique_ptr<CameraModel>> model = sequence.truth.cameras[camera].MakeModel();
  CHECK(model.ok()) << model.status().message();  // the simulator built its frames with this model
  std::vector<TrackedFrame> frames;
  for (const FeatureFrame* f : sequence.CameraFrames(camera)) {
    frames.push_back(ToTrackedFrame(sequence, *f, **model, source, frames.empty() ? nullptr : &frames.back()));
  }
  return frames;
}

}  // namespace vio::sim
