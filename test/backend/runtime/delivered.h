#pragma once
// What a runtime or pipeline run delivered, and its bit-for-bit comparison (the runtime tests').

#include <vector>

#include <gtest/gtest.h>

#include "vio/backend/pipeline.h"

namespace vio {

/// What a run delivered.
struct Delivered {
  std::vector<PipelineFrameOutput> frames;
  std::vector<PropagatedState> propagated;
};

/// Equal bits, frame by frame (everything but the times) and state by state.
inline void ExpectIdentical(const Delivered& expected, const Delivered& actual) {
  ASSERT_EQ(actual.frames.size(), expected.frames.size());
  for (size_t i = 0; i < expected.frames.size(); ++i) {
    const PipelineFrameOutput& e = expected.frames[i];
    const PipelineFrameOutput& a = actual.frames[i];
    EXPECT_EQ(a.t_cam, e.t_cam) << i;
    EXPECT_EQ(a.stage, e.stage) << i;
    EXPECT_EQ(a.num_features, e.num_features) << i;
    EXPECT_EQ(a.init_status, e.init_status) << i;
    EXPECT_EQ(a.estimator_failure, e.estimator_failure) << i;
    EXPECT_EQ(a.message, e.message) << i;
    ASSERT_EQ(a.estimate.has_value(), e.estimate.has_value()) << i;
    if (!e.estimate) continue;
    EXPECT_EQ(a.estimate->T_w_b.p(), e.estimate->T_w_b.p()) << i;
    EXPECT_EQ(a.estimate->T_w_b.q().coeffs(), e.estimate->T_w_b.q().coeffs()) << i;
    EXPECT_EQ(a.estimate->v_w_b, e.estimate->v_w_b) << i;
    EXPECT_EQ(a.estimate->bg, e.estimate->bg) << i;
    EXPECT_EQ(a.estimate->ba, e.estimate->ba) << i;
    EXPECT_EQ(a.estimate->camera0().td, e.estimate->camera0().td) << i;
    EXPECT_EQ(a.estimate->camera0().T_b_c.p(), e.estimate->camera0().T_b_c.p()) << i;
    EXPECT_EQ(a.estimate->camera0().T_b_c.q().coeffs(), e.estimate->camera0().T_b_c.q().coeffs()) << i;
  }
  ASSERT_EQ(actual.propagated.size(), expected.propagated.size());
  for (size_t i = 0; i < expected.propagated.size(); ++i) {
    EXPECT_EQ(actual.propagated[i].t_imu, expected.propagated[i].t_imu) << i;
    EXPECT_EQ(actual.propagated[i].state.p_w_b, expected.propagated[i].state.p_w_b) << i;
    EXPECT_EQ(actual.propagated[i].state.q_w_b.coeffs(), expected.propagated[i].state.q_w_b.coeffs()) << i;
  }
}

}  // namespace vio
