// libFuzzer target: readDemonstrationCsv() on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "engine/io/demonstration_csv.hpp"
#include "test/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = armscye::fuzz::writeInput(data, size, ".csv");
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::readDemonstrationCsv(path); });
  return 0;
}
