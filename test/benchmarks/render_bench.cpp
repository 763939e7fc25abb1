// Cost of one 1280x720 frame of a scene like the default episode: the ~1500-node long sleeve
// around the forearm with its armscye ring, the arm capsules, two Pandas drawn from their URDF
// collision primitives with a gripper and a soft hand, planned and executed gripper paths, and
// the overlay. The target is <= 20 ms per frame (median). Repetitions report median
// and max.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/episode/episode_render.hpp"
#include "engine/report/renderer.hpp"
#include "engine/sim/garment_mesh.hpp"
#include "engine/sim/panda_model.hpp"

namespace {

using armscye::RenderScene;
using Eigen::Vector3d;

double maxOf(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

RenderScene defaultLikeScene() {
  RenderScene scene;
  armscye::ArmPosture arm;
  arm.p_s = Vector3d(0.0, 0.0, 1.3);
  arm.p_e = Vector3d(0.22, 0.1, 1.22);
  arm.p_h = Vector3d(0.45, -0.02, 1.3);
  armscye::addArm(scene, arm);

  // The sleeve's garment frame (+x axis) laid along the forearm, the seam near the hand.
  const armscye::GarmentMesh sleeve = armscye::makeSleeve(armscye::SleeveParams{});
  const Vector3d axis = (arm.p_e - arm.p_h).normalized();
  Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitX(), axis).toRotationMatrix();
  std::vector<Vector3d> nodes;
  for (const auto& v : sleeve.vertices)
    nodes.push_back(R * v + arm.p_h + 0.02 * Vector3d::UnitZ());
  armscye::addCloth(scene, nodes, sleeve.triangles, sleeve.armscye_tagged);
  armscye::addRing(scene, nodes, sleeve.seamRing());

  static const armscye::PandaModel model;
  armscye::PandaData data(model);
  armscye::Vector7d q;
  q << 0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8;
  for (int side = -1; side <= 1; side += 2) {
    Eigen::Isometry3d W_T_O = Eigen::Isometry3d::Identity();
    W_T_O.translation() = Vector3d(0.9, 0.55 * side, 0.75);
    W_T_O.rotate(Eigen::AngleAxisd(std::numbers::pi, Vector3d::UnitZ()));
    armscye::addPanda(scene, model, data, q, W_T_O);
    const Eigen::Isometry3d W_T_EE = W_T_O * armscye::tcpPose(model, data, q);
    if (side < 0) {
      armscye::addGripper(scene, W_T_EE);
    } else {
      armscye::addSoftHand(scene, W_T_EE);
    }
  }
  std::vector<Vector3d> planned, executed;
  for (int i = 0; i <= 200; ++i) {
    const double s = i / 200.0;
    planned.push_back(arm.p_h + s * (arm.p_s - arm.p_h) +
                      Vector3d(0, 0, 0.12 * std::sin(std::numbers::pi * s)));
    executed.push_back(planned.back() + Vector3d(0.0, 0.01 * std::sin(9 * s), 0.0));
  }
  armscye::addPath(scene, planned, {40, 160, 40}, 1);
  armscye::addPath(scene, executed, {200, 30, 30}, 3);
  scene.overlay.time_s = 12.34;
  scene.overlay.progress = 0.56;
  scene.overlay.psi_rad = 2.1;
  scene.overlay.outcome = "in progress";
  return scene;
}

void BM_RenderFrame1280x720(benchmark::State& state) {
  const RenderScene scene = defaultLikeScene();
  armscye::Camera cam;
  cam.W_eye = Vector3d(1.8, -1.6, 1.9);
  cam.W_target = Vector3d(0.3, 0.0, 1.1);
  cam.vertical_fov_rad = 0.75;
  const armscye::RenderConfig cfg;  // 1280x720
  for (auto _ : state) {
    cv::Mat image = armscye::renderScene(scene, cam, cfg);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["triangles"] = static_cast<double>(scene.meshes.front().triangles.size());
}
BENCHMARK(BM_RenderFrame1280x720)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxOf);

}  // namespace

BENCHMARK_MAIN();
