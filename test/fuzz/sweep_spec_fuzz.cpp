// libFuzzer target: parseSweepSpec() (sweep spec YAML) on arbitrary text, then the job
// expansion, which is where a spec's axes meet.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/io/sweep_spec.hpp"
#include "test/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  armscye::fuzz::expectOnlyDocumentedErrors([&] {
    const armscye::SweepSpec spec = armscye::parseSweepSpec(text, "fuzz-sweep.yaml");
    (void)armscye::expandJobs(spec);
  });
  return 0;
}
