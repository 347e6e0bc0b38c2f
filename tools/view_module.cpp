// blobcast-view.so: `blobcast view` with GLFW and OpenGL, loaded on demand (core/module_loader.h).
#include "core/module_loader.h"
#include "view_command.h"

extern "C" __attribute__((visibility("default"))) int blobcast_command_main(int argc, char** argv)
{
  return bc::run_view_command(std::vector<std::string>(argv + 2, argv + argc));
}
