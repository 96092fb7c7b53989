// Programs: assembly of the kernel sources, the build with its log, the binary cache.
#include "cl/runtime.h"

#include <sstream>

#include "cl/kernel_source.h"
#include "cl/program_cache.h"

namespace vr::cl {
namespace {

// A program built from the cache entry at `path`, or an empty handle when there is no valid
// entry for `key` or the driver refuses it (another driver build, a binary it cannot load): the
// caller then builds from source, so a bad entry costs one compile and never an error.
ProgramHandle program_from_cache(const Context& ctx, const std::string& path, const Digest& key,
                                 const std::string& options) {
  std::optional<CacheEntry> entry;
  try {
    entry = read_cache_entry(path);
  } catch (const std::exception&) {
    return {};  // e.g. no memory for a huge entry: build from source
  }
  if (!entry || entry->key != key || entry->binary.empty()) return {};
  const cl_device_id dev = ctx.device().device;
  const size_t bytes = entry->binary.size();
  const unsigned char* data = entry->binary.data();
  cl_int binary_status = CL_SUCCESS, status = CL_SUCCESS;
  ProgramHandle program(clCreateProgramWithBinary(ctx.context(), 1, &dev, &bytes, &data, &binary_status, &status));
  if (status != CL_SUCCESS || binary_status != CL_SUCCESS || !program) return {};
  if (clBuildProgram(program.get(), 1, &dev, options.c_str(), nullptr, nullptr) != CL_SUCCESS) return {};
  return program;
}

// Saves a freshly built program's binary. Best effort, so no VR_CL_CHECK: the program already
// works, and a driver that gives no binary or a directory we cannot write only costs the next
// run a compile.
void store_in_cache(cl_program program, const std::string& path, const Digest& key) noexcept {
  try {
    size_t bytes = 0;
    if (clGetProgramInfo(program, CL_PROGRAM_BINARY_SIZES, sizeof(bytes), &bytes, nullptr) != CL_SUCCESS ||
        bytes == 0)
      return;
    CacheEntry entry{key, std::vector<unsigned char>(bytes)};
    unsigned char* data = entry.binary.data();
    if (clGetProgramInfo(program, CL_PROGRAM_BINARIES, sizeof(data), &data, nullptr) != CL_SUCCESS) return;
    write_cache_entry(path, entry);
  } catch (...) {
    // Out of memory for the copy: skip the entry.
  }
}

}  // namespace

Program::Program(const Context& ctx, const std::vector<std::string>& files,
                 const std::vector<std::pair<std::string, std::string>>& defines, const std::string& options) {
  // Fixed assembly order: generated defines, then each file, with #line so the build log points
  // into the right file. No device-side #include, so the binary can live anywhere.
  std::string source;
  for (const auto& [name, value] : defines) source += "#define " + name + " " + value + "\n";
  std::string names;
  for (const auto& f : files) {
    source += "#line 1 \"" + f + "\"\n" + kernel_source(f) + "\n";
    names += (names.empty() ? "" : ", ") + f;
  }
  build(ctx, source, options, program_cache_dir(), names);
}

Program Program::from_source(const Context& ctx, const std::string& source, const std::string& options,
                             const std::string& cache_dir, const std::string& what) {
  Program program;
  program.build(ctx, source, options, cache_dir, what);
  return program;
}

void Program::build(const Context& ctx, const std::string& source, const std::string& options,
                    const std::string& cache_dir, const std::string& what) {
  cl_device_id dev = ctx.device().device;
  const std::string opts = "-cl-std=CL1.2 " + options;

  // From the cache: the key covers everything the binary depends on (text, options, compiler).
  std::string entry_path;
  Digest key{};
  if (!cache_dir.empty()) {
    key = program_cache_key(device_identity(ctx.device()), opts, source);
    entry_path = cache_entry_path(cache_dir, key);
    program_ = program_from_cache(ctx, entry_path, key, opts);
    from_cache_ = bool(program_);
    if (from_cache_) return;
  }

  // From source; a failure is reported as it always was, whatever the cache held.
  const char* text = source.c_str();
  const size_t length = source.size();
  cl_int status = CL_SUCCESS;
  program_ = ProgramHandle(clCreateProgramWithSource(ctx.context(), 1, &text, &length, &status));
  VR_CL_CHECK_STATUS(status, "clCreateProgramWithSource");
  status = clBuildProgram(program_.get(), 1, &dev, opts.c_str(), nullptr, nullptr);
  if (status != CL_SUCCESS) {
    size_t n = 0;
    std::string log;
    if (clGetProgramBuildInfo(program_.get(), dev, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) == CL_SUCCESS && n > 1) {
      log.resize(n);
      clGetProgramBuildInfo(program_.get(), dev, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
      while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    }
    throw BuildError("OpenCL kernel build failed (" + error_name(status) + ") for " + what + " on " +
                         ctx.device().name,
                     log);
  }
  // Written (or a bad entry overwritten) only after a successful build.
  if (!entry_path.empty()) store_in_cache(program_.get(), entry_path, key);
}

}  // namespace vr::cl
