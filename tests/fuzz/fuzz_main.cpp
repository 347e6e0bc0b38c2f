// The libFuzzer entry of every target: one object, linked into fuzz_scene, fuzz_particles_vtk,
// ...; the program's name (fuzz_<target>) picks the target. Built by tests/fuzz/CMakeLists.txt
// (cmake -DBLOBCAST_FUZZ=ON with clang); run by scripts/fuzz.sh (`make fuzz`) and, briefly, by
// `make test`. docs/reliability.md.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include "fuzz_targets.h"

namespace {

const bc::fuzz::Target* g_target = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv)
{
  std::string name = *argc > 0 ? std::filesystem::path((*argv)[0]).filename().string() : "";
  if (name.rfind("fuzz_", 0) == 0) g_target = bc::fuzz::find_target(name.substr(5));
  if (!g_target) {
    std::fprintf(stderr, "fuzz: '%s' names no fuzz target (expected fuzz_<target>, with <target> one of:", name.c_str());
    for (const bc::fuzz::Target& t : bc::fuzz::targets()) std::fprintf(stderr, " %s", t.name);
    std::fprintf(stderr, ")\n");
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::string finding;
  try {
    finding = bc::fuzz::run_one(*g_target, bytes);
  } catch (const std::exception& e) {
    finding = std::string("an exception that is not bc::Error escaped: ") + e.what();
  } catch (...) {
    finding = "an exception that is not a std::exception escaped";
  }
  if (!finding.empty()) {
    std::fprintf(stderr, "fuzz %s: FINDING: %s\n", g_target->name, finding.c_str());
    std::abort();  // libFuzzer saves the input as a crash artifact
  }
  return 0;
}
