#pragma once
// OpenCL platform and device selection, and the one program builder: a defines map in,
// a cached program out; build failures throw with the full log (after OpenMM's OpenCLContext).
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cl/cl_objects.h"
#include "core/error.h"

namespace bc {

struct DeviceInfo {
  int index;  // over all platforms, in enumeration order
  std::string platform;
  std::string name;
  std::string type;  // GPU, CPU, ...
  std::string version;
  cl_platform_id platform_id;
  cl_device_id device_id;
};

std::vector<DeviceInfo> list_devices();

// The device ClRuntime(selector) picks; fails naming the selector when none matches.
DeviceInfo select_device(const std::string& selector = "");

// The device's CL_DEVICE_EXTENSIONS contains `extension` (a whole word).
bool device_has_extension(cl_device_id device, const std::string& extension);

// Holds one context and in-order queue on the chosen device.
class ClRuntime {
 public:
  // selector: "" (then $BLOBCAST_DEVICE, then the first GPU, else the first device),
  // a device index, or a substring of the platform or device name.
  explicit ClRuntime(const std::string& selector = "");
  // The same device, with `extra_properties` (key, value pairs, no terminating 0) added to
  // the context's properties after CL_CONTEXT_PLATFORM: e.g. CL_GL_CONTEXT_KHR and
  // CL_GLX_DISPLAY_KHR for a context shared with OpenGL (blobcast view).
  ClRuntime(const std::string& selector, const std::vector<cl_context_properties>& extra_properties);
  ClRuntime(const ClRuntime&) = delete;
  ClRuntime& operator=(const ClRuntime&) = delete;

  cl_context context() const { return context_.h; }
  cl_command_queue queue() const { return queue_.h; }
  cl_device_id device() const { return device_.device_id; }
  const DeviceInfo& device_info() const { return device_; }
  std::string description() const;
  size_t max_work_group_size() const;
  // CL_DEVICE_MEM_BASE_ADDR_ALIGN in bytes (0 where the query fails).
  size_t base_address_alignment() const;

  // Builds (or returns from the in-process or on-disk cache) the program whose main file is
  // `main_file` (one of the embedded kernel sources) with -D for each define.
  cl_program program(const std::string& main_file, const std::map<std::string, std::string>& defines);
  // The same program, only from the on-disk cache (never compiled): false when it is not
  // there. For loading a variant ahead of its render; the log's last_build_* stay as they were.
  bool load_cached_program(const std::string& main_file, const std::map<std::string, std::string>& defines);
  // The options string of the last program() call, for the log.
  const std::string& last_build_options() const { return last_options_; }
  bool last_build_was_cached() const { return last_cached_; }
  // The last program() call found a program load_cached_program had loaded (the first such call).
  bool last_build_was_loaded_ahead() const { return last_ahead_; }
  // Programs made in this process (built, or loaded from the on-disk cache), not found in memory.
  size_t programs_made() const { return programs_.size() + programs_forgotten_; }
  // Drops the in-process programs, so the next program() call reads the kernel sources again
  // ($BLOBCAST_KERNEL_DIR) and rebuilds or loads them from the on-disk cache (view's reload).
  void forget_programs();

 private:
  cl_program make_program(const std::string& main_file, const std::map<std::string, std::string>& defines,
                          bool build_if_absent);
  DeviceInfo device_;
  ClContext context_;
  ClQueue queue_;  // released before the context, the programs before both
  std::map<std::string, ClProgram> programs_;
  size_t programs_forgotten_ = 0;
  std::set<std::string> ahead_;  // keys load_cached_program added that no program() call asked for yet
  std::string last_options_;
  bool last_cached_ = false, last_ahead_ = false;
};

// The kernel sources embedded at build time, with #include "x" resolved and #line marks,
// or read from $BLOBCAST_KERNEL_DIR when it is set (for kernel development).
std::string kernel_source(const std::string& main_file);

}  // namespace bc
