# libFuzzer targets, one per parser (configured by scripts/fuzz.sh; see docs/reliability.md):
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DVOLRENDER_FUZZ=ON -DVOLRENDER_TESTS=OFF
# vr_core's libraries are instrumented for coverage (fuzzer-no-link) and built with ASan+UBSan here, so a bug
# inside a loader is found and reported where it happens.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VOLRENDER_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(VR_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
foreach(lib vr_base vr_scene vr_reference vr_distribute vr_device vr_app)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${VR_FUZZ_SANITIZE})
endforeach()
target_compile_options(vr_vdb PRIVATE -fsanitize=fuzzer-no-link ${VR_FUZZ_SANITIZE})  # host/volume/vdb/, an object library of vr_base
# Whatever links vr_core (volrender too) needs the sanitizer runtimes.
target_link_options(vr_core INTERFACE -fsanitize=address,undefined)

# Volume loaders, by file extension. Add a target: a fuzz_NAME.cpp here, NAME in this list, seeds in
# seeds/NAME/ (and, in scripts/fuzz.sh, any from data/).
set(VR_FUZZ_TARGETS bin raw nrrd nhdr mhd mha vtk)
# Targets that reach a library with known crashes on corrupt input (OpenVDB 10.0.1: a heap overflow
# in io::bloscFromStream, see docs/reliability.md): built, run by name (scripts/fuzz.sh vdb 30), but
# not in `scripts/fuzz.sh list`, so test.sh's short fuzz pass does not fail on the library.
set(VR_FUZZ_LIBRARY_TARGETS vdb nvdb)
foreach(name IN LISTS VR_FUZZ_TARGETS VR_FUZZ_LIBRARY_TARGETS)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE vr_core)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${VR_FUZZ_SANITIZE})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND VR_FUZZ_EXECUTABLES fuzz_${name})
endforeach()
add_custom_target(fuzz_all DEPENDS ${VR_FUZZ_EXECUTABLES})
