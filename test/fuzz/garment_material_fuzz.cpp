// libFuzzer target: loadMaterialMap() (garment material YAML) on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "engine/sim/garment_material.hpp"
#include "test/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = armscye::fuzz::writeInput(data, size, ".yaml");
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::loadMaterialMap(path); });
  return 0;
}
