# libFuzzer targets for every parser (docs/reliability.md), in a configuration of their own:
#   cmake -S . -B build-fuzz -DBLOBCAST_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
# Only the parsers are built (no OpenCL, OpenImageIO or Ceres), with coverage
# instrumentation, AddressSanitizer and UndefinedBehaviorSanitizer.
# ctest here runs a short fuzz of each target (fuzz_smoke_*) and replays the seed corpus and
# the regression inputs once (fuzz_replay_*); scripts/fuzz.sh (`make fuzz`) fuzzes longer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BLOBCAST_FUZZ needs clang for libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(Debian: apt-get install clang libclang-rt-14-dev, see scripts/install-deps.sh)")
endif()

find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)

set(BLOBCAST_FUZZ_SECONDS 4 CACHE STRING "seconds of fuzzing per target in the ctest smoke run")
set(BLOBCAST_FUZZ_RUNS 400000 CACHE STRING "most executions per target in the ctest smoke run")
# A single allocation above this is a finding: small inputs must not make the parsers allocate much.
set(BLOBCAST_FUZZ_MALLOC_LIMIT_MB 512 CACHE STRING "libFuzzer -malloc_limit_mb")

set(SAN -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
add_library(blobcast_parsers_fuzz STATIC
  ${CMAKE_SOURCE_DIR}/host/scene/scene.cpp
  ${CMAKE_SOURCE_DIR}/host/scene/node_array.cpp
  ${CMAKE_SOURCE_DIR}/host/scene/camera_framing.cpp
  ${CMAKE_SOURCE_DIR}/host/io/read_file.cpp
  ${CMAKE_SOURCE_DIR}/host/io/mapped_file.cpp
  ${CMAKE_SOURCE_DIR}/host/io/gzip.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particle_reader.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/particle_checks.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/vtk.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/bgeo.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/ply.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/csv_xyz.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/vtk_xml.cpp
  ${CMAKE_SOURCE_DIR}/host/io/particles/npy.cpp
  ${CMAKE_SOURCE_DIR}/host/io/ply_file.cpp
  ${CMAKE_SOURCE_DIR}/host/io/mesh_reader.cpp
  ${CMAKE_SOURCE_DIR}/host/fit/triangle_mesh.cpp)
target_include_directories(blobcast_parsers_fuzz PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/cl_kernels
                                                        ${GLM_INCLUDE_DIR})
target_compile_options(blobcast_parsers_fuzz PUBLIC -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link ${SAN})
target_link_options(blobcast_parsers_fuzz PUBLIC ${SAN})
target_link_libraries(blobcast_parsers_fuzz PUBLIC nlohmann_json::nlohmann_json ZLIB::ZLIB)

set(CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(REGRESSIONS ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set(WORK ${CMAKE_BINARY_DIR}/fuzz)
set(FUZZ_TARGETS scene particles_vtk particles_bgeo particles_ply particles_xyz particles_csv particles_vtu particles_npy
                 mesh_obj mesh_ply)
# One entry object for all targets: the executable's name picks the target.
add_library(blobcast_fuzz_main OBJECT fuzz_main.cpp)
target_link_libraries(blobcast_fuzz_main PUBLIC blobcast_parsers_fuzz)
foreach(T ${FUZZ_TARGETS})
  add_executable(fuzz_${T} $<TARGET_OBJECTS:blobcast_fuzz_main>)
  target_link_libraries(fuzz_${T} PRIVATE blobcast_parsers_fuzz)
  target_link_options(fuzz_${T} PRIVATE -fsanitize=fuzzer)
  file(MAKE_DIRECTORY ${WORK}/corpus/${T} ${WORK}/artifacts/${T})
  set(options -malloc_limit_mb=${BLOBCAST_FUZZ_MALLOC_LIMIT_MB} -timeout=10 -print_final_stats=1
              -artifact_prefix=${WORK}/artifacts/${T}/)
  # New inputs go to the build folder's corpus; the committed seeds are only read.
  add_test(NAME fuzz_smoke_${T}
           COMMAND fuzz_${T} ${options} -max_total_time=${BLOBCAST_FUZZ_SECONDS} -runs=${BLOBCAST_FUZZ_RUNS}
                   ${WORK}/corpus/${T} ${CORPUS}/${T})
  # -runs=0: run every seed and regression input once, then stop.
  set(replay ${CORPUS}/${T})
  if(IS_DIRECTORY ${REGRESSIONS}/${T})
    list(APPEND replay ${REGRESSIONS}/${T})
  endif()
  add_test(NAME fuzz_replay_${T} COMMAND fuzz_${T} ${options} -runs=0 ${replay})
  set_tests_properties(fuzz_smoke_${T} fuzz_replay_${T} PROPERTIES LABELS fuzz WORKING_DIRECTORY ${WORK})
endforeach()
