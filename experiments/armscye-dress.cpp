// armscye-dress: one closed-loop dressing episode from a scenario file.
//   armscye-dress [--scenario S.yaml|NAME] --out DIR [--render none|snapshots|video] [--view ...]
//                 [--geometry-interval S | --no-geometry] [--seed S] [--set key=value ...]
// Writes DIR/results.json (label, events, metrics), DIR/timeseries.csv, the geometry
// DIR/geometry_{t,nodes,skeleton,ring,triangles}.npy (cloth nodes and true/estimated skeleton at
// every sample, or every S seconds; engine/episode/geometry.md) unless --no-geometry, and, unless
// --render none, DIR/start.png, DIR/elbow.png (when the ring reached the elbow), DIR/end.png and
// DIR/filmstrip.png and DIR/timeseries.png (progress, psi and forces over time); --render video
// adds DIR/episode.avi (MJPG, 30 frames per simulated second, 640 x 360 by default). --seed
// replaces the scenario's seed, --set a dotted scenario key (validated like the file's). What an
// earlier run left in DIR under these names is removed first. Exit status: 0 when the episode
// ended with any label, 2 on a bad scenario, 3 when a valid scenario's scene cannot be built, 1
// on an internal error.
//   armscye-dress --check S1.yaml [S2.yaml ...]
// validates each scenario as a run would (the file, its keys, the files it names: the policy,
// the garment mesh with its size warnings) without building a scene, prints one JSON line per file
// ({"scenario", "valid", "error"}) and exits 2 when any is invalid: armscye-sweep checks every job
// this way before it runs any.
//   armscye-dress --keys-markdown
// prints the reference of every scenario key (Markdown, the generated part of
// docs/scenario-keys.md) and runs nothing.
#include <cstdint>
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
#include "engine/episode/open_episode.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/episode/scenario_keys.hpp"
#include "engine/io/asset_dir.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/report/figures.hpp"
#include "engine/sim/garment_frame.hpp"
#include "engine/studies/experiment_support.hpp"

#include <nlohmann/json.hpp>

namespace {

using namespace armscye;

struct DressConfig {
  std::string scenario_path;         ///< scenario YAML or shipped name; empty: "default"
  std::string out = "out/dress";     ///< output folder
  std::string render = "snapshots";  ///< none | snapshots | video
  std::string view = "arm_plane";    ///< arm_plane | front | side | top
  int width = 960;                   ///< image width [px]
  int height = 540;                  ///< image height [px]
  double fps = 30.0;                 ///< video frames per simulated second
  int video_width = 640;             ///< video frame width [px]
  int video_height = 360;            ///< video frame height [px]
  bool quiet = false;                ///< no progress lines
  /// Geometry export (geometry_*.npy): on by default for one episode; sweeps pass --no-geometry.
  bool geometry = true;
  double geometry_interval_s = 0.0;   ///< between geometry samples [s]; 0 = every sample
  std::optional<std::uint64_t> seed;  ///< replaces the scenario's seed
  std::vector<std::string> set;       ///< "dotted.key=value" scenario overrides
  std::vector<std::string> check;     ///< --check: scenario files to validate; nothing runs
  bool keys_markdown = false;         ///< print the scenario key reference; nothing runs
};

// Every name armscye-dress writes into its folder (a used folder is cleared of these first).
const std::vector<std::string> kDressOutputs = {"results.json",  "timeseries.csv", "geometry_*.npy",
                                                "start.png",     "elbow.png",      "end.png",
                                                "filmstrip.png", "timeseries.png", "episode.avi"};

void addOptions(CLI::App& app, DressConfig& c) {
  app.add_option("--scenario", c.scenario_path,
                 "scenario YAML, or a shipped scenario's name (default: the shipped default)");
  app.add_option("--check", c.check,
                 "validate these scenario files, print one JSON line each, run nothing");
  app.add_flag("--keys-markdown", c.keys_markdown,
               "print every scenario key (Markdown, as in docs/scenario-keys.md), run nothing");
  app.add_option("--out", c.out, "output folder")->capture_default_str();
  app.add_option("--render", c.render, "none | snapshots | video")
      ->check(CLI::IsMember({"none", "snapshots", "video"}))
      ->capture_default_str();
  app.add_option("--view", c.view, "arm_plane | front | side | top")
      ->check(CLI::IsMember({"arm_plane", "front", "side", "top"}))
      ->capture_default_str();
  app.add_option("--width", c.width, "image width [px]")->check(CLI::Range(64, 4096));
  app.add_option("--height", c.height, "image height [px]")->check(CLI::Range(64, 4096));
  app.add_option("--video-width", c.video_width, "video frame width [px]")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  app.add_option("--video-height", c.video_height, "video frame height [px]")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  app.add_option("--fps", c.fps, "video frames per simulated second")
      ->check(CLI::Range(1.0, 240.0));
  app.add_flag("--quiet", c.quiet, "no progress lines");
  app.add_option("--geometry-interval", c.geometry_interval_s,
                 "seconds between geometry samples (geometry_*.npy); 0 = every sample")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_flag("!--no-geometry", c.geometry, "do not write geometry_*.npy");
  app.add_option_function<std::uint64_t>(
      "--seed", [&c](const std::uint64_t& v) { c.seed = v; }, "replaces the scenario's seed");
  app.add_option("--set", c.set,
                 "KEY=VALUE: sets a dotted scenario key (posture.elbow_angle_deg=90), validated "
                 "like the file's keys; repeatable")
      ->take_all();
}

// --seed and --set as the loader's overrides; a bad --set is bad input (exit 2).
ScenarioOverrides scenarioOverrides(const DressConfig& c) {
  ScenarioOverrides overrides;
  overrides.seed = c.seed;
  for (const std::string& kv : c.set)
    overrides.set.push_back(splitKeyValue(kv, "--set"));
  return overrides;
}

// The pictures of an episode: snapshots (start, elbow, end, filmstrip) and the video.
class EpisodePictures {
 public:
  EpisodePictures(const DressConfig& c, const Episode& episode)
      : c_(c), episode_(episode), camera_(episodeCamera(episode, episodeViewFromName(c.view))) {
    rc_.width_px = c.width;
    rc_.height_px = c.height;
    vc_ = rc_;
    vc_.width_px = c.video_width;
    vc_.height_px = c.video_height;
    if (snapshots())
      snap("start.png", "start");
    if (c.render == "video")
      video_ = std::make_unique<VideoRecorder>(path("episode.avi"), c.fps,
                                               cv::Size(c.video_width, c.video_height));
  }

  // After each step: the elbow snapshot at the first elbow passage, video frames on time.
  void afterStep(double t) {
    if (snapshots() && !elbow_shot_) {
      for (const EpisodeEvent& e : episode_.result().events) {
        if (e.type == "elbow_passage") {
          snap("elbow.png", "elbow");
          elbow_shot_ = true;
        }
      }
    }
    if (video_ && t + 1e-9 >= static_cast<double>(frame_) / c_.fps) {
      video_->write(renderEpisode(episode_, camera_, vc_));
      ++frame_;
    }
  }

  void finish() {
    if (snapshots()) {
      snap("end.png", "end: " + outcomeName(episode_.result().outcome));
      FilmstripConfig fc;
      fc.tile_width_px = 480;
      writeImageAtomic(path("filmstrip.png"), makeFilmstrip(strip_, labels_, fc));
      if (episode_.result().samples.size() > 1)
        writeImageAtomic(path("timeseries.png"), episodeTimeSeriesFigure(episode_.result()));
    }
    if (video_) {
      video_->write(renderEpisode(episode_, camera_, vc_));
      video_->close();
    }
  }

 private:
  bool snapshots() const { return c_.render != "none"; }
  std::string path(const char* name) const {
    return (std::filesystem::path(c_.out) / name).string();
  }
  void snap(const char* file, const std::string& label) {
    cv::Mat img = renderEpisode(episode_, camera_, rc_);
    writeImageAtomic(path(file), img);
    strip_.push_back(img);
    labels_.push_back(label);
  }

  const DressConfig& c_;
  const Episode& episode_;
  Camera camera_;
  RenderConfig rc_, vc_;
  std::vector<cv::Mat> strip_;
  std::vector<std::string> labels_;
  std::unique_ptr<VideoRecorder> video_;
  bool elbow_shot_ = false;
  long long frame_ = 0;
};

void printSummary(const std::string& out, const EpisodeResult& r) {
  std::printf(
      "%s: %s (%s)\n  ring progress %.3f, psi %.1f -> %.1f deg, estimator error max %.1f "
      "mm, peak pull %.2f N, sim %.2f s, wall %.2f s\n",
      out.c_str(), outcomeName(r.outcome).c_str(), r.detail.c_str(), r.metrics.progress_final,
      r.metrics.psi_initial_deg, r.metrics.psi_final_deg, r.metrics.estimator_error_max_m * 1000.0,
      r.metrics.peak_pull_N, r.metrics.sim_time_s, r.metrics.wall_time_s);
}

// --check: each file as openEpisode reads it, without the scene; one JSON line per file.
int check(const std::vector<std::string>& files) {
  int status = 0;
  for (const std::string& f : files) {
    nlohmann::json line = {{"scenario", f}, {"valid", true}};
    try {
      const Scenario scenario = loadScenario(f);
      (void)makePolicy(scenario);
      if (!scenario.scene.garment_file.empty()) {  // a mesh that loads, and looks like a sleeve
        std::vector<std::string> warnings;
        MeshLoadOptions options;
        options.grasp_point = scenario.scene.armscye_point;
        (void)loadGarmentFile(scenario.scene.garment_file, options, scenario.scene.garment_frame,
                              &warnings);
        if (!warnings.empty())
          line["warnings"] = warnings;
      }
    } catch (const std::exception& e) {
      const std::string what = e.what();
      line["valid"] = false;
      line["error"] = what.rfind(f, 0) == 0 ? what : f + ": " + what;
      status = kExitBadInput;
    }
    std::printf("%s\n", line.dump().c_str());
  }
  std::fflush(stdout);
  return status;
}

// --scenario: a file, or the name of a shipped scenario (assets/scenarios/NAME.yaml: "default",
// "demo_search"), so an installed program needs no path; left out, the shipped default.
std::string scenarioFile(const std::string& arg) {
  const std::string name = arg.empty() ? "default" : arg;
  if (std::filesystem::exists(name) || name.find('/') != std::string::npos ||
      std::filesystem::path(name).has_extension())
    return name;  // a file (a missing one is reported by the loader, with its path)
  const std::filesystem::path shipped = assetPath("scenarios/" + name + ".yaml");
  if (!std::filesystem::exists(shipped))
    throw InputError("--scenario " + name +
                     ": no such file and no shipped scenario of that name (" +
                     shipped.parent_path().string() + " holds default, demo_search)");
  return shipped.string();
}

int run(const DressConfig& c) {
  if (c.keys_markdown) {
    std::fputs(scenarioKeyMarkdown().c_str(), stdout);
    return 0;
  }
  if (!c.check.empty())
    return check(c.check);
  const std::string scenario_path = scenarioFile(c.scenario_path);
  GeometryConfig geometry;
  geometry.enabled = c.geometry;
  geometry.interval_s = c.geometry_interval_s;
  // InputError (exit 2) or SetupError (exit 3), typed where thrown; runCli maps them.
  const std::unique_ptr<Episode> episode =
      openEpisode(scenario_path, scenarioOverrides(c), geometry);
  clearOwnOutputs(c.out, kDressOutputs);
  std::filesystem::create_directories(c.out);
  EpisodePictures pictures(c, *episode);
  double next_print = 1.0;
  while (episode->step()) {
    const double t = episode->scene().time();
    pictures.afterStep(t);
    if (!c.quiet && t >= next_print) {
      const EpisodeSample& s = episode->result().samples.back();
      std::printf("t %5.1f s  ring s %.3f  policy s %.3f  psi %.1f deg  pull %.2f N\n", t, s.s_ring,
                  s.s_policy, s.psi * 57.29577951308232, s.pull);
      std::fflush(stdout);
      next_print += 1.0;
    }
  }
  pictures.finish();
  const EpisodeResult& r = episode->result();
  writeEpisodeOutputs(c.out, episode->scenario(), r, c.geometry ? &episode->geometry() : nullptr);
  printSummary(c.out, r);
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("One closed-loop dressing episode", "armscye-dress");
  DressConfig c;
  addOptions(app, c);
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
