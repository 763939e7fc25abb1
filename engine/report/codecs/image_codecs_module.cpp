// The module behind engine/report/image_codecs.hpp: OpenCV's image and video encoders, linked
// here and not into the programs, so only a process that writes a picture loads them.
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "engine/report/image_codecs.hpp"

namespace armscye {
namespace {

bool encode(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& out,
            std::string& error) {
  try {
    if (cv::imencode(ext, image, out))
      return true;
    error = "OpenCV has no encoder for " + ext;
  } catch (const std::exception& e) {
    error = e.what();
  }
  return false;
}

void* openMjpeg(const std::string& path, double fps, cv::Size frame_size) {
  try {
    auto writer = std::make_unique<cv::VideoWriter>();
    const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
    writer->open(path, cv::CAP_ANY, fourcc, fps, frame_size, true);
    if (!writer->isOpened()) {
      // OpenCV's built-in MJPEG/AVI writer needs no external codec library.
      writer->open(path, cv::CAP_OPENCV_MJPEG, fourcc, fps, frame_size, true);
    }
    return writer->isOpened() ? writer.release() : nullptr;
  } catch (const std::exception&) {
    return nullptr;
  }
}

void writeFrame(void* writer, const cv::Mat& frame) {
  static_cast<cv::VideoWriter*>(writer)->write(frame);
}

void closeWriter(void* writer) {
  std::unique_ptr<cv::VideoWriter> w(static_cast<cv::VideoWriter*>(writer));
  w->release();
}

const CodecApi kApi{kCodecAbi, &encode, &openMjpeg, &writeFrame, &closeWriter};

}  // namespace
}  // namespace armscye

extern "C" __attribute__((visibility("default"))) const armscye::CodecApi* armscyeCodecApi() {
  return &armscye::kApi;
}
