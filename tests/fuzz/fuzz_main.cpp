// The libFuzzer entry of one target; BLOBCAST_FUZZ_TARGET (a compile definition) names it.
// Built by tests/fuzz/CMakeLists.txt (cmake -DBLOBCAST_FUZZ=ON with clang); run by
// scripts/fuzz.sh (`make fuzz`) and, briefly, by `make test`. docs/reliability.md.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "fuzz_targets.h"

namespace {

const bc::fuzz::Target& target()
{
  static const bc::fuzz::Target* t = bc::fuzz::find_target(BLOBCAST_FUZZ_TARGET);
  if (!t) {
    std::fprintf(stderr, "fuzz: unknown target %s\n", BLOBCAST_FUZZ_TARGET);
    std::abort();
  }
  return *t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::string finding;
  try {
    finding = bc::fuzz::run_one(target(), bytes);
  } catch (const std::exception& e) {
    finding = std::string("an exception that is not bc::Error escaped: ") + e.what();
  } catch (...) {
    finding = "an exception that is not a std::exception escaped";
  }
  if (!finding.empty()) {
    std::fprintf(stderr, "fuzz %s: FINDING: %s\n", BLOBCAST_FUZZ_TARGET, finding.c_str());
    std::abort();  // libFuzzer saves the input as a crash artifact
  }
  return 0;
}
