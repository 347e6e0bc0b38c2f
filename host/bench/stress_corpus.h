#pragma once
// The stress corpus: scenes at the numerical extremes, built per kernel and mode (several
// cases depend on the kernel, e.g. the separation at which a neck pinches off).
#include <string>
#include <vector>

#include "scene/scene.h"

namespace bc {

struct StressCase {
  std::string name;
  Scene scene;
};

// Every case that applies to this kernel and mode (subtractive nodes: sum mode only).
std::vector<StressCase> stress_corpus(int kernel, int mode, int image_size = 48);

std::vector<std::string> stress_case_names();

}  // namespace bc
