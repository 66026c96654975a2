// Links the installed libraries and checks one round trip through each.
#include <cmath>
#include <iostream>

#include "vio/backend/pipeline.h"
#include "vio/core/so3.h"
#include "vio/io/yaml_util.h"

int main() {
  const Eigen::Vector3d phi(0.1, -0.2, 0.3);
  const double err = (vio::so3::Log(vio::so3::Exp(phi)) - phi).norm();
  const auto node = vio::io::ParseYamlString("rate_hz: 200\n", "<consumer>");
  // The pipeline (and the estimator it links) is there: sensors without a camera are refused.
  const auto pipeline = vio::VioPipeline::Create(vio::PipelineOptions(), vio::PipelineSensors());
  if (err > 1e-12 || !node.ok() || pipeline.ok()) {
    std::cerr << "consumer: round trip failed\n";
    return 1;
  }
  std::cout << "consumer: ok\n";
  return 0;
}
