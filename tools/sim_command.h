#pragma once
// `blobcast sim tank|blend`: argument parsing and the run; errors throw bc::Error (main catches).
#include <string>
#include <vector>

namespace bc {

int run_sim_command(const std::vector<std::string>& args);

}  // namespace bc
