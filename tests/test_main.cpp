// The main of every test executable: the test environment is set here, in the process, so that a
// test run straight from the shell (bin/blobcast_tests --gtest_filter=...) behaves as under ctest,
// and the blobcast processes the tests start inherit it. (ctest's ENVIRONMENT property, set
// through gtest_discover_tests, kept only its first entry: the caches and sanitizer options
// after it were lost.)
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

int main(int argc, char** argv)
{
  // --seed N / --count N (or --seed=N): the random-scene property test's seed and scene count
  // (BLOBCAST_PROPERTY_SEED / _COUNT), for longer runs than make test's fixed 1000.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    const char* env = a.rfind("--seed", 0) == 0 ? "BLOBCAST_PROPERTY_SEED"
                      : a.rfind("--count", 0) == 0 ? "BLOBCAST_PROPERTY_COUNT"
                                                   : nullptr;
    std::string name = a.substr(0, a.find('='));
    if (!env || (name != "--seed" && name != "--count")) {
      argv[kept++] = argv[i];
      continue;
    }
    std::string value = a.find('=') != std::string::npos ? a.substr(a.find('=') + 1) : (i + 1 < argc ? argv[++i] : "");
    if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos) {
      std::fprintf(stderr, "%s: expects a non-negative integer, got '%s'\n", name.c_str(), value.c_str());
      return 2;
    }
    setenv(env, value.c_str(), 1);
  }
  argc = kept;
  // The real kernels on PoCL, unless the caller names another device; kernel caches inside the
  // build folder, so that a build never reads binaries another build (or the user) left.
  setenv("BLOBCAST_DEVICE", "Portable Computing Language", 0);
  setenv("BLOBCAST_CACHE_DIR", BLOBCAST_TEST_CACHE_DIR "/kernel-cache", 0);
  setenv("POCL_CACHE_DIR", BLOBCAST_TEST_CACHE_DIR "/pocl-cache", 0);
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
