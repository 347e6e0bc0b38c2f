#include "bench/device_sweep.h"

#include <cstdio>

#include "cl/cl_runtime.h"

namespace bc {

std::vector<std::string> bench_device_selectors(const std::string& device)
{
  if (device != "all") return {device};
  std::vector<std::string> all;
  for (const DeviceInfo& d : list_devices()) all.push_back(std::to_string(d.index));
  return all;
}

void print_device_comparison(const char* bench, const std::vector<std::string>& devices,
                             const std::vector<DeviceFigures>& figures, const char* unit)
{
  std::printf("bench %s: per device (%s)", bench, unit);
  for (size_t d = 1; d < devices.size(); ++d) std::printf("; ratio [%zu] = device %zu / device 0", d, d);
  std::printf("\n");
  for (size_t d = 0; d < devices.size(); ++d) std::printf("  device %zu: %s\n", d, devices[d].c_str());
  std::printf("  %-34s", "figure");
  for (size_t d = 0; d < devices.size(); ++d) std::printf(" %12s", ("device " + std::to_string(d)).c_str());
  for (size_t d = 1; d < devices.size(); ++d) std::printf(" %10s", ("ratio [" + std::to_string(d) + "]").c_str());
  std::printf("\n");
  for (const DeviceFigures& f : figures) {
    std::printf("  %-34s", f.label.c_str());
    for (size_t d = 0; d < devices.size(); ++d) {
      if (d < f.values.size() && f.values[d] > 0) std::printf(" %12.3f", f.values[d]);
      else std::printf(" %12s", "-");
    }
    for (size_t d = 1; d < devices.size(); ++d) {
      bool both = d < f.values.size() && f.values[0] > 0 && f.values[d] > 0;
      if (both) std::printf(" %10.3f", f.values[d] / f.values[0]);
      else std::printf(" %10s", "-");
    }
    std::printf("\n");
  }
}

}  // namespace bc
