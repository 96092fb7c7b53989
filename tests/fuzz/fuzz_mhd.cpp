// libFuzzer target: .mhd files (MetaImage headers with a data file) through vr::load_volume_file; see fuzz_volume.h.
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static vr::fuzz::Scratch scratch;
  return vr::fuzz::fuzz_volume(scratch, "mhd", data, size);
}
