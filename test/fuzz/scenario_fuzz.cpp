// libFuzzer target: parseScenario() (scenario YAML) on arbitrary text. Relative paths resolve
// against the shipped assets, so a seed naming assets/... exercises the file checks too.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/episode/scenario.hpp"
#include "test/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  armscye::fuzz::expectOnlyDocumentedErrors([&] {
    (void)armscye::parseScenario(text, "fuzz.yaml", ARMSCYE_SOURCE_DIR "/assets/scenarios");
  });
  return 0;
}
