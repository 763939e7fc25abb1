// armscye-dress: one closed-loop dressing episode from a scenario file.
//   armscye-dress --scenario S.yaml --out DIR [--render none|snapshots|video] [--view arm_plane]
// Writes DIR/results.json (label, events, metrics), DIR/timeseries.csv and, unless --render
// none, DIR/start.png, DIR/elbow.png (when the ring reached the elbow), DIR/end.png and
// DIR/filmstrip.png; --render video adds DIR/episode.avi (MJPG, 30 frames per simulated
// second, 640 x 360 by default). Exit status: 0 when the episode ended with any label, 2 on a bad
// scenario, 1 on an internal error.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "engine/episode/episode.hpp"
#include "engine/episode/episode_render.hpp"
#include "engine/episode/episode_report.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/report/figures.hpp"

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace armscye;
  CLI::App app("One closed-loop dressing episode", "armscye-dress");
  std::string scenario_path;
  std::string out = "out/dress";
  std::string render = "snapshots";
  std::string view = "arm_plane";
  int width = 960;
  int height = 540;
  double fps = 30.0;
  int video_width = 640;
  int video_height = 360;
  bool quiet = false;
  app.add_option("--scenario", scenario_path, "scenario YAML")->required();
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_option("--render", render, "none | snapshots | video")
      ->check(CLI::IsMember({"none", "snapshots", "video"}))
      ->capture_default_str();
  app.add_option("--view", view, "arm_plane | front | side | top")
      ->check(CLI::IsMember({"arm_plane", "front", "side", "top"}))
      ->capture_default_str();
  app.add_option("--width", width, "image width [px]")->check(CLI::Range(64, 4096));
  app.add_option("--height", height, "image height [px]")->check(CLI::Range(64, 4096));
  app.add_option("--video-width", video_width, "video frame width [px]")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  app.add_option("--video-height", video_height, "video frame height [px]")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  app.add_option("--fps", fps, "video frames per simulated second")->check(CLI::Range(1.0, 240.0));
  app.add_flag("--quiet", quiet, "no progress lines");
  return runCli(app, argc, argv, [&]() -> int {
    Scenario scenario;
    std::unique_ptr<Episode> episode;
    try {
      scenario = loadScenario(scenario_path);
      episode = std::make_unique<Episode>(scenario, makePolicy(scenario));
    } catch (const ScenarioError& e) {
      throw InputError(e.what());
    } catch (const std::runtime_error& e) {
      // placement (robot IK), mesh loading and grasp problems are scenario problems too
      throw InputError(scenario_path + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw InputError(scenario_path + ": " + e.what());
    }
    std::filesystem::create_directories(out);
    const auto path = [&](const char* name) {
      return (std::filesystem::path(out) / name).string();
    };

    RenderConfig rc;
    rc.width_px = width;
    rc.height_px = height;
    const bool pictures = render != "none";
    const Camera camera = episodeCamera(*episode, episodeViewFromName(view));
    std::vector<cv::Mat> strip;
    std::vector<std::string> labels;
    std::unique_ptr<VideoRecorder> video;
    const auto snap = [&](const char* file, const std::string& label) {
      cv::Mat img = renderEpisode(*episode, camera, rc);
      writeImageAtomic(path(file), img);
      strip.push_back(img);
      labels.push_back(label);
    };
    if (pictures)
      snap("start.png", "start");
    RenderConfig vc = rc;
    vc.width_px = video_width;
    vc.height_px = video_height;
    if (render == "video")
      video = std::make_unique<VideoRecorder>(path("episode.avi"), fps,
                                              cv::Size(video_width, video_height));

    bool elbow_shot = false;
    long long frame = 0;
    double next_print = 1.0;
    while (episode->step()) {
      const double t = episode->scene().time();
      if (pictures && !elbow_shot) {
        for (const EpisodeEvent& e : episode->result().events) {
          if (e.type == "elbow_passage") {
            snap("elbow.png", "elbow");
            elbow_shot = true;
          }
        }
      }
      if (video && t + 1e-9 >= static_cast<double>(frame) / fps) {
        video->write(renderEpisode(*episode, camera, vc));
        ++frame;
      }
      if (!quiet && t >= next_print) {
        const EpisodeSample& s = episode->result().samples.back();
        std::printf("t %5.1f s  ring s %.3f  policy s %.3f  psi %.1f deg  pull %.2f N\n", t,
                    s.s_ring, s.s_policy, s.psi * 57.29577951308232, s.pull);
        std::fflush(stdout);
        next_print += 1.0;
      }
    }
    const EpisodeResult& r = episode->result();
    if (pictures) {
      snap("end.png", "end: " + outcomeName(r.outcome));
      FilmstripConfig fc;
      fc.tile_width_px = 480;
      writeImageAtomic(path("filmstrip.png"), makeFilmstrip(strip, labels, fc));
    }
    if (video) {
      video->write(renderEpisode(*episode, camera, vc));
      video->close();
    }
    writeEpisodeOutputs(out, scenario, r);
    std::printf(
        "%s: %s (%s)\n  ring progress %.3f, psi %.1f -> %.1f deg, estimator error max %.1f "
        "mm, peak pull %.2f N, sim %.2f s, wall %.2f s\n",
        out.c_str(), outcomeName(r.outcome).c_str(), r.detail.c_str(), r.metrics.progress_final,
        r.metrics.psi_initial_deg, r.metrics.psi_final_deg,
        r.metrics.estimator_error_max_m * 1000.0, r.metrics.peak_pull_N, r.metrics.sim_time_s,
        r.metrics.wall_time_s);
    return 0;
  });
}
