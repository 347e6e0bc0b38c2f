// The main of every test executable: the test environment is set here, in the process, so that a
// test run straight from the shell (bin/blobcast_tests --gtest_filter=...) behaves as under ctest,
// and the blobcast processes the tests start inherit it. (ctest's ENVIRONMENT property, set
// through gtest_discover_tests, kept only its first entry: the caches and sanitizer options
// after it were lost.)
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv)
{
  // The real kernels on PoCL, unless the caller names another device; kernel caches inside the
  // build folder, so that a build never reads binaries another build (or the user) left.
  setenv("BLOBCAST_DEVICE", "Portable Computing Language", 0);
  setenv("BLOBCAST_CACHE_DIR", BLOBCAST_TEST_CACHE_DIR "/kernel-cache", 0);
  setenv("POCL_CACHE_DIR", BLOBCAST_TEST_CACHE_DIR "/pocl-cache", 0);
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
