// The state behind volrender.Renderer: the backend the CLI's choose_backend() makes (a device with
// its context, compiled programs and per-frame buffers, or the reference) and the last volume
// prepared on it, so a loop of renders in Python costs what the CLI's --frames does. Everything
// in the module that touches a renderer is in this file and session.cpp, so a change of the
// renderers' interface lands here only.
#pragma once
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "app/measure.h"
#include "app/options.h"
#include "cl/runtime.h"
#include "image/compare.h"
#include "image/image.h"
#include "render/renderer.h"
#include "scene/backend.h"
#include "volume/volume.h"

namespace vr {
class DeviceBackend;
}

namespace vr::python {

// How often the session reused or redid its work (Renderer.counters in Python).
struct Counters {
  unsigned long long renders = 0;
  unsigned long long volume_uploads = 0;  // volumes prepared: device uploads, or reference gradients
  size_t programs = 0;                    // ray-march programs compiled (device backend)
};

class Session {
 public:
  // Selects the device like the CLI (options, then VOLRENDER_PLATFORM/_DEVICE, then the default).
  explicit Session(const app::DeviceOptions& options);
  ~Session();

  bool reference() const { return !device_; }
  const cl::DeviceInfo* device() const;  // nullptr for the reference

  // Thread-safe (one render at a time per session); call without the GIL.
  Image render(const std::shared_ptr<const Volume>& volume, const RenderSettings& settings, const Camera& camera);
  // `bench --json`'s object on this session's device.
  nlohmann::json bench(const Volume& volume, const RenderSettings& settings, const Camera& camera,
                       const app::BenchConfig& config, nlohmann::json scene_json);

  Counters counters() const;
  FrameTimes last_times() const;

 private:
  mutable std::mutex mutex_;
  std::unique_ptr<Backend> backend_;
  DeviceBackend* device_ = nullptr;  // backend_ when it is the device's
  // The volume prepared on the backend and the layout it was prepared for.
  std::shared_ptr<const Volume> volume_;
  GradientStorage gradients_ = GradientStorage::automatic;
  DensityFetch fetch_ = DensityFetch::automatic;
  Storage storage_ = Storage::automatic;
  Counters counters_;
};

// `compare` on the device the options select: its keys and values.
nlohmann::ordered_json compare_backends(const app::DeviceOptions& options, const Volume& volume,
                                        const RenderSettings& settings, const Camera& camera,
                                        std::optional<Tolerance> tolerance, const std::string& diff_path = "");

}  // namespace vr::python
