// libFuzzer target: readPostureCsv() on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "test/fuzz/fuzz_support.hpp"
#include "tools/io/posture_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = armscye::fuzz::writeInput(data, size, ".csv");
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::readPostureCsv(path); });
  return 0;
}
