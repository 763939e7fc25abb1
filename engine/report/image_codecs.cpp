#include "engine/report/image_codecs.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "engine/io/asset_dir.hpp"
#include "engine/io/errors.hpp"

// Set by engine/CMakeLists.txt: the module's folder in the install layout relative to its bin/
// folder and to its asset folder, and in the configured install prefix (the last resort).
#ifndef ARMSCYE_CODECS_FROM_BIN
#define ARMSCYE_CODECS_FROM_BIN "../lib/armscye"
#endif
#ifndef ARMSCYE_CODECS_FROM_ASSETS
#define ARMSCYE_CODECS_FROM_ASSETS "../../../lib/armscye"
#endif
#ifndef ARMSCYE_INSTALL_CODECS_DIR
#define ARMSCYE_INSTALL_CODECS_DIR "/usr/local/lib/armscye"
#endif

namespace armscye {
namespace {

namespace fs = std::filesystem;

constexpr const char* kModuleName = "libarmscye_codecs.so";

std::vector<fs::path> candidates() {
  std::vector<fs::path> dirs;
  const auto add = [&](const fs::path& dir) {
    const fs::path d = dir.lexically_normal();
    if (std::find(dirs.begin(), dirs.end(), d) == dirs.end())
      dirs.push_back(d);
  };
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    add(self.parent_path() / ARMSCYE_CODECS_FROM_BIN);
  // The object holding this code: the program, or a shared module (Python) linking the layer.
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&codecs), &info) != 0 && info.dli_fname &&
      fs::path(info.dli_fname).is_absolute())
    add(fs::path(info.dli_fname).parent_path() / ARMSCYE_CODECS_FROM_BIN);
  // Beside the installation's assets: what a program outside it (built against the package)
  // finds with setAssetDir(ARMSCYE_ASSET_DIR), wherever the prefix moved.
  try {
    add(assetDir() / ARMSCYE_CODECS_FROM_ASSETS);
  } catch (const InputError&) {
    // no asset folder: the other places only
  }
  add(ARMSCYE_INSTALL_CODECS_DIR);
  return dirs;
}

// The first module that loads and speaks this build's CodecApi; the process keeps it open.
const CodecApi* load(std::string& tried) {
  for (const fs::path& dir : candidates()) {
    const fs::path file = dir / kModuleName;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      tried += "\n  " + file.string() + " (no such file)";
      continue;
    }
    void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      tried += "\n  " + file.string() + " (" + (why ? why : "dlopen failed") + ")";
      continue;
    }
    using Entry = const CodecApi* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, kCodecEntry));
    const CodecApi* api = entry ? entry() : nullptr;
    if (api && api->abi == kCodecAbi && api->encode && api->open_mjpeg && api->write_frame &&
        api->close_writer)
      return api;
    tried += "\n  " + file.string() + " (not a module of this build)";
    ::dlclose(handle);
  }
  return nullptr;
}

}  // namespace

const CodecApi& codecs() {
  static std::string tried;
  static const CodecApi* api = load(tried);
  if (!api)
    throw std::runtime_error("armscye's image codec module (" + std::string(kModuleName) +
                             ", OpenCV's image and video encoders) not found; looked in:" + tried);
  return *api;
}

}  // namespace armscye
