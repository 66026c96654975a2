// Pairing by nearest stamp: tolerance, one-to-one, monotone.

#include <gtest/gtest.h>

#include "vio/eval/association.h"

namespace vio::eval {
namespace {

constexpr TimestampNs kMs = 1'000'000;

io::Trajectory AtStamps(const std::vector<TimestampNs>& stamps) {
  io::Trajectory trajectory;
  for (const TimestampNs t : stamps) {
    trajectory.push_back({t, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(static_cast<double>(t), 0, 0))});
  }
  return trajectory;
}

std::vector<TimestampNs> Stamps(const io::Trajectory& trajectory) {
  std::vector<TimestampNs> stamps;
  for (const io::StampedPose& pose : trajectory) stamps.push_back(pose.t_ns);
  return stamps;
}

TEST(AssociateByStamp, PairsNearestWithinInclusiveTolerance) {
  const io::Trajectory gt = AtStamps({0, 10 * kMs, 20 * kMs, 30 * kMs, 40 * kMs});
  // 4 -> 0 (4 ms), 16 -> 20 (4 ms), 25 ms is equidistant from 20 and 30 and 20 is taken, ...
  const io::Trajectory est = AtStamps({4 * kMs, 16 * kMs, 35 * kMs, 90 * kMs});
  const MatchedTrajectories matched = AssociateByStamp(gt, est, 5 * kMs);
  EXPECT_EQ(Stamps(matched.groundtruth), (std::vector<TimestampNs>{0, 20 * kMs, 30 * kMs}));
  EXPECT_EQ(Stamps(matched.estimate), (std::vector<TimestampNs>{4 * kMs, 16 * kMs, 35 * kMs}));
  EXPECT_EQ(matched.max_abs_dt_ns, 5 * kMs);  // 35 -> 30 sits exactly on the tolerance

  const MatchedTrajectories strict = AssociateByStamp(gt, est, 5 * kMs - 1);
  EXPECT_EQ(Stamps(strict.estimate), (std::vector<TimestampNs>{4 * kMs, 16 * kMs}));
}

TEST(AssociateByStamp, IsOneToOneKeepingTheClosest) {
  const io::Trajectory gt = AtStamps({0, 100 * kMs, 200 * kMs});
  // Three estimates near 100 ms: only the closest (98) keeps it; ties go to the earlier one.
  const io::Trajectory est = AtStamps({95 * kMs, 98 * kMs, 102 * kMs, 197 * kMs, 203 * kMs});
  const MatchedTrajectories matched = AssociateByStamp(gt, est, 10 * kMs);
  EXPECT_EQ(Stamps(matched.groundtruth), (std::vector<TimestampNs>{100 * kMs, 200 * kMs}));
  EXPECT_EQ(Stamps(matched.estimate), (std::vector<TimestampNs>{98 * kMs, 197 * kMs}));
  // Poses travel with their stamps.
  EXPECT_EQ(matched.estimate[0].T_w_b.p().x(), static_cast<double>(98 * kMs));
}

TEST(AssociateByStamp, HandlesDisjointAndEmptyInputs) {
  const io::Trajectory gt = AtStamps({0, 10 * kMs});
  EXPECT_TRUE(AssociateByStamp(gt, AtStamps({500 * kMs}), 10 * kMs).groundtruth.empty());
  EXPECT_TRUE(AssociateByStamp({}, gt, 10 * kMs).estimate.empty());
  EXPECT_TRUE(AssociateByStamp(gt, {}, 10 * kMs).estimate.empty());
  // Estimate before the ground truth starts.
  const MatchedTrajectories early = AssociateByStamp(gt, AtStamps({-3 * kMs, 9 * kMs}), 5 * kMs);
  EXPECT_EQ(Stamps(early.groundtruth), (std::vector<TimestampNs>{0, 10 * kMs}));
}

}  // namespace
}  // namespace vio::eval
