// Checking OpenCL calls: the VR_CL_CHECK macros that name the failing call, a status-to-name
// table, and the errors the OpenCL layer throws (a failed call, a build error that carries the
// compiler log, no device, a device limit). All derive from util/error.h's vr::Error, the one
// home of error types and exit codes; this file is named for what it adds, the checks.
#pragma once
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <string>

#include "util/error.h"

namespace vr::cl {

// Name of an OpenCL status code ("CL_OUT_OF_RESOURCES"), or "CL_UNKNOWN_ERROR(<n>)".
std::string error_name(cl_int status);

// A failed OpenCL call: the status, its name and the call that returned it.
class CallError : public vr::Error {
 public:
  CallError(cl_int status, const std::string& call);
  cl_int status() const noexcept { return status_; }

 private:
  cl_int status_;
};

// clBuildProgram failed; what() holds the first line, log() the full per-device build log.
class BuildError : public vr::Error {
 public:
  BuildError(const std::string& message, std::string log)
      : vr::Error(kExitKernelBuild, message), log_(std::move(log)) {}
  const std::string& log() const noexcept { return log_; }

 private:
  std::string log_;
};

// No usable OpenCL platform or device.
class NoDeviceError : public vr::Error {
 public:
  explicit NoDeviceError(const std::string& message) : vr::Error(kExitNoDevice, message) {}
};

// The device cannot hold what we ask of it (checked before allocating, or reported by it).
class DeviceLimitError : public vr::Error {
 public:
  explicit DeviceLimitError(const std::string& message) : vr::Error(kExitDeviceLimit, message) {}
};

[[noreturn]] void throw_cl_error(cl_int status, const char* call_text);
// For destructors: report instead of throwing.
void log_cl_error(cl_int status, const char* call_text) noexcept;

}  // namespace vr::cl

// VR_CL_CHECK(clFoo(a, b)) throws vr::cl::CallError naming "clFoo" and the status on failure.
#define VR_CL_CHECK(call)                                                 \
  do {                                                                    \
    const cl_int vr_cl_status_ = (call);                                  \
    if (vr_cl_status_ != CL_SUCCESS) ::vr::cl::throw_cl_error(vr_cl_status_, #call); \
  } while (0)

// For a call whose status arrives separately (an errcode_ret out-parameter, or a status looked at
// before checking): names the call all the same.
#define VR_CL_CHECK_STATUS(status, call_name)                                          \
  do {                                                                                \
    const cl_int vr_cl_status_ = (status);                                            \
    if (vr_cl_status_ != CL_SUCCESS) ::vr::cl::throw_cl_error(vr_cl_status_, call_name); \
  } while (0)

// Destructor variant: logs to stderr, never throws.
#define VR_CL_CHECK_DTOR(call)                                            \
  do {                                                                    \
    const cl_int vr_cl_status_ = (call);                                  \
    if (vr_cl_status_ != CL_SUCCESS) ::vr::cl::log_cl_error(vr_cl_status_, #call); \
  } while (0)
