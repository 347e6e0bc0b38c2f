#pragma once
// Benchmarks over several OpenCL devices (`--device all`): which devices a --device value
// names, and the per-device figures side by side with their ratios to the first device.
#include <string>
#include <vector>

namespace bc {

// "all": every device `blobcast devices` lists, by index; otherwise the one selector as given
// ("" the default device).
std::vector<std::string> bench_device_selectors(const std::string& device);

// One figure measured on every device, in the order of the devices.
struct DeviceFigures {
  std::string label;           // what was measured: "dense 10^4 render ms", ...
  std::vector<double> values;  // one per device; 0: not measured there
};

// A table: one row per figure, one column per device, then each later device's value over
// the first's (for a time < 1 is faster; for a rate > 1 is faster, as `unit` says).
void print_device_comparison(const char* bench, const std::vector<std::string>& devices,
                             const std::vector<DeviceFigures>& figures, const char* unit);

}  // namespace bc
