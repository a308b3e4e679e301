// The catalogue manifest (JSON Lines) reader, io::ReadCatalogue: bad lines become issues; it throws
// only when the manifest cannot be read at all.
#include <set>

#include "indexer/io/catalogue.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = textile::fuzz::InputFile(data, size, "manifest.jsonl");
  const auto catalogue = textile::io::ReadCatalogue(path);
  std::set<std::string> ids;
  for (const auto& entry : catalogue.entries) {
    if (entry.id.empty() || !ids.insert(entry.id).second) __builtin_trap();  // ids unique, set
    if (!textile::io::IsInsideRoot(entry.path, catalogue.root)) __builtin_trap();
  }
  return 0;
}
