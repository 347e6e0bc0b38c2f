find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(blobcast_tests
  known_answer_test.cpp
  device_vs_host_test.cpp
  golden_image_test.cpp
  scene_parser_test.cpp
  cli_test.cpp
  stress_corpus_test.cpp
  particle_reader_test.cpp)
target_link_libraries(blobcast_tests PRIVATE blobcast_core GTest::gtest_main)
target_compile_definitions(blobcast_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_tests blobcast)

# The real kernels on PoCL, its kernel caches inside the build folder.
set(TEST_ENV
  "BLOBCAST_DEVICE=Portable Computing Language"
  "BLOBCAST_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache"
  "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-output)
gtest_discover_tests(blobcast_tests PROPERTIES ENVIRONMENT "${TEST_ENV}" DISCOVERY_TIMEOUT 60)

# blobcast fit (docs/fitting.md): its own executable, linked with Ceres.
add_executable(blobcast_fit_tests
  fit_residuals_test.cpp
  fit_mesh_test.cpp
  fit_scene_writer_test.cpp
  fit_recovery_test.cpp
  fit_cli_test.cpp)
target_link_libraries(blobcast_fit_tests PRIVATE blobcast_fit GTest::gtest_main)
target_compile_definitions(blobcast_fit_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_fit_tests blobcast)
gtest_discover_tests(blobcast_fit_tests PROPERTIES ENVIRONMENT "${TEST_ENV}" DISCOVERY_TIMEOUT 60)
