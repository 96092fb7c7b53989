// Found first on the include path of the scene and reference libraries (CMakeLists.txt): they
// describe and check renderings without OpenCL, so including an OpenCL header there is an error.
#error "host/scene/ and host/reference/ must not include OpenCL headers (see CMakeLists.txt)"
