#include "vio/initializer/sfm.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "vio/initializer/sfm_reprojection_factor.h"

namespace vio {
namespace {

constexpr int kRansacIterations = 1000;
constexpr int kPnpRansacIterations = 100;
// Incremental registration drifts with noisy tracks: bundle-adjust the posed part this often.
constexpr int kRegistrationsPerBundleAdjustment = 6;
// Those intermediate adjustments only keep the drift within PnP's reach; the final one converges.
constexpr int kIntermediateIterations = 5;
// Relative-pose hypotheses scoring at least this fraction of the best are checked on a third view.
constexpr double kAmbiguousScoreRatio = 0.7;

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
    const bool needed =
        std::any_of(obs.begin(), obs.end(), [&](const Observation& o) { return counts[o.keyframe] < quota; });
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
                                           const std::vector<std::optional<CameraFromC0>>& poses, double min_angle_rad,
                                           double max_error) {
  std::vector<const Observation*> used;
  for (const Observation& o : obs) {
    if (poses[o.keyframe]) used.push_back(&o);
  }
  if (used.size() < 2) return std::nullopt;
  // DLT through its 4x4 normal matrix: fixed-size, so cheap enough to run for every track.
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  for (const Observation* o : used) {
    const CameraFromC0& pose = *poses[o->keyframe];
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = pose.q.toRotationMatrix();
    P.col(3) = pose.t;
    const Eigen::RowVector4d rx = o->xy.x() * P.row(2) - P.row(0);
    const Eigen::RowVector4d ry = o->xy.y() * P.row(2) - P.row(1);
    AtA += rx.transpose() * rx + ry.transpose() * ry;
  }
  const Eigen::Vector4d X = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(AtA).eigenvectors().col(0);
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

// Tracks not triangulated yet; with `new_keyframe` >= 0 only those it sees (the others cannot have
// gained a view).
void TriangulateAll(const Tracks& tracks, const std::vector<std::optional<CameraFromC0>>& poses, double min_angle_rad,
                    double max_error, std::map<FeatureId, Eigen::Vector3d>* points, int new_keyframe = -1) {
  for (const auto& [id, obs] : tracks) {
    if (points->count(id) != 0) continue;
    if (new_keyframe >= 0 &&
        std::none_of(obs.begin(), obs.end(), [&](const Observation& o) { return o.keyframe == new_keyframe; })) {
      continue;
    }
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
  cv::eigen2cv(guess.q.toRotationMatrix(), R_guess);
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

CameraFromC0 FromCv(const cv::Mat& R_cv, const cv::Mat& t_cv) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_cv, R);
  cv::cv2eigen(t_cv, t);
  return CameraFromC0{Eigen::Quaterniond(R).normalized(), t.normalized()};
}

// Two-view support of a relative pose: points in front of both cameras, seen under at least
// `min_angle`, reprojecting within `max_error`, each scored by its margin (as ORB-SLAM's initialiser
// scores its hypotheses) so that a better fit wins among hypotheses with the same support.
double TwoViewScore(const PairMatches& m, const CameraFromC0& pose, double min_angle, double max_error) {
  const std::vector<std::optional<CameraFromC0>> pair = {CameraFromC0(), pose};
  double score = 0.0;
  for (size_t i = 0; i < m.a.size(); ++i) {
    const std::vector<Observation> obs = {{0, Eigen::Vector2d(m.a[i].x, m.a[i].y)},
                                          {1, Eigen::Vector2d(m.b[i].x, m.b[i].y)}};
    const std::optional<Eigen::Vector3d> p = Triangulate(obs, pair, min_angle, max_error);
    if (!p) continue;
    double sq = 0.0;
    for (int v = 0; v < 2; ++v) sq += (pair[v]->Map(*p).hnormalized() - obs[v].xy).squaredNorm();
    score += 2.0 * max_error * max_error - sq;
  }
  return score;
}

// Relative pose of keyframe k from the first: hypotheses from the essential matrix (general scenes)
// and from the homography (a dominant plane such as the floor, where the essential matrix is
// ill-conditioned and its decomposition can pick the mirrored solution). The two-view score keeps
// the plausible ones; a third keyframe, registered by PnP on each hypothesis' points, decides
// between the planar twins, which explain two views equally well.
std::optional<CameraFromC0> RelativePose(const Tracks& tracks, const PairMatches& m, int k, int n, double threshold,
                                         double max_error, double min_angle, const SfmOptions& options) {
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  std::vector<CameraFromC0> hypotheses;
  cv::Mat mask;
  const cv::Mat E =
      cv::findEssentialMat(m.a, m.b, K, cv::RANSAC, options.ransac_confidence, threshold, kRansacIterations, mask);
  if (E.rows == 3 && E.cols == 3) {
    cv::Mat R1, R2, t;
    cv::decomposeEssentialMat(E, R1, R2, t);
    for (const cv::Mat& R : {R1, R2}) {
      hypotheses.push_back(FromCv(R, t));
      hypotheses.push_back(FromCv(R, -t));
    }
  }
  const cv::Mat H =
      cv::findHomography(m.a, m.b, cv::RANSAC, threshold, cv::noArray(), kRansacIterations, options.ransac_confidence);
  if (!H.empty()) {
    std::vector<cv::Mat> Rs, ts, normals;
    cv::decomposeHomographyMat(H, K, Rs, ts, normals);
    for (size_t i = 0; i < Rs.size(); ++i) {
      if (cv::norm(ts[i]) > 1e-9) hypotheses.push_back(FromCv(Rs[i], ts[i]));
    }
  }
  std::vector<std::pair<double, int>> scored;
  for (size_t i = 0; i < hypotheses.size(); ++i) {
    scored.emplace_back(TwoViewScore(m, hypotheses[i], min_angle, max_error), static_cast<int>(i));
  }
  if (scored.empty()) return std::nullopt;
  std::sort(scored.rbegin(), scored.rend());
  const double best = scored.front().first;
  const double min_support = options.min_common_features * max_error * max_error;
  if (!(best > min_support)) return std::nullopt;
  const int third = k + 1 < n ? std::min(n - 1, k + std::max(1, k / 2)) : k / 2;
  if (third <= 0 || third == k) return hypotheses[scored.front().second];
  int best_inliers = -1;
  double best_third_error = 0.0;
  std::optional<CameraFromC0> chosen;
  for (const auto& [score, i] : scored) {
    if (score < kAmbiguousScoreRatio * best) break;
    std::vector<std::optional<CameraFromC0>> poses(n);
    poses[0] = CameraFromC0();
    poses[k] = hypotheses[i];
    std::map<FeatureId, Eigen::Vector3d> points;
    TriangulateAll(tracks, poses, min_angle, max_error, &points);
    CameraFromC0 third_pose;
    int inliers = 0;
    double third_error = 0.0;
    if (RegisterByPnp(tracks, points, third, hypotheses[i], max_error, options, &third_pose)) {
      for (const auto& [id, p] : points) {
        for (const Observation& o : tracks.at(id)) {
          if (o.keyframe != third) continue;
          const Eigen::Vector3d pc = third_pose.Map(p);
          const double e = pc.z() > 0.0 ? (pc.hnormalized() - o.xy).norm() : 1e9;
          if (e < max_error) {
            ++inliers;
            third_error += e * e;
          }
        }
      }
    }
    if (inliers > best_inliers || (inliers == best_inliers && third_error < best_third_error)) {
      best_inliers = inliers;
      best_third_error = third_error;
      chosen = hypotheses[i];
    }
  }
  return chosen;
}

// First pose fixed. The scale gauge is left free (Levenberg-Marquardt's damping keeps it put and the
// result is rescaled to a unit reference baseline afterwards): fixing it with a sphere manifold on
// one translation breaks the uniform 3-dimensional tangent blocks that Ceres' specialised Schur
// eliminator needs (about 35 % slower), and a stiff distance residual slows convergence.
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
      problem.AddResidualBlock(new SfmReprojectionFactor(o.xy, 1.0), new ceres::HuberLoss(huber),
                               params[o.keyframe].data(), params[o.keyframe].data() + 4, p.data());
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
    const std::optional<CameraFromC0> relative =
        RelativePose(tracks, m, k, n, threshold, max_error, min_angle, options);
    if (!relative) continue;
    poses[0] = CameraFromC0();
    poses[k] = *relative;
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
    TriangulateAll(tracks, poses, min_angle, max_error, &result.points_c0, k);
    if (++registered % kRegistrationsPerBundleAdjustment == 0) {
      BundleAdjustPosed(tracks, poses, result.points_c0, threshold,
                        std::min(kIntermediateIterations, options.bundle_adjustment_iterations));
    }
  }

  std::vector<CameraFromC0> solved;
  solved.reserve(poses.size());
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
  const double baseline =
      (solved[result.reference_keyframe].q.conjugate() * solved[result.reference_keyframe].t).norm();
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
