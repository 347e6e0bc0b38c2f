#pragma once
// `blobcast view`: argument parsing, then the window (host/view/view_window.h). docs/viewer.md.
#include <string>
#include <vector>

namespace bc {

int run_view_command(const std::vector<std::string>& args);

}  // namespace bc
