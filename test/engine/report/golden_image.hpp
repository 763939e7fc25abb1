// Golden-image comparison for the figure and renderer tests.
//
// expectMatchesGolden(image, name) compares `image` with the reference
// test/data/golden/<name>.png. A pixel differs when any channel differs by more than
// `channel_tolerance` (of 255); the comparison fails when more than `max_differing` of the
// pixels differ, or the sizes differ. On a failure it writes the rendered image and a
// difference image (differing pixels red over the grey reference) to
// <build>/test_output/golden/<name>.png and <name>_diff.png and names them in the message.
//
// The references are drawn with OpenCV's Hershey fonts and the project's own rasteriser, so
// they are the same on every run on one machine. To regenerate them after an intended change
// of a figure, run the tests with ARMSCYE_UPDATE_GOLDEN=1 (every compared image is rewritten and
// the comparison passes), look at the new PNGs, and commit them:
//   ARMSCYE_UPDATE_GOLDEN=1 ctest --test-dir build -R 'Golden' --output-on-failure
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/report/renderer.hpp"

namespace armscye::golden {

inline constexpr int kChannelTolerance = 24;
inline constexpr double kMaxDiffering = 0.002;  ///< fraction of the pixels

inline std::filesystem::path referencePath(const std::string& name) {
  return std::filesystem::path(ARMSCYE_SOURCE_DIR) / "test" / "data" / "golden" / (name + ".png");
}

inline ::testing::AssertionResult matchesGolden(const cv::Mat& image, const std::string& name,
                                                int channel_tolerance = kChannelTolerance,
                                                double max_differing = kMaxDiffering) {
  const std::filesystem::path ref_path = referencePath(name);
  if (std::getenv("ARMSCYE_UPDATE_GOLDEN") != nullptr) {
    writeImageAtomic(ref_path.string(), image);
    return ::testing::AssertionSuccess() << "rewrote " << ref_path;
  }
  const cv::Mat reference = cv::imread(ref_path.string(), cv::IMREAD_COLOR);
  const std::filesystem::path out_dir =
      std::filesystem::path(ARMSCYE_BINARY_DIR) / "test_output" / "golden";
  std::filesystem::create_directories(out_dir);
  const std::string actual_path = (out_dir / (name + ".png")).string();
  writeImageAtomic(actual_path, image);
  if (reference.empty()) {
    return ::testing::AssertionFailure()
           << "missing reference " << ref_path << " (rendered image: " << actual_path
           << "; ARMSCYE_UPDATE_GOLDEN=1 writes the references)";
  }
  if (reference.size() != image.size() || reference.type() != image.type()) {
    return ::testing::AssertionFailure()
           << name << ": size " << image.cols << "x" << image.rows << ", reference "
           << reference.cols << "x" << reference.rows << " (rendered image: " << actual_path << ")";
  }
  cv::Mat diff, channel_max, differing;
  cv::absdiff(image, reference, diff);
  cv::Mat channels[3];
  cv::split(diff, channels);
  cv::max(channels[0], channels[1], channel_max);
  cv::max(channel_max, channels[2], channel_max);
  differing = channel_max > channel_tolerance;
  const int n = cv::countNonZero(differing);
  const double fraction = static_cast<double>(n) / static_cast<double>(image.total());
  if (fraction <= max_differing)
    return ::testing::AssertionSuccess();
  cv::Mat grey, shown;
  cv::cvtColor(reference, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, shown, cv::COLOR_GRAY2BGR);
  shown.setTo(cv::Scalar(0, 0, 255), differing);
  const std::string diff_path = (out_dir / (name + "_diff.png")).string();
  writeImageAtomic(diff_path, shown);
  return ::testing::AssertionFailure()
         << name << ": " << n << " pixels (" << 100.0 * fraction << " %) differ by more than "
         << channel_tolerance << " in a channel, allowed " << 100.0 * max_differing
         << " %; rendered " << actual_path << ", difference " << diff_path;
}

}  // namespace armscye::golden
