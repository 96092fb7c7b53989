// Decoding the embedded default scene with the project's one NRRD reader. The readers take file
// paths (they seek, and detached headers name other files), so the bytes are handed over as an
// anonymous in-memory file (memfd) that is never on disk and vanishes when closed.
#include "volume/default_scene.h"

#include <cerrno>
#include <cstring>

#include <sys/mman.h>
#include <unistd.h>

#include "util/error.h"

namespace vr {
namespace {

class MemoryFile {
 public:
  explicit MemoryFile(std::string_view bytes) : fd_(::memfd_create("volrender-default-scene", MFD_CLOEXEC)) {
    if (fd_ < 0) throw Error(kExitFailure, std::string("default scene: memfd_create failed: ") + std::strerror(errno));
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw Error(kExitFailure, std::string("default scene: cannot write to memory: ") + std::strerror(errno));
      done += size_t(n);
    }
  }
  ~MemoryFile() { ::close(fd_); }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

}  // namespace

Volume load_default_scene(const LoadOptions& options) {
  const MemoryFile file(embedded_default_scene());
  LoadOptions o = options;
  o.raw = RawOptions{};  // the file's own header says everything
  StoredGrid grid = load_stored_grid(file.path(), o);
  grid.name = kDefaultSceneName;
  // Densities as stored: float values as they are, integers divided by the type's maximum.
  o.range.reset();
  if (grid.dtype == DType::float32) grid.values_are_densities = true;
  else if (grid.dtype == DType::uint16) o.range = std::array<double, 2>{0.0, 65535.0};
  else if (grid.dtype == DType::uint8) o.range = std::array<double, 2>{0.0, 255.0};
  else throw Error(kExitFailure, "default scene: unexpected element type");
  Volume v = volume_from_grid(grid, o);
  v.source.name = kDefaultSceneName;
  return v;
}

}  // namespace vr
