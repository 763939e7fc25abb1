// libFuzzer target: readCsv() on arbitrary bytes (header, cells, line numbers).
#include <cstddef>
#include <cstdint>

#include "engine/io/csv_table.hpp"
#include "test/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = armscye::fuzz::writeInput(data, size, ".csv");
  armscye::fuzz::expectOnlyDocumentedErrors([&] { (void)armscye::readCsv(path, {"t"}); });
  return 0;
}
