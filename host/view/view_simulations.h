#pragma once
// The simulations `blobcast view --sim` shows (host/sim/): the SPH tank and the three-node
// blend demo, behind the window's ViewSimulation interface, on the renderer's OpenCL runtime.
#include <functional>
#include <memory>
#include <string>

#include "view/view_window.h"

namespace bc {

struct SimulationChoice {
  Scene scene;  // camera, field, lights and material for its nodes (it has none of its own)
  std::function<std::unique_ptr<ViewSimulation>(ClRuntime&)> make;
};

// name: "tank" (preset: "small" or "10k", TankConfig::preset) or "blend" (no preset).
// Fails naming --sim / --preset otherwise.
SimulationChoice choose_simulation(const std::string& name, const std::string& preset);

}  // namespace bc
