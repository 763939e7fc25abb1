// Pictures of a running episode: the whole scene (sleeve with the armscye ring highlighted, the
// arm, both Pandas, gripper and soft hand, the planned, look-ahead and executed gripper paths,
// the estimated elbow) with an overlay of time, ring progress, psi and the outcome, a legend of
// the paths and a scale bar. By default the robots are drawn see-through and the sleeve half
// see-through, so that neither hides the arm in any view. And the episode's time series as a
// figure: progress, elbow angle and forces over time.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/episode/episode.hpp"
#include "engine/report/renderer.hpp"
#include "engine/sim/panda_model.hpp"

namespace armscye {

/// The Panda's URDF collision primitives at the given link poses. `O_T_L` holds one pose per
/// model.linkNames() entry (base frame O), `W_T_O` places the base in the world.
void addPandaLinks(RenderScene& scene, const PandaModel& model,
                   const std::vector<Eigen::Isometry3d>& O_T_L, const Eigen::Isometry3d& W_T_O,
                   Colour colour = {235, 235, 235}, double opacity = 1.0);

/// Same at joint angles q (forward kinematics through `data`).
void addPanda(RenderScene& scene, const PandaModel& model, PandaData& data, const Vector7d& q,
              const Eigen::Isometry3d& W_T_O, Colour colour = {235, 235, 235},
              double opacity = 1.0);

enum class EpisodeView { arm_plane, front, side, top };

/// How the episode's scene is drawn.
struct EpisodeRenderStyle {
  double robot_opacity = 0.3;   ///< both Pandas, the gripper and the soft hand [0, 1]
  double cloth_opacity = 0.65;  ///< the sleeve [0, 1] (two-sided: about 0.88 where doubled)
  bool legend = true;           ///< the paths' legend, bottom left
  double scale_bar_m = 0.1;     ///< scale bar length [m]; 0 = none
};

/// The colours of the episode picture's paths and markers, as its legend names them.
std::vector<OverlayLegendItem> episodeLegend();

/// Parses "arm_plane", "front", "side", "top"; throws std::invalid_argument otherwise.
EpisodeView episodeViewFromName(const std::string& name);

/// A camera framing the initial arm and both robots' working area.
Camera episodeCamera(const Episode& episode, EpisodeView view);

/// The scene graph of the episode now.
RenderScene episodeRenderScene(const Episode& episode, const EpisodeRenderStyle& style = {});

/// Renders the episode now through `camera`.
cv::Mat renderEpisode(const Episode& episode, const Camera& camera, const RenderConfig& config = {},
                      const EpisodeRenderStyle& style = {});

/// The time series of an episode as three stacked panels over t [s]: dressing progress (ring
/// centroid, its least and most advanced node, the policy's phase) [-], the elbow angle psi
/// (true, estimated) [deg], and the force magnitudes (filtered pull on the dressing gripper,
/// the cloth-on-arm estimate) [N]; the first event of each type as a vertical line. Throws
/// std::invalid_argument when `result` has fewer than two samples.
cv::Mat episodeTimeSeriesFigure(const EpisodeResult& result, const std::string& title = "",
                                int width_px = 1200, int height_px = 900);

}  // namespace armscye
