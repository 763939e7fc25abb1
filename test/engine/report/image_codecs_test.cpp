// The codec module: the report layer finds this build's module and encodes through it what
// OpenCV decodes back unchanged; an encoder OpenCV lacks is an error, not a crash.
#include "engine/report/image_codecs.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace armscye {
namespace {

cv::Mat pattern() {
  cv::Mat m(6, 8, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(30 * x), static_cast<uchar>(40 * y),
                                        static_cast<uchar>(7 * x * y));
  return m;
}

TEST(ImageCodecs, LoadsThisBuildsModuleOnce) {
  const CodecApi& api = codecs();
  EXPECT_EQ(api.abi, kCodecAbi);
  EXPECT_EQ(&codecs(), &api);
}

TEST(ImageCodecs, PngRoundTripsExactly) {
  const cv::Mat image = pattern();
  std::vector<unsigned char> png;
  std::string error;
  ASSERT_TRUE(codecs().encode(".png", image, png, error)) << error;
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
}

TEST(ImageCodecs, UnknownExtensionIsAnError) {
  std::vector<unsigned char> out;
  std::string error;
  EXPECT_FALSE(codecs().encode(".no-such-format", pattern(), out, error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace armscye
