// libFuzzer target: loadGarmentMesh() through assimp. assimp picks the importer by extension,
// so the extension follows the content the way a user's file would be named: PLY, OFF, STL
// (ASCII "solid" or binary), glTF binary, else OBJ.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "engine/sim/garment_mesh.hpp"
#include "test/fuzz/fuzz_support.hpp"

namespace {

bool startsWith(const std::uint8_t* data, std::size_t size, const char* prefix) {
  const std::size_t n = std::strlen(prefix);
  return size >= n && std::memcmp(data, prefix, n) == 0;
}

std::string extensionFor(const std::uint8_t* data, std::size_t size) {
  if (startsWith(data, size, "ply"))
    return ".ply";
  if (startsWith(data, size, "OFF"))
    return ".off";
  if (startsWith(data, size, "solid") || startsWith(data, size, "STLB"))
    return ".stl";
  if (startsWith(data, size, "glTF"))
    return ".glb";
  return ".obj";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = armscye::fuzz::writeInput(data, size, extensionFor(data, size));
  armscye::MeshLoadOptions options;
  // Half the inputs fall back to the grasp point, so untagged meshes reach the loop search.
  if (size % 2 == 0)
    options.grasp_point = Eigen::Vector3d(0.0, 0.0, 0.0);
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::loadGarmentMesh(path, options); });
  return 0;
}
