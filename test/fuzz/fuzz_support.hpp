// Shared harness of the libFuzzer targets: the loaders read files, so each input is written to a
// per-process temporary file. Only the documented exception types are expected; anything else
// (another exception type, a crash, a sanitizer report, a hang) is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace armscye::fuzz {

/// Path of this process's input file, with `extension` (".csv", ".obj", ...); one per process
/// so parallel fuzzers (-jobs/-workers) never share a file.
inline std::filesystem::path inputPath(const std::string& extension) {
  return std::filesystem::temp_directory_path() /
         ("armscye-fuzz-" + std::to_string(::getpid()) + extension);
}

/// Writes the input to inputPath(extension) and returns that path.
inline std::string writeInput(const std::uint8_t* data, std::size_t size,
                              const std::string& extension) {
  const std::filesystem::path path = inputPath(extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out)
    throw std::logic_error("fuzz harness: cannot write " + path.string());
  return path.string();
}

/// Runs `load` and swallows the loader's documented errors (std::runtime_error and
/// std::invalid_argument, with their subclasses InputError, ScenarioError, YAML::Exception).
template <class F>
void expectOnlyDocumentedErrors(F&& load) {
  try {
    load();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace armscye::fuzz
