#include "engine/report/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test/engine/report/golden_image.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

const Colour kBackground{245, 245, 242};

// A tube of radius r along the world y axis from y0 to y1, centred on (x, z): a stand-in sleeve.
SceneMesh tubeAlongY(double x, double z, double r, double y0, double y1, int around, int along) {
  SceneMesh m;
  for (int j = 0; j <= along; ++j) {
    const double y = y0 + (y1 - y0) * j / along;
    for (int i = 0; i < around; ++i) {
      const double a = 2.0 * std::numbers::pi * i / around;
      m.W_vertices.emplace_back(x + r * std::cos(a), y, z + r * std::sin(a));
    }
  }
  for (int j = 0; j < along; ++j) {
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around;
      m.triangles.push_back({a, b, a + around});
      m.triangles.push_back({b, b + around, a + around});
    }
  }
  m.colour = {90, 140, 210};
  return m;
}

RenderConfig smallConfig() {
  RenderConfig c;
  c.width_px = 320;
  c.height_px = 240;
  c.background = kBackground;
  return c;
}

// Front orthographic camera at (0, 0, 1), 0.8 m visible height: 300 px per metre at 320x240.
Camera frontOrtho() {
  return presetCamera(CameraPreset::front, Vector3d(0.0, 0.0, 1.0), 0.8, Projection::orthographic);
}

cv::Mat nonBackgroundMask(const cv::Mat& image) {
  cv::Mat mask;
  cv::inRange(image, cv::Scalar(kBackground.b, kBackground.g, kBackground.r),
              cv::Scalar(kBackground.b, kBackground.g, kBackground.r), mask);
  cv::bitwise_not(mask, mask);
  return mask;
}

// The fixed scene of the golden image: sleeve tube with a ring, arm, a box, a cylinder, a path.
RenderScene goldenScene() {
  RenderScene scene;
  scene.meshes.push_back(tubeAlongY(0.0, 1.0, 0.08, -0.25, 0.2, 24, 12));
  std::vector<Vector3d> ring;
  for (int i = 0; i < 24; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 24;
    ring.emplace_back(0.08 * std::cos(a), -0.25, 1.0 + 0.08 * std::sin(a));
  }
  scene.polylines.push_back({ring, {230, 60, 30}, 2, true, false, 0.02, 0});
  ArmPosture arm;
  arm.p_s = Vector3d(-0.05, 0.3, 1.05);
  arm.p_e = Vector3d(-0.05, 0.05, 1.0);
  arm.p_h = Vector3d(-0.05, -0.2, 1.15);
  addArm(scene, arm);
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
  box.translate(Vector3d(-0.2, -0.25, 0.75));
  box.rotate(Eigen::AngleAxisd(0.5, Vector3d::UnitZ()));
  scene.boxes.push_back({box, Vector3d(0.15, 0.12, 0.1), {120, 200, 120}});
  Eigen::Isometry3d cyl = Eigen::Isometry3d::Identity();
  cyl.translate(Vector3d(-0.1, 0.25, 0.75));
  cyl.rotate(Eigen::AngleAxisd(1.2, Vector3d::UnitX()));
  scene.cylinders.push_back({cyl, 0.05, 0.2, {235, 235, 235}});
  addPath(scene, {Vector3d(0.2, -0.3, 1.25), Vector3d(0.2, 0.0, 1.2), Vector3d(0.2, 0.3, 1.28)},
          {30, 30, 200}, 2);
  scene.overlay.time_s = 1.25;
  scene.overlay.progress = 0.42;
  scene.overlay.psi_rad = 2.0;
  scene.overlay.outcome = "success";
  return scene;
}

Camera goldenCamera() {
  Camera cam;
  cam.projection = Projection::perspective;
  cam.W_eye = Vector3d(1.6, -0.9, 1.6);
  cam.W_target = Vector3d(0.0, 0.0, 1.0);
  cam.vertical_fov_rad = 0.55;
  return cam;
}

TEST(Renderer, GoldenImageMatchesReference) {
  RenderConfig cfg = smallConfig();
  cfg.supersample = 2;
  cfg.overlay_font_scale = 0.4;
  const cv::Mat image = renderScene(goldenScene(), goldenCamera(), cfg);
  const std::string golden = std::string(ARMSCYE_SOURCE_DIR) + "/test/data/golden/render_scene.png";
  if (std::getenv("ARMSCYE_UPDATE_GOLDEN") != nullptr)
    writeImageAtomic(golden, image);
  const cv::Mat reference = cv::imread(golden, cv::IMREAD_COLOR);
  ASSERT_FALSE(reference.empty()) << "missing golden image " << golden;
  EXPECT_GE(psnr(image, reference), 40.0);
}

TEST(Renderer, ImageIsNotBlankAndIsBitIdenticalTwice) {
  const cv::Mat a = renderScene(goldenScene(), goldenCamera(), smallConfig());
  const cv::Mat b = renderScene(goldenScene(), goldenCamera(), smallConfig());
  ASSERT_EQ(a.size(), cv::Size(320, 240));
  ASSERT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0);
  EXPECT_GT(cv::countNonZero(nonBackgroundMask(a)), 320 * 240 / 10);
}

TEST(Renderer, SleeveOccupiesExpectedRegionInFrontView) {
  RenderScene scene;
  scene.meshes.push_back(tubeAlongY(0.0, 1.0, 0.08, -0.25, 0.25, 32, 10));
  const cv::Mat image = renderScene(scene, frontOrtho(), smallConfig());
  const cv::Rect box = cv::boundingRect(nonBackgroundMask(image));
  // Front view: image right = +y, up = +z, 300 px/m about the centre (160, 120).
  EXPECT_NEAR(box.x, 160 - 75, 2);
  EXPECT_NEAR(box.x + box.width, 160 + 75, 2);
  EXPECT_NEAR(box.y, 120 - 24, 2);
  EXPECT_NEAR(box.y + box.height, 120 + 24, 2);
}

TEST(Renderer, NearObjectOccludesFarOneInAnyDrawOrder) {
  for (Projection projection : {Projection::orthographic, Projection::perspective}) {
    Camera cam = frontOrtho();
    cam.projection = projection;
    Eigen::Isometry3d near_pose = Eigen::Isometry3d::Identity(), far_pose = near_pose;
    near_pose.translation() = Vector3d(0.2, 0.0, 1.0);
    far_pose.translation() = Vector3d(-0.2, 0.05, 1.0);
    const SceneBox near_box{near_pose, Vector3d(0.1, 0.2, 0.2), {255, 0, 0}};
    const SceneBox far_box{far_pose, Vector3d(0.1, 0.3, 0.3), {0, 0, 255}};
    for (int order = 0; order < 2; ++order) {
      RenderScene scene;
      scene.boxes = order == 0 ? std::vector<SceneBox>{near_box, far_box}
                               : std::vector<SceneBox>{far_box, near_box};
      const cv::Mat image = renderScene(scene, cam, smallConfig());
      const cv::Vec3b& centre = image.at<cv::Vec3b>(120, 160);
      EXPECT_GT(centre[2], 100) << "order " << order;  // red (near) wins
      EXPECT_LT(centre[0], 30) << "order " << order;
    }
    SceneMesh near_quad, far_quad;
    near_quad.W_vertices = {{0.1, -0.1, 0.9}, {0.1, 0.1, 0.9}, {0.1, 0.1, 1.1}, {0.1, -0.1, 1.1}};
    near_quad.triangles = {{0, 1, 2}, {0, 2, 3}};
    near_quad.colour = {255, 0, 0};
    far_quad = near_quad;
    for (auto& v : far_quad.W_vertices)
      v.x() = -0.1;
    far_quad.colour = {0, 0, 255};
    // Same for two-sided meshes, in both orders.
    for (int order = 0; order < 2; ++order) {
      RenderScene scene;
      scene.meshes = order == 0 ? std::vector<SceneMesh>{near_quad, far_quad}
                                : std::vector<SceneMesh>{far_quad, near_quad};
      const cv::Vec3b centre = renderScene(scene, cam, smallConfig()).at<cv::Vec3b>(120, 160);
      EXPECT_GT(centre[2], 100) << "order " << order;
      EXPECT_LT(centre[0], 30) << "order " << order;
    }
  }
}

TEST(Renderer, HiddenPolylineIsOccludedAndOnTopOneIsNot) {
  RenderScene scene;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Vector3d(0.0, 0.0, 1.0);
  scene.boxes.push_back({pose, Vector3d(0.2, 0.3, 0.3), {200, 200, 200}});
  // A green line behind the box, a blue one behind it but drawn on top.
  scene.polylines.push_back({{Vector3d(-0.3, -0.2, 1.0), Vector3d(-0.3, 0.2, 1.0)},
                             {0, 255, 0},
                             3,
                             false,
                             false,
                             0.01,
                             0});
  scene.polylines.push_back({{Vector3d(-0.3, -0.2, 1.05), Vector3d(-0.3, 0.2, 1.05)},
                             {0, 0, 255},
                             3,
                             false,
                             true,
                             0.01,
                             0});
  const cv::Mat image = renderScene(scene, frontOrtho(), smallConfig());
  const cv::Vec3b& hidden = image.at<cv::Vec3b>(120, 160);
  const cv::Vec3b& shown = image.at<cv::Vec3b>(120 - 15, 160);
  EXPECT_LT(hidden[1], 230);  // not the line's pure green
  EXPECT_NE(hidden, cv::Vec3b(0, 255, 0));
  EXPECT_EQ(shown, cv::Vec3b(255, 0, 0));  // BGR blue
  // Outside the box the hidden line is visible.
  EXPECT_EQ(image.at<cv::Vec3b>(120, 160 + 55), cv::Vec3b(0, 255, 0));
}

TEST(Renderer, ArmPlaneCameraLooksAlongThePlaneNormal) {
  ArmPosture arm;
  arm.p_s = Vector3d(0.0, 0.0, 1.3);
  arm.p_e = Vector3d(0.0, 0.25, 1.3);
  arm.p_h = Vector3d(0.0, 0.25, 1.55);
  const Camera cam = armPlaneCamera(arm, 0.8, Projection::orthographic, Vector3d::UnitX());
  const Vector3d view = (cam.W_target - cam.W_eye).normalized();
  EXPECT_NEAR(std::abs(view.x()), 1.0, 1e-12);
  EXPECT_GT(cam.W_eye.x(), cam.W_target.x());
  RenderScene scene;
  addArm(scene, arm);
  const cv::Mat image = renderScene(scene, cam, smallConfig());
  const cv::Rect box = cv::boundingRect(nonBackgroundMask(image));
  // The whole arm is in view, spanning about 0.25 m + radii (300 px/m) in both directions.
  EXPECT_GT(box.width, 80);
  EXPECT_GT(box.height, 80);
  EXPECT_GT(box.x, 0);
  EXPECT_LT(box.x + box.width, 320);
}

TEST(Renderer, BadInputsThrow) {
  RenderScene scene;
  scene.meshes.push_back(tubeAlongY(0.0, 1.0, 0.08, -0.2, 0.2, 8, 2));
  RenderConfig cfg = smallConfig();
  EXPECT_NO_THROW(renderScene(scene, frontOrtho(), cfg));

  RenderScene bad_index = scene;
  bad_index.meshes[0].triangles.push_back({0, 1, 9999});
  EXPECT_THROW(renderScene(bad_index, frontOrtho(), cfg), std::invalid_argument);

  RenderScene nan_vertex = scene;
  nan_vertex.meshes[0].W_vertices[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(renderScene(nan_vertex, frontOrtho(), cfg), std::invalid_argument);

  RenderScene bad_colours = scene;
  bad_colours.meshes[0].vertex_colours.assign(3, Colour{1, 2, 3});
  EXPECT_THROW(renderScene(bad_colours, frontOrtho(), cfg), std::invalid_argument);

  RenderScene bad_sphere;
  bad_sphere.spheres.push_back({Vector3d::Zero(), -1.0, {}});
  EXPECT_THROW(renderScene(bad_sphere, frontOrtho(), cfg), std::invalid_argument);

  Camera degenerate = frontOrtho();
  degenerate.W_eye = degenerate.W_target;
  EXPECT_THROW(renderScene(scene, degenerate, cfg), std::invalid_argument);
  Camera up_along_view = frontOrtho();
  up_along_view.W_up = Vector3d::UnitX();
  EXPECT_THROW(renderScene(scene, up_along_view, cfg), std::invalid_argument);

  RenderConfig tiny = cfg;
  tiny.width_px = 0;
  EXPECT_THROW(renderScene(scene, frontOrtho(), tiny), std::invalid_argument);
  RenderConfig bad_ss = cfg;
  bad_ss.supersample = 9;
  EXPECT_THROW(renderScene(scene, frontOrtho(), bad_ss), std::invalid_argument);

  EXPECT_THROW(addRing(scene, scene.meshes[0].W_vertices, {0, 1, 100000}), std::invalid_argument);
  EXPECT_THROW(addCloth(scene, scene.meshes[0].W_vertices, scene.meshes[0].triangles, {1, 0}),
               std::invalid_argument);
}

TEST(Renderer, OverlayDrawsTextInTheTopLeftCorner) {
  RenderScene scene;
  const cv::Mat plain = renderScene(scene, frontOrtho(), smallConfig());
  scene.overlay.time_s = 2.5;
  scene.overlay.outcome = "stuck at elbow";
  const cv::Mat with_text = renderScene(scene, frontOrtho(), smallConfig());
  cv::Mat diff;
  cv::absdiff(plain, with_text, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  const cv::Rect changed = cv::boundingRect(diff > 0);
  EXPECT_GT(changed.area(), 0);
  EXPECT_LT(changed.x, 40);
  EXPECT_LT(changed.y, 40);
  EXPECT_LT(changed.x + changed.width, 320 / 2 + 40);
}

class EpisodeImages : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ARMSCYE_BINARY_DIR) / "test_output" / "renderer_test";
    fs::create_directories(dir_);
  }
  fs::path dir_;
};

TEST_F(EpisodeImages, SnapshotIsWrittenAtomicallyAndReadsBack) {
  const cv::Mat image = renderScene(goldenScene(), goldenCamera(), smallConfig());
  const fs::path path = dir_ / "snapshot.png";
  writeImageAtomic(path.string(), image);
  const cv::Mat back = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(image, back, cv::NORM_INF), 0.0);
  EXPECT_FALSE(fs::exists(dir_ / ".snapshot.png.tmp"));
  EXPECT_THROW(writeImageAtomic((dir_ / "no_extension").string(), image), std::runtime_error);
  EXPECT_THROW(writeImageAtomic((dir_ / "empty.png").string(), cv::Mat()), std::runtime_error);
  EXPECT_THROW(writeImageAtomic((dir_ / "missing_dir" / "x.png").string(), image),
               std::runtime_error);
}

TEST_F(EpisodeImages, FilmstripTilesFramesWithLabels) {
  std::vector<cv::Mat> frames;
  frames.reserve(3);
  for (int i = 0; i < 3; ++i) {
    frames.emplace_back(48, 64, CV_8UC3, cv::Scalar(40 * i, 80, 200 - 40 * i));
  }
  FilmstripConfig cfg;
  cfg.gap_px = 4;
  cfg.label_height_px = 20;
  const cv::Mat strip = makeFilmstrip(frames, {"start", "elbow", "end"}, cfg);
  EXPECT_EQ(strip.cols, 3 * 64 + 4 * 4);
  EXPECT_EQ(strip.rows, 48 + 20 + 2 * 4);
  EXPECT_EQ(strip.at<cv::Vec3b>(4 + 10, 4 + 64 + 4 + 10), cv::Vec3b(40, 80, 160));
  cfg.columns = 2;
  cfg.tile_width_px = 32;
  const cv::Mat grid = makeFilmstrip(frames, {}, cfg);
  EXPECT_EQ(grid.cols, 2 * 32 + 3 * 4);
  EXPECT_EQ(grid.rows, 2 * 24 + 3 * 4);
  EXPECT_THROW(makeFilmstrip({}, {}, cfg), std::invalid_argument);
  EXPECT_THROW(makeFilmstrip(frames, {"one"}, cfg), std::invalid_argument);
  frames.emplace_back(10, 10, CV_8UC3);
  EXPECT_THROW(makeFilmstrip(frames, {}, cfg), std::invalid_argument);
}

TEST_F(EpisodeImages, VideoIsWrittenAsMjpgAvi) {
  const fs::path path = dir_ / "episode.avi";
  fs::remove(path);
  {
    VideoRecorder video(path.string(), 30.0, cv::Size(320, 240));
    RenderScene scene = goldenScene();
    for (int k = 0; k < 5; ++k) {
      scene.overlay.time_s = k / 30.0;
      video.write(renderScene(scene, goldenCamera(), smallConfig()));
    }
    EXPECT_THROW(video.write(cv::Mat(10, 10, CV_8UC3)), std::invalid_argument);
    EXPECT_EQ(video.framesWritten(), 5);
    EXPECT_FALSE(fs::exists(path));  // still under the temporary name
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_GT(fs::file_size(path), 1000u);
  EXPECT_THROW(VideoRecorder(path.string(), 0.0, cv::Size(320, 240)), std::invalid_argument);
}

TEST(Psnr, IdenticalIsInfiniteAndNoiseIsFinite) {
  cv::Mat a(20, 20, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat b = a.clone();
  EXPECT_TRUE(std::isinf(psnr(a, b)));
  b.at<cv::Vec3b>(3, 3) = cv::Vec3b(110, 100, 100);
  EXPECT_GT(psnr(a, b), 40.0);
  EXPECT_THROW(psnr(a, cv::Mat(10, 10, CV_8UC3)), std::invalid_argument);
}

// A see-through box in front of a red sphere lets the sphere show; an opaque one hides it; a
// see-through box behind an opaque shape does not paint over it.
TEST(Renderer, TranslucentShapesShowWhatIsBehindThem) {
  const Camera cam = presetCamera(CameraPreset::front, Vector3d::Zero(), 1.0);
  auto scene = [](double opacity) {
    RenderScene s;
    s.spheres.push_back({Vector3d::Zero(), 0.2, {230, 20, 20}});
    Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
    box.translation() = Vector3d(0.5, 0.0, 0.0);  // between the camera (+x) and the sphere
    s.boxes.push_back({box, Vector3d(0.05, 0.8, 0.8), {240, 240, 240}, opacity});
    return s;
  };
  auto reddish = [](const cv::Mat& img) {
    cv::Mat c[3], mask;
    cv::split(img, c);  // BGR
    mask = (c[2] > c[1] + 40) & (c[2] > c[0] + 40);
    return cv::countNonZero(mask);
  };
  EXPECT_EQ(reddish(renderScene(scene(1.0), cam, smallConfig())), 0);
  EXPECT_GT(reddish(renderScene(scene(0.3), cam, smallConfig())), 3000);
  RenderScene behind = scene(0.3);
  behind.boxes[0].W_T_B.translation() = Vector3d(-0.5, 0.0, 0.0);
  RenderScene none = behind;
  none.boxes.clear();
  const cv::Rect centre(150, 110, 20, 20);
  EXPECT_EQ(cv::norm(renderScene(behind, cam, smallConfig())(centre),
                     renderScene(none, cam, smallConfig())(centre), cv::NORM_INF),
            0.0);
  RenderScene bad = scene(1.5);
  EXPECT_THROW(renderScene(bad, cam, smallConfig()), std::invalid_argument);
}

// The scale: exact for an orthographic camera; at the target's depth a sphere of known radius
// spans the diameter the scale predicts in a perspective view.
TEST(Renderer, PixelsPerMetreMatchesTheDrawnSize) {
  Camera ortho = presetCamera(CameraPreset::front, Vector3d::Zero(), 1.2);
  EXPECT_NEAR(pixelsPerMetre(ortho, 240), 200.0, 1e-9);
  const Camera persp =
      presetCamera(CameraPreset::front, Vector3d::Zero(), 1.2, Projection::perspective, 3.0);
  RenderScene s;
  s.spheres.push_back({Vector3d::Zero(), 0.1, {30, 30, 30}});
  RenderConfig cfg = smallConfig();
  cfg.sphere_segments = 64;
  const cv::Rect box = cv::boundingRect(nonBackgroundMask(renderScene(s, persp, cfg)));
  // A near sphere's outline is a little wider than its diameter at the centre's depth.
  EXPECT_NEAR(box.width, 0.2 * pixelsPerMetre(persp, cfg.height_px), 3.0);
  EXPECT_THROW(
      pixelsPerMetre(Camera{Projection::perspective, Vector3d::Zero(), Vector3d::Zero()}, 240),
      std::invalid_argument);
}

// Legend (bottom left), scale bar (bottom right) and a see-through cylinder over the scene.
TEST(RendererGolden, OverlayLegendScaleBarAndTranslucency) {
  RenderScene scene = goldenScene();
  scene.cylinders.back().opacity = 0.35;
  scene.overlay.legend = {{"executed path", {200, 30, 30}, true},
                          {"ring", {250, 215, 0}, true},
                          {"estimate", {40, 160, 60}, false}};
  scene.overlay.scale_bar_m = 0.1;
  RenderConfig cfg = smallConfig();
  cfg.supersample = 2;
  cfg.overlay_font_scale = 0.4;
  EXPECT_TRUE(golden::matchesGolden(renderScene(scene, goldenCamera(), cfg), "render_overlay"));
}

}  // namespace
}  // namespace armscye
