// blobcast-bench.so: `blobcast bench` (its plots and POV-Ray's images go through OpenImageIO),
// loaded on demand (core/module_loader.h).
#include "bench_command.h"
#include "core/module_loader.h"

extern "C" __attribute__((visibility("default"))) int blobcast_command_main(int argc, char** argv)
{
  return bc::run_bench_command(argc, argv, 2);
}
