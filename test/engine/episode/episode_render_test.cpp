#include "engine/episode/episode_render.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include <opencv2/imgproc.hpp>

#include "test/engine/report/golden_image.hpp"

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

// A synthetic episode: 4 s at 100 Hz, the ring advancing, psi opening, the pull rising.
EpisodeResult syntheticResult() {
  EpisodeResult r;
  r.outcome = Outcome::success;
  for (int i = 0; i <= 400; ++i) {
    EpisodeSample s;
    s.t = 0.01 * i;
    s.s_policy = std::min(1.0, s.t / 3.0);
    s.s_ring = 0.9 * (1.0 - std::exp(-s.t));
    s.s_ring_min = s.s_ring - 0.1;
    s.s_ring_max = s.s_ring + 0.1;
    s.psi = 1.75 + 0.3 * (1.0 - std::exp(-2.0 * s.t));
    s.psi_estimate = s.psi + 0.05 * std::sin(s.t);
    s.pull = 2.0 * s.t / 4.0 + 0.2 * std::sin(5.0 * s.t);
    s.force_on_arm = 0.8 * s.pull;
    r.samples.push_back(s);
  }
  r.events = {{0.3, "dressing_start", "", 0.0, ""},
              {2.1, "elbow_passage", "", 0.0, ""},
              {2.15, "lookahead_veto", "", 0.0, ""},
              {2.6, "lookahead_veto", "", 0.0, ""},
              {3.9, "end", "", 0.0, ""}};
  return r;
}

TEST(EpisodeRender, LegendNamesEveryPathWithItsOwnColour) {
  const auto legend = episodeLegend();
  ASSERT_EQ(legend.size(), 5u);
  std::set<std::tuple<int, int, int>> colours;
  for (const auto& item : legend) {
    EXPECT_FALSE(item.label.empty());
    colours.insert({item.colour.r, item.colour.g, item.colour.b});
  }
  EXPECT_EQ(colours.size(), legend.size());
}

TEST(EpisodeRender, TimeSeriesFigureNeedsTwoSamples) {
  EpisodeResult r;
  EXPECT_THROW(episodeTimeSeriesFigure(r), std::invalid_argument);
  r.samples.resize(1);
  EXPECT_THROW(episodeTimeSeriesFigure(r), std::invalid_argument);
}

// Progress, psi and forces over time, the first event of each type marked (the second veto
// is not).
TEST(EpisodeRenderGolden, TimeSeriesFigure) {
  EXPECT_TRUE(golden::matchesGolden(episodeTimeSeriesFigure(syntheticResult(), "", 640, 560),
                                    "episode_time_series"));
}

}  // namespace
}  // namespace armscye
