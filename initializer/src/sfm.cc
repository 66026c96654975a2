#include "vio/initializer/sfm.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace vio {
namespace {

constexpr int kRansacIterations = 1000;
constexpr int kPnpRansacIterations = 100;
// Incremental registration drifts with noisy tracks: bundle-adjust the posed part this often.
constexpr int kRegistrationsPerBundleAdjustment = 3;

// Pose of c0 in a keyframe camera: p_c = R p_c0 + t.
struct CameraFromC0 {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d Map(const Eigen::Vector3d& p) const { return q * p + t; }
};

struct Observation {
  int keyframe;
  Eigen::Vector2d xy;
};

using Tracks = std::map<FeatureId, std::vector<Observation>>;

// Tracks by decreasing length; a track is kept while one of its keyframes has fewer than `quota`.
Tracks CollectTracks(const std::vector<TrackedFrame>& keyframes, int quota) {
  Tracks tracks;
  for (int k = 0; k < static_cast<int>(keyframes.size()); ++k) {
    for (const FeatureObservation& f : keyframes[k].features) tracks[f.id].push_back({k, f.normalized});
  }
  std::vector<std::pair<int, FeatureId>> by_length;
  for (const auto& [id, obs] : tracks) {
    if (obs.size() >= 2) by_length.emplace_back(-static_cast<int>(obs.size()), id);
  }
  std::sort(by_length.begin(), by_length.end());
  std::vector<int> counts(keyframes.size(), 0);
  Tracks kept;
  for (const auto& [negative_length, id] : by_length) {
    std::vector<Observation>& obs = tracks[id];
    const bool needed = std::any_of(obs.begin(), obs.end(), [&](const Observation& o) { return counts[o.keyframe] < quota; });
    if (!needed) continue;
    for (const Observation& o : obs) ++counts[o.keyframe];
    kept[id] = std::move(obs);
  }
  return kept;
}

struct PairMatches {
  std::vector<cv::Point2d> a, b;
  double parallax_px = 0.0;
};

PairMatches Matches(const Tracks& tracks, int ka, int kb, double focal) {
  PairMatches m;
  double sum = 0.0;
  for (const auto& [id, obs] : tracks) {
    const Observation* oa = nullptr;
    const Observation* ob = nullptr;
    for (const Observation& o : obs) {
      if (o.keyframe == ka) oa = &o;
      if (o.keyframe == kb) ob = &o;
    }
    if (oa == nullptr || ob == nullptr) continue;
    m.a.emplace_back(oa->xy.x(), oa->xy.y());
    m.b.emplace_back(ob->xy.x(), ob->xy.y());
    sum += (oa->xy - ob->xy).norm();
  }
  if (!m.a.empty()) m.parallax_px = focal * sum / static_cast<double>(m.a.size());
  return m;
}

// Linear multi-view triangulation; nullopt when the point is behind a camera, seen under too small
// an angle, or reprojects badly.
std::optional<Eigen::Vector3d> Triangulate(const std::vector<Observation>& obs,
                                           const std::vector<std::optional<CameraFromC0>>& poses,
                                           double min_angle_rad, double max_error) {
  std::vector<const Observation*> used;
  for (const Observation& o : obs) {
    if (poses[o.keyframe]) used.push_back(&o);
  }
  if (used.size() < 2) return std::nullopt;
  Eigen::MatrixXd A(2 * used.size(), 4);
  for (size_t i = 0; i < used.size(); ++i) {
    const CameraFromC0& pose = *poses[used[i]->keyframe];
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = pose.q.toRotationMatrix();
    P.col(3) = pose.t;
    A.row(2 * i) = used[i]->xy.x() * P.row(2) - P.row(0);
    A.row(2 * i + 1) = used[i]->xy.y() * P.row(2) - P.row(1);
  }
  const Eigen::Vector4d X = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeThinV).matrixV().col(3);
  if (std::abs(X(3)) < 1e-12) return std::nullopt;
  const Eigen::Vector3d p = X.head<3>() / X(3);
  double max_angle = 0.0;
  Eigen::Vector3d first_ray = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < used.size(); ++i) {
    const CameraFromC0& pose = *poses[used[i]->keyframe];
    const Eigen::Vector3d pc = pose.Map(p);
    if (pc.z() <= 0.0) return std::nullopt;
    if ((pc.head<2>() / pc.z() - used[i]->xy).norm() > max_error) return std::nullopt;
    const Eigen::Vector3d ray = (pose.q.conjugate() * used[i]->xy.homogeneous()).normalized();
    if (i == 0) {
      first_ray = ray;
    } else {
      max_angle = std::max(max_angle, std::acos(std::clamp(ray.dot(first_ray), -1.0, 1.0)));
    }
  }
  if (max_angle < min_angle_rad) return std::nullopt;
  return p;
}

void TriangulateAll(const Tracks& tracks, const std::vector<std::optional<CameraFromC0>>& poses,
                    double min_angle_rad, double max_error, std::map<FeatureId, Eigen::Vector3d>* points) {
  for (const auto& [id, obs] : tracks) {
    if (points->count(id) != 0) continue;
    if (const std::optional<Eigen::Vector3d> p = Triangulate(obs, poses, min_angle_rad, max_error)) {
      (*points)[id] = *p;
    }
  }
}

bool RegisterByPnp(const Tracks& tracks, const std::map<FeatureId, Eigen::Vector3d>& points, int k,
                   const CameraFromC0& guess, double threshold, const SfmOptions& options, CameraFromC0* pose) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const auto& [id, obs] : tracks) {
    const auto point = points.find(id);
    if (point == points.end()) continue;
    for (const Observation& o : obs) {
      if (o.keyframe != k) continue;
      object.emplace_back(point->second.x(), point->second.y(), point->second.z());
      image.emplace_back(o.xy.x(), o.xy.y());
    }
  }
  if (static_cast<int>(object.size()) < options.min_pnp_inliers) return false;
  cv::Mat R_guess;
  cv::eigen2cv(Eigen::Matrix3d(guess.q.toRotationMatrix()), R_guess);
  cv::Mat rvec, tvec;
  cv::Rodrigues(R_guess, rvec);
  cv::eigen2cv(guess.t, tvec);
  std::vector<int> inliers;
  bool ok = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false,
                               kPnpRansacIterations, threshold, options.ransac_confidence, inliers, cv::SOLVEPNP_EPNP);
  if (ok && static_cast<int>(inliers.size()) >= options.min_pnp_inliers) {
    // Refine on the inliers (the RANSAC model comes from a minimal set).
    std::vector<cv::Point3d> object_in;
    std::vector<cv::Point2d> image_in;
    for (int i : inliers) {
      object_in.push_back(object[i]);
      image_in.push_back(image[i]);
    }
    ok = cv::solvePnP(object_in, image_in, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, true,
                      cv::SOLVEPNP_ITERATIVE);
  }
  if (!ok || static_cast<int>(inliers.size()) < options.min_pnp_inliers) return false;
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_cv, R);
  cv::cv2eigen(tvec, t);
  pose->q = Eigen::Quaterniond(R).normalized();
  pose->t = t;
  return true;
}

struct ReprojectionError {
  explicit ReprojectionError(const Eigen::Vector2d& xy) : xy_(xy) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* p, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> point(p);
    const Eigen::Matrix<T, 3, 1> pc = rotation * point + translation;
    residual[0] = pc.x() / pc.z() - T(xy_.x());
    residual[1] = pc.y() / pc.z() - T(xy_.y());
    return true;
  }
  Eigen::Vector2d xy_;
};

void BundleAdjust(const Tracks& tracks, std::vector<CameraFromC0>& poses, std::map<FeatureId, Eigen::Vector3d>& points,
                  double huber, int iterations) {
  ceres::Problem problem;
  std::vector<Eigen::Matrix<double, 7, 1>> params(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    params[k] << poses[k].q.coeffs(), poses[k].t;
  }
  std::map<FeatureId, Eigen::Vector3d> refined = points;
  for (auto& [id, p] : refined) {
    for (const Observation& o : tracks.at(id)) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionError, 2, 4, 3, 3>(
                                   new ReprojectionError(o.xy)),
                               new ceres::HuberLoss(huber), params[o.keyframe].data(),
                               params[o.keyframe].data() + 4, p.data());
    }
  }
  for (size_t k = 0; k < poses.size(); ++k) {
    if (!problem.HasParameterBlock(params[k].data())) continue;
    problem.SetManifold(params[k].data(), new ceres::EigenQuaternionManifold());
    if (k == 0) {
      problem.SetParameterBlockConstant(params[k].data());
      problem.SetParameterBlockConstant(params[k].data() + 4);
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return;
  for (size_t k = 0; k < poses.size(); ++k) {
    poses[k].q = Eigen::Quaterniond(params[k].head<4>()).normalized();
    poses[k].t = params[k].tail<3>();
  }
  points = refined;
}

// Bundle adjustment over the keyframes posed so far (the others keep no pose).
void BundleAdjustPosed(const Tracks& tracks, std::vector<std::optional<CameraFromC0>>& poses,
                       std::map<FeatureId, Eigen::Vector3d>& points, double huber, int iterations) {
  std::vector<int> index(poses.size(), -1);
  std::vector<CameraFromC0> posed;
  for (size_t k = 0; k < poses.size(); ++k) {
    if (!poses[k]) continue;
    index[k] = static_cast<int>(posed.size());
    posed.push_back(*poses[k]);
  }
  Tracks posed_tracks;
  for (const auto& [id, p] : points) {
    for (const Observation& o : tracks.at(id)) {
      if (index[o.keyframe] >= 0) posed_tracks[id].push_back({index[o.keyframe], o.xy});
    }
  }
  BundleAdjust(posed_tracks, posed, points, huber, iterations);
  for (size_t k = 0; k < poses.size(); ++k) {
    if (index[k] >= 0) poses[k] = posed[index[k]];
  }
}

}  // namespace

SfmResult RunSfm(const std::vector<TrackedFrame>& keyframes, double focal_length_px, const SfmOptions& options) {
  SfmResult result;
  auto fail = [&result](InitFailure failure, std::string message) {
    result.failure = failure;
    result.message = std::move(message);
    return result;
  };
  const int n = static_cast<int>(keyframes.size());
  if (n < 2) return fail(InitFailure::kTooFewKeyframes, "SfM needs at least 2 keyframes");
  const double threshold = options.ransac_threshold_px / focal_length_px;
  const double max_error = options.max_reprojection_error_px / focal_length_px;
  const double min_angle = options.min_triangulation_angle_deg * M_PI / 180.0;
  const Tracks tracks = CollectTracks(keyframes, options.max_tracks_per_keyframe);

  // Reference pair: the first keyframe and the earliest later one with enough parallax (later ones
  // share fewer features).
  std::vector<std::optional<CameraFromC0>> poses(n);
  double best_parallax = 0.0;
  std::vector<std::pair<double, int>> candidates;
  for (int k = 1; k < n; ++k) {
    const PairMatches m = Matches(tracks, 0, k, focal_length_px);
    if (static_cast<int>(m.a.size()) < options.min_common_features) continue;
    best_parallax = std::max(best_parallax, m.parallax_px);
    if (m.parallax_px >= options.min_pair_parallax_px) candidates.emplace_back(m.parallax_px, k);
  }
  for (const auto& [parallax, k] : candidates) {
    const PairMatches m = Matches(tracks, 0, k, focal_length_px);
    cv::Mat mask;
    const cv::Mat E = cv::findEssentialMat(m.a, m.b, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, options.ransac_confidence,
                                           threshold, kRansacIterations, mask);
    if (E.rows != 3 || E.cols != 3) continue;
    cv::Mat R_cv, t_cv;
    const int good = cv::recoverPose(E, m.a, m.b, cv::Mat::eye(3, 3, CV_64F), R_cv, t_cv, mask);
    if (good < options.min_common_features) continue;
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    cv::cv2eigen(R_cv, R);
    cv::cv2eigen(t_cv, t);
    poses[0] = CameraFromC0();
    poses[k] = CameraFromC0{Eigen::Quaterniond(R).normalized(), t.normalized()};
    std::map<FeatureId, Eigen::Vector3d> trial;
    TriangulateAll(tracks, poses, min_angle, max_error, &trial);
    if (static_cast<int>(trial.size()) < options.min_common_features) {
      poses[0].reset();  // rotation-dominated pair
      poses[k].reset();
      continue;
    }
    result.reference_keyframe = k;
    result.reference_parallax_px = parallax;
    result.points_c0 = std::move(trial);
    break;
  }
  if (!poses[0]) {
    if (best_parallax < options.min_pair_parallax_px) {
      return fail(InitFailure::kNotEnoughParallax,
                  "best parallax with the first keyframe " + std::to_string(best_parallax) + " px");
    }
    return fail(InitFailure::kSfmFailed, "no keyframe pair gave a five-point solution with enough triangulated points");
  }
  // Two-view bundle adjustment: PnP relies on these points.
  BundleAdjustPosed(tracks, poses, result.points_c0, threshold, options.bundle_adjustment_iterations);

  // Register the others, walking away from the reference pair.
  std::vector<int> order;
  for (int k = result.reference_keyframe + 1; k < n; ++k) order.push_back(k);
  for (int k = result.reference_keyframe - 1; k >= 1; --k) order.push_back(k);
  int registered = 0;
  for (int k : order) {
    const int neighbour = k > result.reference_keyframe ? k - 1 : k + 1;
    CameraFromC0 pose;
    if (!RegisterByPnp(tracks, result.points_c0, k, *poses[neighbour], max_error, options, &pose)) {
      return fail(InitFailure::kSfmFailed, "PnP failed for keyframe " + std::to_string(k));
    }
    poses[k] = pose;
    TriangulateAll(tracks, poses, min_angle, max_error, &result.points_c0);
    if (++registered % kRegistrationsPerBundleAdjustment == 0) {
      BundleAdjustPosed(tracks, poses, result.points_c0, threshold, options.bundle_adjustment_iterations);
    }
  }

  std::vector<CameraFromC0> solved;
  for (const auto& p : poses) solved.push_back(*p);
  BundleAdjust(tracks, solved, result.points_c0, threshold, options.bundle_adjustment_iterations);

  // Drop observations' points that still reproject badly, and measure the fit.
  double sum_sq = 0.0;
  int count = 0;
  for (auto it = result.points_c0.begin(); it != result.points_c0.end();) {
    bool bad = false;
    double point_sq = 0.0;
    const std::vector<Observation>& obs = tracks.at(it->first);
    for (const Observation& o : obs) {
      const Eigen::Vector3d pc = solved[o.keyframe].Map(it->second);
      const double e = pc.z() > 0.0 ? (pc.head<2>() / pc.z() - o.xy).norm() : 1e9;
      bad = bad || e > max_error;
      point_sq += e * e;
    }
    if (bad) {
      it = result.points_c0.erase(it);
      continue;
    }
    sum_sq += point_sq;
    count += static_cast<int>(obs.size());
    ++it;
  }
  if (count == 0) return fail(InitFailure::kSfmFailed, "no point survived bundle adjustment");
  result.num_observations = count;
  result.reprojection_rms_px = focal_length_px * std::sqrt(sum_sq / count);

  // Unit baseline for the reference pair.
  const double baseline = (solved[result.reference_keyframe].q.conjugate() * solved[result.reference_keyframe].t).norm();
  if (!(baseline > 0.0)) return fail(InitFailure::kSfmFailed, "degenerate reference baseline");
  for (auto& [id, p] : result.points_c0) p /= baseline;
  result.keyframes.resize(n);
  for (int k = 0; k < n; ++k) {
    const Pose T_c_c0(solved[k].q, solved[k].t / baseline);
    result.keyframes[k].t_cam = keyframes[k].t;
    result.keyframes[k].T_c0_c = T_c_c0.Inverse();
  }
  return result;
}

}  // namespace vio
