// libFuzzer target: the model and policy JSON readers on arbitrary bytes. One input goes through
// readGmmJson() and loadPolicy() (readPolicyJson() plus building the policy), so the corpus
// holds both file types.
#include <cstddef>
#include <cstdint>

#include "engine/io/model_json.hpp"
#include "test/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = armscye::fuzz::writeInput(data, size, ".json");
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::readGmmJson(path); });
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::loadPolicy(path); });
  return 0;
}
