// blobcast-fit.so: `blobcast fit` with Ceres, loaded on demand (core/module_loader.h).
#include "core/module_loader.h"
#include "fit_command.h"

extern "C" __attribute__((visibility("default"))) int blobcast_command_main(int argc, char** argv)
{
  return bc::run_fit_command(std::vector<std::string>(argv + 2, argv + argc));
}
