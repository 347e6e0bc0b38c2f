find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(blobcast_tests
  known_answer_test.cpp
  device_vs_host_test.cpp
  golden_image_test.cpp
  scene_parser_test.cpp
  scene_node_array_test.cpp
  cli_test.cpp
  frame_sequence_test.cpp
  stress_corpus_test.cpp
  independent_judge_test.cpp
  random_scenes_property_test.cpp
  far_camera_test.cpp
  sph_volumes_test.cpp
  particle_reader_test.cpp
  particle_formats_xml_npy_test.cpp
  bench_scale_test.cpp
  bench_throughput_test.cpp
  masked_profile_test.cpp
  device_binning_test.cpp
  render_outputs_test.cpp
  image_files_test.cpp
  lean_start_test.cpp
  node_color_test.cpp
  ambient_field_test.cpp
  render_job_test.cpp
  read_file_test.cpp
  parallel_rows_test.cpp
  kernel_layout_test.cpp
  pixel_mask_test.cpp
  wrapping_buffer_test.cpp)
# OpenEXR: the tests read the files' headers themselves, an independent look at what the module wrote.
target_link_libraries(blobcast_tests PRIVATE blobcast_bench blobcast_test_main OpenEXR::OpenEXR)
target_compile_definitions(blobcast_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_tests blobcast)

# Every test executable's main (test_main.cpp) points the tests at PoCL and keeps its kernel
# caches inside the build folder; the sanitizer build compiles its options in
# (tests/sanitizer/sanitizer_defaults.cpp). Neither goes through ctest's ENVIRONMENT, so a test
# run by hand behaves as under ctest.
add_library(blobcast_test_main OBJECT test_main.cpp)
target_link_libraries(blobcast_test_main PUBLIC GTest::gtest)
target_compile_definitions(blobcast_test_main PRIVATE BLOBCAST_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-output)
gtest_discover_tests(blobcast_tests DISCOVERY_TIMEOUT 60)

# blobcast fit (docs/fitting.md): its own executable, linked with Ceres.
add_executable(blobcast_fit_tests
  fit_residuals_test.cpp
  fit_mesh_test.cpp
  fit_scene_writer_test.cpp
  fit_recovery_test.cpp
  fit_thin_parts_test.cpp
  fit_cli_test.cpp)
target_link_libraries(blobcast_fit_tests PRIVATE blobcast_fit blobcast_test_main)
target_compile_definitions(blobcast_fit_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_fit_tests blobcast)
gtest_discover_tests(blobcast_fit_tests DISCOVERY_TIMEOUT 60)

# The SPH tank and the blend demo (docs/simulation.md), and `blobcast sim` through the binary.
add_executable(blobcast_sim_tests sph_sim_test.cpp)
target_include_directories(blobcast_sim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_sim_tests PRIVATE blobcast_sim blobcast_test_main)
target_compile_definitions(blobcast_sim_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_sim_tests blobcast)
gtest_discover_tests(blobcast_sim_tests DISCOVERY_TIMEOUT 60)

# Reliability (docs/reliability.md): the bad-input matrix through the binary, the fuzz
# regressions and seeds, determinism, OpenCL fault paths, the banded dispatch.
add_executable(blobcast_reliability_tests
  bad_input_matrix_test.cpp
  reliability_test.cpp)
target_include_directories(blobcast_reliability_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_reliability_tests PRIVATE blobcast_fit blobcast_test_main)
target_compile_definitions(blobcast_reliability_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_reliability_tests blobcast)
gtest_discover_tests(blobcast_reliability_tests DISCOVERY_TIMEOUT 60)

# blobcast view (docs/viewer.md): the camera / input / script parts without a window, and the
# real binary under xvfb-run with Mesa's llvmpipe. One virtual X server at a time: xvfb-run -a
# picks a free display number, and two starting together can pick the same one.
add_executable(blobcast_view_tests
  camera_control_test.cpp
  view_test.cpp)
target_include_directories(blobcast_view_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The screenshots are read back with OpenImageIO, a reader independent of the writer.
target_link_libraries(blobcast_view_tests PRIVATE blobcast_view blobcast_test_main PkgConfig::OIIO)
target_compile_definitions(blobcast_view_tests PRIVATE
  BLOBCAST_BINARY="$<TARGET_FILE:blobcast>"
  BLOBCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BLOBCAST_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output")
add_dependencies(blobcast_view_tests blobcast)
gtest_discover_tests(blobcast_view_tests PROPERTIES RESOURCE_LOCK xvfb DISCOVERY_TIMEOUT 60)

# scripts/bench_peers.py in its test mode: the default scene at 64^2 against POV-Ray (a Debian
# package, scripts/install-deps.sh), the scene twins checked against the independent judge (the
# hit masks of blobcast and POV-Ray agree with the judge's); skipped (77) without povray. The
# splashsurf + Embree part needs PyPI and is never run here.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME bench_peers_quick
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/bench_peers.py --quick
            --blobcast $<TARGET_FILE:blobcast> --work ${CMAKE_BINARY_DIR}/test-output/bench_peers)
  set_tests_properties(bench_peers_quick PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "BLOBCAST_DEVICE=Portable Computing Language;BLOBCAST_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache;POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
endif()

# The .deb (cpack, CMakeLists.txt's install rules): unpacked, it runs and finds its modules.
add_test(NAME package_deb COMMAND sh ${CMAKE_SOURCE_DIR}/tests/package_deb_test.sh ${CMAKE_BINARY_DIR}
                                     ${CMAKE_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(package_deb PROPERTIES ENVIRONMENT
  "BLOBCAST_DEVICE=Portable Computing Language;BLOBCAST_CACHE_DIR=${CMAKE_BINARY_DIR}/kernel-cache;POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
