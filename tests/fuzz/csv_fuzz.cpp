// Fuzz target: the path CSV and the query CSV readers (`export --path`, `plan --queries`).
#include "fuzz/fuzz_input.hpp"
#include "voxroad/io/path_csv.hpp"
#include "voxroad/io/query_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = voxroad::fuzz::writeInput("input.csv", data, size);
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readPathCsv(path); });
  voxroad::fuzz::expectOnlyInputErrors([&] { (void)voxroad::readQueryCsv(path); });
  return 0;
}
