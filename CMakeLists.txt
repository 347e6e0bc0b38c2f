cmake_minimum_required(VERSION 3.20)
project(blobcast VERSION 0.5.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Reliability builds (docs/reliability.md), each in a folder of its own:
# -DBLOBCAST_FUZZ=ON (clang): only the parsers and their libFuzzer targets, tests/fuzz/.
option(BLOBCAST_FUZZ "build the libFuzzer targets of the parsers instead of blobcast (clang)" OFF)
if(BLOBCAST_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()
# -DBLOBCAST_SANITIZE=ON: everything under AddressSanitizer + UndefinedBehaviorSanitizer.
option(BLOBCAST_SANITIZE "build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(BLOBCAST_SANITIZE)
  # -O1 after the build type's -O: quick to compile, fast enough for the host reference renders.
  # (gcc's "undefined" leaves out float-cast-overflow, the kind of bug fuzzing found: named here.)
  add_compile_options(-O1 -g1 -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  # The sanitizers' options and suppressions, compiled into every executable defined below.
  add_library(blobcast_sanitizer_defaults OBJECT tests/sanitizer/sanitizer_defaults.cpp)
  target_compile_definitions(blobcast_sanitizer_defaults PRIVATE
    BLOBCAST_LSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/tests/sanitizer/lsan.supp")
  link_libraries(blobcast_sanitizer_defaults)
endif()

find_package(OpenCL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(Ceres REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenImageIO's CMake config on Debian 12 points at a missing /usr/include/opencv4.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)

add_compile_options(-Wall -Wextra -Werror=switch -Werror=return-type)

# Kernel sources, embedded into the binary.
file(GLOB KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cl_kernels/*.h ${CMAKE_SOURCE_DIR}/cl_kernels/*.cl
     ${CMAKE_SOURCE_DIR}/cl_kernels/*.inc)
set(EMBEDDED ${CMAKE_BINARY_DIR}/generated/kernel_sources_embedded.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${EMBEDDED} "-DFILES=${KERNEL_FILES}" -P ${CMAKE_SOURCE_DIR}/cmake/EmbedKernels.cmake
  DEPENDS ${KERNEL_FILES} ${CMAKE_SOURCE_DIR}/cmake/EmbedKernels.cmake
  COMMENT "Embedding OpenCL kernel sources"
  VERBATIM)

# Lean start (README, "Start-up and output speed"): the `blobcast` executable links only what
# render, devices and sim use (OpenCL, libpng, zlib). fit (Ceres), view (GLFW + OpenGL), bench,
# EXR (OpenEXR) and any other image format besides PNG (OpenImageIO) are MODULE libraries next to it,
# loaded on demand (host/core/module_loader.h). The executable holds every object of the core and
# sim layers and exports their symbols (ENABLE_EXPORTS); the command modules resolve against it, so
# one process has one copy of the core's state. The *_objects libraries are those layers' objects;
# the static libraries below bundle them for the test executables, which link everything.
add_library(blobcast_core_objects OBJECT
  host/core/shared_types_check.cpp
  host/core/module_loader.cpp
  host/core/page_aligned.cpp
  host/core/srgb_encoding.cpp
  host/scene/scene.cpp
  host/scene/node_array.cpp
  host/cl/cl_runtime.cpp
  host/cl/cl_objects.cpp
  host/render/frame_setup.cpp
  host/render/renderer.cpp
  host/render/kernel_layout.cpp
  host/render/device_binning.cpp
  host/render/node_colors.cpp
  host/render/sph_volumes.cpp
  host/render/ambient_grid.cpp
  host/render/ambient_render.cpp
  host/io/image_output.cpp
  host/io/png_file.cpp
  host/io/exr_file.cpp
  host/io/atomic_file.cpp
  host/io/bitmap_font.cpp
  host/scene/scene_writer.cpp
  host/io/ply_file.cpp
  host/io/read_file.cpp
  host/io/mapped_file.cpp
  host/io/gzip.cpp
  host/io/particle_reader.cpp
  host/io/mesh_reader.cpp
  host/io/particles/particle_checks.cpp
  host/io/particles/vtk.cpp
  host/io/particles/bgeo.cpp
  host/io/particles/ply.cpp
  host/io/particles/csv_xyz.cpp
  host/io/particles/vtk_xml.cpp
  host/io/particles/npy.cpp
  host/scene/camera_framing.cpp
  host/scene/camera_matrices.cpp
  # The judges of correctness (render --reference; the tests, bench tradeoff): the independent
  # judge and the double render, in a layer of their own above render.
  host/judge/independent_judge.cpp
  host/judge/reference_compare.cpp
  # One render job for every front end (the CLI's render and sequences, the Python package).
  host/app/render_job.cpp
  host/app/frame_sequence.cpp
  host/app/render_sequence.cpp
  host/app/antialiasing.cpp
  host/app/command_line.cpp
  ${EMBEDDED})
target_include_directories(blobcast_core_objects PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/cl_kernels ${GLM_INCLUDE_DIR})
# The one version (project() above): blobcast --version, the Python package (pyproject.toml reads it here).
target_compile_definitions(blobcast_core_objects PUBLIC CL_TARGET_OPENCL_VERSION=120
                           BLOBCAST_VERSION="${PROJECT_VERSION}")
target_link_libraries(blobcast_core_objects PUBLIC OpenCL::OpenCL nlohmann_json::nlohmann_json ZLIB::ZLIB PNG::PNG
                                                   ${CMAKE_DL_LIBS})
# Position-independent: the Python package's extension module links them too.
set_target_properties(blobcast_core_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(blobcast_core STATIC)
target_link_libraries(blobcast_core PUBLIC blobcast_core_objects)

# Benchmarks and their yardsticks (blobcast bench; the tests use them too). OpenImageIO: plots, POV-Ray's PNGs.
add_library(blobcast_bench_objects OBJECT
  host/bench/stress_corpus.cpp
  host/bench/tradeoff.cpp
  host/bench/scale_bench.cpp host/bench/povray_peer.cpp
  host/bench/throughput_bench.cpp host/bench/native_term_loops.cpp
  host/bench/input_bench.cpp host/bench/device_sweep.cpp)
# The native yardstick of `bench throughput`: built for this machine, as the issue's native loop.
set_source_files_properties(host/bench/native_term_loops.cpp PROPERTIES COMPILE_OPTIONS "-O3;-march=native")
target_link_libraries(blobcast_bench_objects PUBLIC blobcast_core_objects PkgConfig::OIIO)
add_library(blobcast_bench STATIC)
target_link_libraries(blobcast_bench PUBLIC blobcast_bench_objects blobcast_core)

# blobcast fit: node fitting to triangle meshes with Ceres (docs/fitting.md).
add_library(blobcast_fit_objects OBJECT
  host/fit/triangle_mesh.cpp
  host/fit/mesh_bvh.cpp
  host/fit/sphere_grid.cpp
  host/fit/blob_field.cpp
  host/fit/fit_samples.cpp
  host/fit/node_placement.cpp
  host/fit/fit_residuals.cpp
  host/fit/fit_problem.cpp
  host/fit/fit_metrics.cpp
  host/fit/fit_scene.cpp
  host/fit/mesh_preview.cpp
  host/fit/comparison_image.cpp
  host/fit/fit_pipeline.cpp
  host/fit/procedural_meshes.cpp)
target_link_libraries(blobcast_fit_objects PUBLIC blobcast_core_objects Ceres::ceres)
add_library(blobcast_fit STATIC)
target_link_libraries(blobcast_fit PUBLIC blobcast_fit_objects blobcast_core)

# Simulations that feed the renderer on the device (docs/simulation.md): the SPH tank, the blend demo.
add_library(blobcast_sim_objects OBJECT
  host/sim/sph_tank.cpp
  host/sim/blend_demo.cpp
  host/sim/particle_frame.cpp)
target_link_libraries(blobcast_sim_objects PUBLIC blobcast_core_objects)
add_library(blobcast_sim STATIC)
target_link_libraries(blobcast_sim PUBLIC blobcast_sim_objects blobcast_core)

# blobcast view: the interactive window (GLFW + OpenGL; docs/viewer.md). The camera, input and
# event-script parts use no OpenGL, so their unit tests need no display.
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
add_library(blobcast_view_objects OBJECT
  host/view/camera_control.cpp
  host/view/view_controller.cpp
  host/view/event_script.cpp
  host/view/screenshot.cpp
  host/view/display_path.cpp
  host/view/view_window.cpp
  host/view/view_simulations.cpp)
target_link_libraries(blobcast_view_objects PUBLIC blobcast_core_objects blobcast_sim_objects glfw OpenGL::GL)
add_library(blobcast_view STATIC)
target_link_libraries(blobcast_view PUBLIC blobcast_view_objects blobcast_core blobcast_sim)
# The modules' objects are linked into shared objects.
set_target_properties(blobcast_bench_objects blobcast_fit_objects blobcast_view_objects PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)

add_executable(blobcast tools/blobcast_main.cpp tools/sim_command.cpp)
target_link_libraries(blobcast PRIVATE blobcast_core_objects blobcast_sim_objects)
set_target_properties(blobcast PROPERTIES ENABLE_EXPORTS ON)

# The on-demand modules, next to the executable (bin/); core/module_loader.h also looks in ../lib/blobcast.
# Command modules: their core and sim symbols come from the executable at load time.
add_library(blobcast_fit_module MODULE tools/fit/fit_command.cpp tools/fit/fit_module.cpp)
target_link_libraries(blobcast_fit_module PRIVATE blobcast_fit_objects)
set_target_properties(blobcast_fit_module PROPERTIES OUTPUT_NAME blobcast-fit)
add_library(blobcast_view_module MODULE tools/view_command.cpp tools/view_module.cpp)
target_link_libraries(blobcast_view_module PRIVATE blobcast_view_objects)
set_target_properties(blobcast_view_module PROPERTIES OUTPUT_NAME blobcast-view)
add_library(blobcast_bench_module MODULE tools/bench_command.cpp tools/bench_module.cpp)
target_link_libraries(blobcast_bench_module PRIVATE blobcast_bench_objects)
set_target_properties(blobcast_bench_module PROPERTIES OUTPUT_NAME blobcast-bench)
# Every other image format: OpenImageIO alone, none of blobcast's code (any executable can load it).
add_library(blobcast_oiio_module MODULE host/io/oiio_image_module.cpp)
target_include_directories(blobcast_oiio_module PRIVATE ${CMAKE_SOURCE_DIR}/host)
target_link_libraries(blobcast_oiio_module PRIVATE PkgConfig::OIIO)
set_target_properties(blobcast_oiio_module PROPERTIES OUTPUT_NAME blobcast-oiio)
# EXR files: OpenEXR alone, likewise (its four libraries cost every start 3 ms when linked).
add_library(blobcast_exr_module MODULE host/io/exr_image_module.cpp)
target_include_directories(blobcast_exr_module PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/cl_kernels ${GLM_INCLUDE_DIR})
target_link_libraries(blobcast_exr_module PRIVATE OpenEXR::OpenEXR)
set_target_properties(blobcast_exr_module PROPERTIES OUTPUT_NAME blobcast-exr)
set(BLOBCAST_MODULES blobcast_fit_module blobcast_view_module blobcast_bench_module blobcast_oiio_module
                     blobcast_exr_module)
set_target_properties(${BLOBCAST_MODULES} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Building blobcast builds what it loads.
add_dependencies(blobcast ${BLOBCAST_MODULES})
# cmake --install BUILD [--prefix P]: the executable (kernels embedded), its modules, the docs.
include(GNUInstallDirs)
install(TARGETS blobcast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${BLOBCAST_MODULES} LIBRARY DESTINATION lib/blobcast)  # where core/module_loader.cpp looks: bin/../lib/blobcast
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES data/default.json DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# cpack -G DEB (in BUILD): a .deb of the above; its library dependencies from dpkg-shlibdeps, and
# an OpenCL implementation recommended (docs/devices.md has one for each vendor).
set(CPACK_PACKAGE_NAME blobcast)
set(CPACK_PACKAGE_VENDOR "blobcast")
set(CPACK_PACKAGE_CONTACT "blobcast maintainers <maintainers@blobcast.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Ray-cast implicit surfaces of radial kernels (metaballs, SPH fluids) on OpenCL")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "pocl-opencl-icd | opencl-icd")
set(CPACK_COMPONENTS_ALL Unspecified)  # not the Python package's files (pip install . installs those)
include(CPack)

# The Python package (python/, docs/python.md): on when pybind11 is installed (scripts/install-deps.sh).
# Debian's interpreter by default: its headers, numpy and pytest are what install-deps.sh installs
# (a python3 earlier on PATH may lack them); pip install . passes its own.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
set(BLOBCAST_PYTHON_DEFAULT ${pybind11_FOUND})
if(BLOBCAST_SANITIZE)
  set(BLOBCAST_PYTHON_DEFAULT OFF)  # an instrumented module cannot load into the plain interpreter
endif()
option(BLOBCAST_PYTHON "build the Python package's extension module (pybind11)" ${BLOBCAST_PYTHON_DEFAULT})

include(CTest)
if(BLOBCAST_PYTHON)
  add_subdirectory(python)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
