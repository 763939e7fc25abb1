#include "engine/episode/episode_render.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include "engine/report/figures.hpp"

namespace armscye {

void addPandaLinks(RenderScene& scene, const PandaModel& model,
                   const std::vector<Eigen::Isometry3d>& O_T_L, const Eigen::Isometry3d& W_T_O,
                   Colour colour, double opacity) {
  if (O_T_L.size() != model.linkNames().size()) {
    throw std::invalid_argument("addPandaLinks: " + std::to_string(O_T_L.size()) +
                                " link poses for " + std::to_string(model.linkNames().size()) +
                                " links");
  }
  for (const auto& shape : model.collisionShapes()) {
    const Eigen::Isometry3d W_T_S =
        W_T_O * O_T_L[static_cast<std::size_t>(shape.frame)] * shape.L_T_S;
    switch (shape.type) {
      case PandaCollisionShape::Type::sphere:
        scene.spheres.push_back({W_T_S.translation(), shape.size.x(), colour, opacity});
        break;
      case PandaCollisionShape::Type::cylinder:
        scene.cylinders.push_back({W_T_S, shape.size.x(), shape.size.y(), colour, opacity});
        break;
      case PandaCollisionShape::Type::box:
        scene.boxes.push_back({W_T_S, shape.size, colour, opacity});
        break;
    }
  }
}

void addPanda(RenderScene& scene, const PandaModel& model, PandaData& data, const Vector7d& q,
              const Eigen::Isometry3d& W_T_O, Colour colour, double opacity) {
  std::vector<Eigen::Isometry3d> O_T_L(model.linkNames().size());
  for (std::size_t i = 0; i < O_T_L.size(); ++i) {
    O_T_L[i] = linkPose(model, data, q, static_cast<int>(i));
  }
  addPandaLinks(scene, model, O_T_L, W_T_O, colour, opacity);
}

namespace {

const Colour kExecuted{200, 30, 30};
const Colour kPlanned{60, 60, 200};
const Colour kLookahead{245, 150, 20};
const Colour kRing{250, 215, 0};
const Colour kElbowEstimate{40, 160, 60};

// Opacity of the shapes added to `scene` since the counts in `from`.
struct ShapeCounts {
  std::size_t spheres, capsules, boxes, cylinders;
};
ShapeCounts counts(const RenderScene& s) {
  return {s.spheres.size(), s.capsules.size(), s.boxes.size(), s.cylinders.size()};
}
void setOpacitySince(RenderScene& s, const ShapeCounts& from, double opacity) {
  for (std::size_t i = from.spheres; i < s.spheres.size(); ++i)
    s.spheres[i].opacity = opacity;
  for (std::size_t i = from.capsules; i < s.capsules.size(); ++i)
    s.capsules[i].opacity = opacity;
  for (std::size_t i = from.boxes; i < s.boxes.size(); ++i)
    s.boxes[i].opacity = opacity;
  for (std::size_t i = from.cylinders; i < s.cylinders.size(); ++i)
    s.cylinders[i].opacity = opacity;
}

}  // namespace

std::vector<OverlayLegendItem> episodeLegend() {
  return {{"executed gripper path", kExecuted, true},
          {"planned path (initial estimate)", kPlanned, true},
          {"look-ahead (guard)", kLookahead, true},
          {"armscye ring", kRing, true},
          {"estimated elbow", kElbowEstimate, false}};
}

EpisodeView episodeViewFromName(const std::string& name) {
  if (name == "arm_plane")
    return EpisodeView::arm_plane;
  if (name == "front")
    return EpisodeView::front;
  if (name == "side")
    return EpisodeView::side;
  if (name == "top")
    return EpisodeView::top;
  throw std::invalid_argument("unknown view '" + name + "' (expected arm_plane, front, side, top)");
}

Camera episodeCamera(const Episode& episode, EpisodeView view) {
  const ArmPosture& P = episode.scene().model().W_posture0;
  const Eigen::Vector3d centre = (P.p_s + P.p_e + P.p_h) / 3.0;
  const double extent = 0.9;
  switch (view) {
    case EpisodeView::arm_plane:
      return armPlaneCamera(P, extent, Projection::perspective, Eigen::Vector3d::UnitZ());
    case EpisodeView::front:
      return presetCamera(CameraPreset::front, centre, extent, Projection::perspective);
    case EpisodeView::side:
      return presetCamera(CameraPreset::side, centre, extent, Projection::perspective);
    case EpisodeView::top:
      return presetCamera(CameraPreset::top, centre, extent, Projection::perspective);
  }
  return presetCamera(CameraPreset::front, centre, extent);
}

RenderScene episodeRenderScene(const Episode& episode, const EpisodeRenderStyle& style) {
  for (double a : {style.robot_opacity, style.cloth_opacity}) {
    if (!(a >= 0.0 && a <= 1.0))
      throw std::invalid_argument("episodeRenderScene: opacities must be in [0, 1]");
  }
  if (!(std::isfinite(style.scale_bar_m) && style.scale_bar_m >= 0.0))
    throw std::invalid_argument("episodeRenderScene: scale_bar_m must be finite and >= 0");
  const DressingScene& sc = episode.scene();
  const SceneModel& m = sc.model();
  RenderScene scene;
  addArm(scene, sc.groundTruth(), m.config.arm_body.radii);
  if (m.with_torso) {  // the cloth's trunk and girdle, a shade darker than the arm
    const Colour torso{150, 120, 105};
    scene.boxes.push_back({m.W_torso.W_T_trunk, 2.0 * m.W_torso.trunk_half_extents, torso});
    scene.capsules.push_back(
        {m.W_torso.W_p_girdle_a, m.W_torso.W_p_girdle_b, m.W_torso.girdle_radius, torso});
  }
  if (const ClothWorld* cloth = sc.cloth()) {
    addCloth(scene, cloth->nodePositions(), m.garment.triangles, m.garment.armscye_tagged);
    scene.meshes.back().opacity = style.cloth_opacity;
    addRing(scene, cloth->nodePositions(), cloth->armscyeRing(), kRing);
  }
  const ShapeCounts before_robots = counts(scene);
  PandaData data(*m.panda);
  addPanda(scene, *m.panda, data, sc.robotI().q(), m.config.W_T_B_I);
  addPanda(scene, *m.panda, data, sc.robotD().q(), m.config.W_T_B_D);
  addGripper(scene, sc.robotD().tcpPoseW());
  addSoftHand(scene, sc.robotI().tcpPoseW());
  setOpacitySince(scene, before_robots, style.robot_opacity);

  const EpisodeResult& r = episode.result();
  if (!r.W_planned.empty())
    addPath(scene, r.W_planned, kPlanned, 2);
  if (!episode.lookahead().empty())
    addPath(scene, episode.lookahead(), kLookahead, 2);
  std::vector<Eigen::Vector3d> executed;
  executed.reserve(r.samples.size());
  for (const EpisodeSample& s : r.samples)
    executed.push_back(s.W_p_gripper);
  if (executed.size() > 1)
    addPath(scene, executed, kExecuted, 3);
  // the estimated elbow: a dot on top (a sphere would sit inside the skin one when exact)
  ScenePolyline elbow;
  elbow.W_points = {episode.estimateWorld().p_e};
  elbow.colour = kElbowEstimate;
  elbow.on_top = true;
  elbow.marker_radius_px = 5;
  scene.polylines.push_back(std::move(elbow));

  if (!r.samples.empty()) {
    const EpisodeSample& s = r.samples.back();
    scene.overlay.time_s = s.t;
    scene.overlay.progress = s.s_ring;
    scene.overlay.psi_rad = s.psi;
    scene.overlay.extra_lines.push_back(
        "policy " + std::string(policyTypeName(episode.scenario().policy.type)));
  }
  if (episode.done())
    scene.overlay.outcome = outcomeName(r.outcome);
  if (style.legend)
    scene.overlay.legend = episodeLegend();
  scene.overlay.scale_bar_m = style.scale_bar_m;
  scene.overlay.scale_bar_note = " at the arm";  // the episode cameras look at the arm
  return scene;
}

cv::Mat renderEpisode(const Episode& episode, const Camera& camera, const RenderConfig& config,
                      const EpisodeRenderStyle& style) {
  return renderScene(episodeRenderScene(episode, style), camera, config);
}

cv::Mat episodeTimeSeriesFigure(const EpisodeResult& result, const std::string& title, int width_px,
                                int height_px) {
  const auto& samples = result.samples;
  if (samples.size() < 2) {
    throw std::invalid_argument("episodeTimeSeriesFigure: " + std::to_string(samples.size()) +
                                " samples (need at least 2)");
  }
  constexpr double kDeg = 180.0 / std::numbers::pi;
  Series ring, ring_min, ring_max, policy, psi, psi_est, pull, on_arm;
  ring.label = "ring centroid";
  ring_min.label = "least / most advanced ring node";
  policy.label = "policy phase";
  psi.label = "true";
  psi_est.label = "estimated";
  pull.label = "pull on the dressing gripper (filtered)";
  on_arm.label = "cloth on the arm (estimate)";
  ring.colour = paletteColour(0);
  ring_min.colour = ring_max.colour = Colour{120, 160, 210};
  ring_min.line = ring_max.line = LineStyle::dotted;
  ring_min.thickness_px = ring_max.thickness_px = 1;
  policy.colour = Colour{90, 90, 90};
  policy.line = LineStyle::dashed;
  psi.colour = paletteColour(3);
  psi_est.colour = paletteColour(3);
  psi_est.line = LineStyle::dashed;
  pull.colour = paletteColour(4);
  on_arm.colour = paletteColour(2);
  for (const EpisodeSample& s : samples) {
    for (Series* series : {&ring, &ring_min, &ring_max, &policy, &psi, &psi_est, &pull, &on_arm})
      series->x.push_back(s.t);
    ring.y.push_back(s.s_ring);
    ring_min.y.push_back(s.s_ring_min);
    ring_max.y.push_back(s.s_ring_max);
    policy.y.push_back(s.s_policy);
    psi.y.push_back(s.psi * kDeg);
    psi_est.y.push_back(s.psi_estimate * kDeg);
    pull.y.push_back(s.pull);
    on_arm.y.push_back(s.force_on_arm);
  }
  PanelPlotConfig pc;
  pc.plot.width_px = width_px;
  pc.plot.height_px = height_px;
  pc.plot.font_scale = 0.6 * std::clamp(width_px / 1000.0, 0.6, 1.5);  // text follows the size
  pc.plot.title = title.empty() ? "Episode: " + outcomeName(result.outcome) : title;
  pc.plot.x_label = "t [s]";
  pc.plot.caption =
      "Progress along the arm (0 hand, 1 shoulder) of the armscye ring and of the policy; the "
      "elbow angle, true and as the estimator sees it; force magnitudes. Dashed verticals: the "
      "first event of each type.";
  std::set<std::string> seen;
  for (const EpisodeEvent& e : result.events) {
    if (seen.insert(e.type).second && std::isfinite(e.t))
      pc.x_markers.push_back({e.t, e.type, {110, 110, 110}});
  }
  const std::vector<Panel> panels = {{{ring, ring_min, ring_max, policy}, "progress s [-]", {}, {}},
                                     {{psi, psi_est}, "elbow angle psi [deg]", {}, {}},
                                     {{pull, on_arm}, "force magnitude [N]", {}, {}}};
  return panelPlot(panels, pc);
}

}  // namespace armscye
