// Pictures of a running episode: the whole scene (sleeve with the armscye ring highlighted, the
// arm, both Pandas, gripper and soft hand, the planned, look-ahead and executed gripper paths,
// the estimated elbow) with an overlay of time, ring progress, psi and the outcome.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/episode/episode.hpp"
#include "engine/report/renderer.hpp"
#include "engine/sim/panda_model.hpp"

namespace armscye {

/// The Panda's URDF collision primitives at the given link poses. `O_T_L` holds one pose per
/// model.linkNames() entry (base frame O), `W_T_O` places the base in the world.
void addPandaLinks(RenderScene& scene, const PandaModel& model,
                   const std::vector<Eigen::Isometry3d>& O_T_L, const Eigen::Isometry3d& W_T_O,
                   Colour colour = {235, 235, 235});

/// Same at joint angles q (forward kinematics through `data`).
void addPanda(RenderScene& scene, const PandaModel& model, PandaData& data, const Vector7d& q,
              const Eigen::Isometry3d& W_T_O, Colour colour = {235, 235, 235});

enum class EpisodeView { arm_plane, front, side, top };

/// Parses "arm_plane", "front", "side", "top"; throws std::invalid_argument otherwise.
EpisodeView episodeViewFromName(const std::string& name);

/// A camera framing the initial arm and both robots' working area.
Camera episodeCamera(const Episode& episode, EpisodeView view);

/// The scene graph of the episode now.
RenderScene episodeRenderScene(const Episode& episode);

/// Renders the episode now through `camera`.
cv::Mat renderEpisode(const Episode& episode, const Camera& camera,
                      const RenderConfig& config = {});

}  // namespace armscye
