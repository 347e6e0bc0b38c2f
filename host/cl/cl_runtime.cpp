#include "cl/cl_runtime.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "io/read_file.h"

namespace bc {

const std::map<std::string, std::string>& embedded_kernel_files();  // generated at build time

namespace {

// A string property through clGetPlatformInfo or clGetDeviceInfo (size query, then the value).
template <typename Id, typename Info>
std::string info_string(cl_int (*get)(Id, Info, size_t, void*, size_t*), Id id, Info what)
{
  size_t n = 0;
  get(id, what, 0, nullptr, &n);
  std::string s(n, '\0');
  get(id, what, n, s.data(), nullptr);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::string platform_string(cl_platform_id p, cl_platform_info what) { return info_string(clGetPlatformInfo, p, what); }

std::string device_string(cl_device_id d, cl_device_info what) { return info_string(clGetDeviceInfo, d, what); }

const char* kNoPlatformHelp =
    "no OpenCL platform found. Install one, e.g. PoCL for the CPU: "
    "sudo apt-get install pocl-opencl-icd ocl-icd-opencl-dev (or run `make deps`)";

uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ull)
{
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::filesystem::path cache_dir()
{
  if (const char* d = std::getenv("BLOBCAST_CACHE_DIR")) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME")) return std::filesystem::path(d) / "blobcast";
  if (const char* d = std::getenv("HOME")) return std::filesystem::path(d) / ".cache" / "blobcast";
  return {};
}

// Resolves #include "name" against the kernel files, each file once (headers are guarded
// or meant to be included once) except ".inc" templates, expanded at every #include (e.g.
// root_finders.inc, once per field source), with #line marks so build logs point at the right line.
void expand_includes(const std::string& name, const std::map<std::string, std::string>& files,
                     std::vector<std::string>& included, std::ostringstream& out)
{
  auto it = files.find(name);
  if (it == files.end()) fail("kernel source '", name, "' not found");
  included.push_back(name);
  std::istringstream in(it->second);
  std::string line;
  int number = 0;
  out << "#line 1 \"" << name << "\"\n";
  while (std::getline(in, line)) {
    ++number;
    auto pos = line.find("#include \"");
    if (pos != std::string::npos && line.find_first_not_of(" \t") == pos) {
      std::string inc = line.substr(pos + 10, line.find('"', pos + 10) - pos - 10);
      bool seen = false;
      for (const auto& n : included) seen |= n == inc;
      bool template_file = inc.size() > 4 && inc.compare(inc.size() - 4, 4, ".inc") == 0;
      if (!seen || template_file) expand_includes(inc, files, included, out);
      out << "#line " << number + 1 << " \"" << name << "\"\n";
      continue;
    }
    out << line << "\n";
  }
}

}  // namespace

std::string kernel_source(const std::string& main_file)
{
  std::map<std::string, std::string> files = embedded_kernel_files();
  if (const char* dir = std::getenv("BLOBCAST_KERNEL_DIR")) {
    for (auto& [name, text] : files) {
      std::filesystem::path p = std::filesystem::path(dir) / name;
      if (std::filesystem::exists(p)) text = read_file(p.string(), "kernel source ($BLOBCAST_KERNEL_DIR)");
    }
  }
  std::vector<std::string> included;
  std::ostringstream out;
  expand_includes(main_file, files, included, out);
  return out.str();
}

std::vector<DeviceInfo> list_devices()
{
  cl_uint np = 0;
  cl_int err = clGetPlatformIDs(0, nullptr, &np);
  if (err == -1001 || np == 0) fail("OpenCL: ", kNoPlatformHelp);
  cl_check(err, "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(np);
  cl_check(clGetPlatformIDs(np, platforms.data(), nullptr), "clGetPlatformIDs");
  std::vector<DeviceInfo> out;
  for (cl_platform_id p : platforms) {
    cl_uint nd = 0;
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS || nd == 0) continue;
    std::vector<cl_device_id> devices(nd);
    cl_check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, nd, devices.data(), nullptr), "clGetDeviceIDs");
    for (cl_device_id d : devices) {
      cl_device_type type = 0;
      clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof(type), &type, nullptr);
      DeviceInfo info;
      info.index = static_cast<int>(out.size());
      info.platform = platform_string(p, CL_PLATFORM_NAME);
      info.name = device_string(d, CL_DEVICE_NAME);
      info.type = (type & CL_DEVICE_TYPE_GPU) ? "GPU" : (type & CL_DEVICE_TYPE_CPU) ? "CPU" : "other";
      info.version = device_string(d, CL_DEVICE_VERSION);
      info.platform_id = p;
      info.device_id = d;
      out.push_back(info);
    }
  }
  if (out.empty()) fail("OpenCL: platforms exist but offer no device; ", kNoPlatformHelp);
  return out;
}

DeviceInfo select_device(const std::string& selector_in)
{
  std::string selector = selector_in;
  if (selector.empty())
    if (const char* env = std::getenv("BLOBCAST_DEVICE")) selector = env;
  std::vector<DeviceInfo> devices = list_devices();
  const DeviceInfo* pick = nullptr;
  if (selector.empty()) {
    for (const auto& d : devices)
      if (!pick && d.type == "GPU") pick = &d;
    if (!pick) pick = &devices.front();
  } else if (selector.find_first_not_of("0123456789") == std::string::npos) {
    size_t i = std::stoul(selector);
    if (i >= devices.size()) fail("device selector '", selector, "': no such device index (", devices.size(), " devices; see `blobcast devices`)");
    pick = &devices[i];
  } else {
    for (const auto& d : devices)
      if (!pick && (d.name.find(selector) != std::string::npos || d.platform.find(selector) != std::string::npos))
        pick = &d;
    if (!pick) fail("device selector '", selector, "': no device or platform name contains it (see `blobcast devices`)");
  }
  return *pick;
}

bool device_has_extension(cl_device_id device, const std::string& extension)
{
  std::istringstream words(device_string(device, CL_DEVICE_EXTENSIONS));
  for (std::string w; words >> w;)
    if (w == extension) return true;
  return false;
}

ClRuntime::ClRuntime(const std::string& selector) : ClRuntime(selector, {}) {}

ClRuntime::ClRuntime(const std::string& selector, const std::vector<cl_context_properties>& extra_properties)
{
  device_ = select_device(selector);
  cl_int err = CL_SUCCESS;
  std::vector<cl_context_properties> props = {CL_CONTEXT_PLATFORM,
                                              reinterpret_cast<cl_context_properties>(device_.platform_id)};
  props.insert(props.end(), extra_properties.begin(), extra_properties.end());
  props.push_back(0);
  context_ = ClContext(clCreateContext(props.data(), 1, &device_.device_id, nullptr, nullptr, &err));
  cl_check(err, "clCreateContext");
  queue_ = ClQueue(clCreateCommandQueue(context_.h, device_.device_id, 0, &err));
  cl_check(err, "clCreateCommandQueue");
}

void ClRuntime::forget_programs()
{
  programs_forgotten_ += programs_.size();
  programs_.clear();
  ahead_.clear();
}

std::string ClRuntime::description() const
{
  return device_.name + " (" + device_.type + ", " + device_.platform + ", " + device_.version + ")";
}

size_t ClRuntime::max_work_group_size() const
{
  size_t n = 1;
  clGetDeviceInfo(device_.device_id, CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof(n), &n, nullptr);
  return n;
}

size_t ClRuntime::base_address_alignment() const
{
  cl_uint bits = 0;
  if (clGetDeviceInfo(device_.device_id, CL_DEVICE_MEM_BASE_ADDR_ALIGN, sizeof(bits), &bits, nullptr) != CL_SUCCESS)
    return 0;
  return bits / 8;
}

cl_program ClRuntime::program(const std::string& main_file, const std::map<std::string, std::string>& defines)
{
  return make_program(main_file, defines, true);
}

bool ClRuntime::load_cached_program(const std::string& main_file, const std::map<std::string, std::string>& defines)
{
  std::string options = last_options_;
  bool cached = last_cached_, ahead = last_ahead_;
  bool loaded = make_program(main_file, defines, false) != nullptr;
  last_options_ = options;  // the log names the programs the renders asked for
  last_cached_ = cached;
  last_ahead_ = ahead;
  return loaded;
}

cl_program ClRuntime::make_program(const std::string& main_file, const std::map<std::string, std::string>& defines,
                                   bool build_if_absent)
{
  std::string options = "-cl-std=CL1.2 -cl-single-precision-constant";
  for (const auto& [k, v] : defines) options += " -D" + k + "=" + v;
  last_options_ = options;
  std::string key = main_file + "|" + options;
  last_ahead_ = false;
  if (auto it = programs_.find(key); it != programs_.end()) {
    last_cached_ = true;
    if (build_if_absent) last_ahead_ = ahead_.erase(key) > 0;  // the first program() call after the early load
    return it->second.h;
  }
  std::string source = "// build options: " + options + "\n" + kernel_source(main_file);

  // On-disk cache of device binaries, keyed by source, options and driver.
  std::filesystem::path dir = cache_dir();
  std::string driver = device_string(device_.device_id, CL_DRIVER_VERSION);
  uint64_t h = fnv1a(source + "|" + device_.platform + "|" + device_.name + "|" + driver + "|" + device_.version);
  char hex[17];
  snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  std::filesystem::path cached = dir.empty() ? std::filesystem::path() : dir / (std::string(hex) + ".bin");
  cl_int err = CL_SUCCESS;
  ClProgram prog;
  last_cached_ = false;
  if (!cached.empty()) {
    std::string bin = read_file_if_present(cached.string()).value_or("");
    if (!bin.empty()) {
      const unsigned char* ptr = reinterpret_cast<const unsigned char*>(bin.data());
      size_t len = bin.size();
      cl_int status = CL_SUCCESS;
      prog = ClProgram(clCreateProgramWithBinary(context_.h, 1, &device_.device_id, &len, &ptr, &status, &err));
      if (err == CL_SUCCESS && status == CL_SUCCESS &&
          clBuildProgram(prog.h, 1, &device_.device_id, options.c_str(), nullptr, nullptr) == CL_SUCCESS) {
        last_cached_ = true;
      } else {
        prog.reset();
      }
    }
  }
  if (!prog.h && !build_if_absent) return nullptr;
  if (!prog.h) {
    const char* src = source.c_str();
    size_t len = source.size();
    prog = ClProgram(clCreateProgramWithSource(context_.h, 1, &src, &len, &err));
    cl_check(err, "clCreateProgramWithSource");
    err = clBuildProgram(prog.h, 1, &device_.device_id, options.c_str(), nullptr, nullptr);
    if (err != CL_SUCCESS) {
      size_t n = 0;
      clGetProgramBuildInfo(prog.h, device_.device_id, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
      std::string log(n, '\0');
      clGetProgramBuildInfo(prog.h, device_.device_id, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
      fail("OpenCL: clBuildProgram failed with ", cl_error_name(err), " (", err, ") for ", main_file,
           " with options '", options, "' on ", device_.name, "; build log:\n", log);
    }
    if (!cached.empty()) {  // best effort: a cache that cannot be written only costs time
      size_t bin_size = 0;
      if (clGetProgramInfo(prog.h, CL_PROGRAM_BINARY_SIZES, sizeof(bin_size), &bin_size, nullptr) == CL_SUCCESS &&
          bin_size > 0) {
        std::string bin(bin_size, '\0');
        unsigned char* ptr = reinterpret_cast<unsigned char*>(bin.data());
        if (clGetProgramInfo(prog.h, CL_PROGRAM_BINARIES, sizeof(ptr), &ptr, nullptr) == CL_SUCCESS) {
          std::error_code ec;
          std::filesystem::create_directories(dir, ec);
          std::filesystem::path tmp = cached;
          tmp += ".tmp" + std::to_string(getpid());
          std::ofstream(tmp, std::ios::binary).write(bin.data(), static_cast<std::streamsize>(bin.size()));
          std::filesystem::rename(tmp, cached, ec);
          if (ec) std::filesystem::remove(tmp, ec);
        }
      }
    }
  }
  cl_program built = prog.h;
  programs_[key] = std::move(prog);
  if (!build_if_absent) ahead_.insert(key);  // loaded ahead of the program() call that will want it
  return built;
}

}  // namespace bc
