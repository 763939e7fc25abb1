// Image and video encoding, loaded on first use. OpenCV's codec libraries (imgcodecs, videoio)
// link about 220 further libraries (GDAL, FFmpeg, GStreamer, ...), and a program that links them
// spends about 0.2 s of CPU loading and relocating them before main: more than a sweep's short
// episode itself. So they live in a module (libarmscye_codecs.so,
// engine/report/codecs/image_codecs_module.cpp) that the report layer opens the first time it
// encodes a picture; an episode that writes none never loads them.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace armscye {

/// The module's functions. Both sides are built from the same tree; `abi` guards against a
/// module of another build found first.
struct CodecApi {
  int abi = 0;
  /// Encodes `image` by the extension (".png", ".jpg", ...) into `out`; false with `error` set
  /// when OpenCV cannot (an unknown extension, an exception of the encoder).
  bool (*encode)(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& out,
                 std::string& error) = nullptr;
  /// An open MJPG writer of `path` (any backend, else OpenCV's own MJPEG/AVI writer), or nullptr.
  void* (*open_mjpeg)(const std::string& path, double fps, cv::Size frame_size) = nullptr;
  void (*write_frame)(void* writer, const cv::Mat& frame) = nullptr;
  /// Finishes the file and frees the writer.
  void (*close_writer)(void* writer) = nullptr;
};

/// Bumped whenever CodecApi changes.
inline constexpr int kCodecAbi = 1;

/// The module's exported entry point (C linkage: dlsym finds it by this name).
inline constexpr const char* kCodecEntry = "armscyeCodecApi";

/// The loaded module: opened once per process, on the first call. Looked for as the asset folder
/// is (engine/io/asset_dir.hpp), in lib/armscye of the install layout: beside the running program
/// and the object this code is linked into (bin/../lib/armscye; the build tree has the same
/// layout), beside the asset folder (share/armscye/assets/../../../lib/armscye), then in the
/// configured install prefix. Throws std::runtime_error listing where it looked when none loads.
const CodecApi& codecs();

}  // namespace armscye
