#include "engine/episode/episode_render.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>

namespace armscye {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

const Colour kBackground{245, 245, 242};

cv::Mat nonBackgroundMask(const cv::Mat& image) {
  cv::Mat mask;
  cv::inRange(image, cv::Scalar(kBackground.b, kBackground.g, kBackground.r),
              cv::Scalar(kBackground.b, kBackground.g, kBackground.r), mask);
  cv::bitwise_not(mask, mask);
  return mask;
}

TEST(EpisodeRender, PandaFromCollisionPrimitivesIsDrawn) {
  const PandaModel model;
  PandaData data(model);
  Vector7d q;
  q << 0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8;
  RenderScene scene;
  addPanda(scene, model, data, q, Eigen::Isometry3d::Identity());
  const std::size_t primitives = scene.spheres.size() + scene.boxes.size() + scene.cylinders.size();
  EXPECT_EQ(primitives, model.collisionShapes().size());
  addGripper(scene, tcpPose(model, data, q));
  Eigen::Isometry3d hand = Eigen::Isometry3d::Identity();
  hand.translation() = Vector3d(0.3, 0.4, 0.5);
  addSoftHand(scene, hand);
  const Camera cam =
      presetCamera(CameraPreset::side, Vector3d(0.3, 0.0, 0.5), 1.4, Projection::perspective);
  const cv::Mat image = renderScene(scene, cam, [] {
    RenderConfig c;
    c.width_px = 320;
    c.height_px = 240;
    c.background = kBackground;
    return c;
  }());
  EXPECT_GT(cv::countNonZero(nonBackgroundMask(image)), 2000);
  const fs::path dir = fs::path(ARMSCYE_BINARY_DIR) / "test_output" / "episode_render_test";
  fs::create_directories(dir);
  writeImageAtomic((dir / "panda_side.png").string(), image);
}

}  // namespace
}  // namespace armscye
