// libFuzzer target: .vdb files through vr::load_volume_file (the OpenVDB/NanoVDB reader in
// host/volume/vdb/); see fuzz_volume.h. OpenVDB itself is not instrumented: coverage guides
// the fuzzer through our layout checks, and ASan still sees every access the library makes.
#include "tests/fuzz/fuzz_volume.h"
#include "tests/fuzz/vdb_alloc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static vr::fuzz::Scratch scratch;
  return vr::fuzz::fuzz_volume(scratch, "vdb", data, size);
}
