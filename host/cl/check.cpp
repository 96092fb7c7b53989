// OpenCL status names and the error objects thrown by VR_CL_CHECK.
#include "cl/check.h"

#include <cstdio>

namespace vr::cl {
namespace {

// "clEnqueueNDRangeKernel(queue, ...)" -> "clEnqueueNDRangeKernel"
std::string call_name(const char* call_text) {
  std::string s(call_text);
  const auto paren = s.find('(');
  return paren == std::string::npos ? s : s.substr(0, paren);
}

// Out-of-memory style statuses mean the device is too small, not that the program is wrong.
bool is_resource_status(cl_int status) {
  return status == CL_OUT_OF_RESOURCES || status == CL_OUT_OF_HOST_MEMORY ||
         status == CL_MEM_OBJECT_ALLOCATION_FAILURE || status == CL_INVALID_BUFFER_SIZE;
}

}  // namespace

std::string error_name(cl_int status) {
  switch (status) {
#define VR_CASE(code) \
  case code:          \
    return #code;
    VR_CASE(CL_SUCCESS)
    VR_CASE(CL_DEVICE_NOT_FOUND)
    VR_CASE(CL_DEVICE_NOT_AVAILABLE)
    VR_CASE(CL_COMPILER_NOT_AVAILABLE)
    VR_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    VR_CASE(CL_OUT_OF_RESOURCES)
    VR_CASE(CL_OUT_OF_HOST_MEMORY)
    VR_CASE(CL_PROFILING_INFO_NOT_AVAILABLE)
    VR_CASE(CL_MEM_COPY_OVERLAP)
    VR_CASE(CL_IMAGE_FORMAT_MISMATCH)
    VR_CASE(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    VR_CASE(CL_BUILD_PROGRAM_FAILURE)
    VR_CASE(CL_MAP_FAILURE)
    VR_CASE(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    VR_CASE(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    VR_CASE(CL_COMPILE_PROGRAM_FAILURE)
    VR_CASE(CL_LINKER_NOT_AVAILABLE)
    VR_CASE(CL_LINK_PROGRAM_FAILURE)
    VR_CASE(CL_DEVICE_PARTITION_FAILED)
    VR_CASE(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    VR_CASE(CL_INVALID_VALUE)
    VR_CASE(CL_INVALID_DEVICE_TYPE)
    VR_CASE(CL_INVALID_PLATFORM)
    VR_CASE(CL_INVALID_DEVICE)
    VR_CASE(CL_INVALID_CONTEXT)
    VR_CASE(CL_INVALID_QUEUE_PROPERTIES)
    VR_CASE(CL_INVALID_COMMAND_QUEUE)
    VR_CASE(CL_INVALID_HOST_PTR)
    VR_CASE(CL_INVALID_MEM_OBJECT)
    VR_CASE(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    VR_CASE(CL_INVALID_IMAGE_SIZE)
    VR_CASE(CL_INVALID_SAMPLER)
    VR_CASE(CL_INVALID_BINARY)
    VR_CASE(CL_INVALID_BUILD_OPTIONS)
    VR_CASE(CL_INVALID_PROGRAM)
    VR_CASE(CL_INVALID_PROGRAM_EXECUTABLE)
    VR_CASE(CL_INVALID_KERNEL_NAME)
    VR_CASE(CL_INVALID_KERNEL_DEFINITION)
    VR_CASE(CL_INVALID_KERNEL)
    VR_CASE(CL_INVALID_ARG_INDEX)
    VR_CASE(CL_INVALID_ARG_VALUE)
    VR_CASE(CL_INVALID_ARG_SIZE)
    VR_CASE(CL_INVALID_KERNEL_ARGS)
    VR_CASE(CL_INVALID_WORK_DIMENSION)
    VR_CASE(CL_INVALID_WORK_GROUP_SIZE)
    VR_CASE(CL_INVALID_WORK_ITEM_SIZE)
    VR_CASE(CL_INVALID_GLOBAL_OFFSET)
    VR_CASE(CL_INVALID_EVENT_WAIT_LIST)
    VR_CASE(CL_INVALID_EVENT)
    VR_CASE(CL_INVALID_OPERATION)
    VR_CASE(CL_INVALID_GL_OBJECT)
    VR_CASE(CL_INVALID_BUFFER_SIZE)
    VR_CASE(CL_INVALID_MIP_LEVEL)
    VR_CASE(CL_INVALID_GLOBAL_WORK_SIZE)
    VR_CASE(CL_INVALID_PROPERTY)
    VR_CASE(CL_INVALID_IMAGE_DESCRIPTOR)
    VR_CASE(CL_INVALID_COMPILER_OPTIONS)
    VR_CASE(CL_INVALID_LINKER_OPTIONS)
    VR_CASE(CL_INVALID_DEVICE_PARTITION_COUNT)
#undef VR_CASE
    case -1001:
      return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
      return "CL_UNKNOWN_ERROR(" + std::to_string(status) + ")";
  }
}

CallError::CallError(cl_int status, const std::string& call)
    : vr::Error(is_resource_status(status) ? kExitDeviceLimit : kExitInternal,
                "OpenCL call " + call + " failed with " + error_name(status)),
      status_(status) {}

void throw_cl_error(cl_int status, const char* call_text) { throw CallError(status, call_name(call_text)); }

void log_cl_error(cl_int status, const char* call_text) noexcept {
  std::fprintf(stderr, "volrender: warning: %s failed with %s\n", call_name(call_text).c_str(),
               error_name(status).c_str());
}

}  // namespace vr::cl
