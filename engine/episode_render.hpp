// Pictures of a running episode: the whole scene (sleeve with the armscye ring highlighted, the
// arm, both Pandas, gripper and soft hand, the planned, look-ahead and executed gripper paths,
// the estimated elbow) with an overlay of time, ring progress, psi and the outcome.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/episode.hpp"
#include "engine/renderer.hpp"

namespace armscye {

enum class EpisodeView { kArmPlane, kFront, kSide, kTop };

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
