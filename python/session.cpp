// See session.h.
#include "session.h"

#include <vector>

#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "render/device_volume.h"

namespace vr::python {

struct Session::Prepared {
  std::shared_ptr<const Volume> volume;  // kept alive: the reference samples it in place
  GradientStorage gradients = GradientStorage::automatic;
  DensityFetch fetch = DensityFetch::automatic;
  std::unique_ptr<DeviceVolume> device;  // opencl
  std::vector<glm::vec4> reference_gradients;  // reference
  float reference_g_max = 0;
};

Session::Session(const app::DeviceOptions& options) {
  if (options.backend_kind() == app::Backend::opencl) {
    ctx_ = std::make_unique<cl::Context>(options.select());
    renderer_ = std::make_unique<DeviceRenderer>(*ctx_);
    renderer_->set_progress_threshold(0);  // no progress bar on a notebook's stderr
  }
}

Session::~Session() {
  prepared_.reset();  // device memory before the context
  renderer_.reset();
}

Image Session::render(const std::shared_ptr<const Volume>& volume, const RenderSettings& s, const Camera& camera) {
  std::lock_guard<std::mutex> lock(mutex_);
  // The same Volume object (immutable in Python) with the same device layout: reuse it.
  const bool reuse = prepared_ && prepared_->volume == volume &&
                     (!ctx_ || (prepared_->gradients == s.gradients && prepared_->fetch == s.density_fetch));
  if (!reuse) {
    prepared_.reset();  // the previous volume's device memory goes before the next one's
    auto p = std::make_unique<Prepared>();
    p->volume = volume;
    p->gradients = s.gradients;
    p->fetch = s.density_fetch;
    if (ctx_) {
      p->device = std::make_unique<DeviceVolume>(*ctx_, *volume, s.gradients, s.density_fetch);
    } else {
      p->reference_gradients = reference::central_difference_gradient(*volume);
      p->reference_g_max = reference::max_gradient_norm(p->reference_gradients);
    }
    prepared_ = std::move(p);
    ++counters_.volume_uploads;
  }
  Image img;
  if (ctx_) {
    img = renderer_->render(*prepared_->device, s, camera);
  } else {
    const reference::SampledVolume sv{*volume, prepared_->reference_gradients, prepared_->reference_g_max};
    img = reference::render(sv, s, camera);
  }
  ++counters_.renders;
  return img;
}

nlohmann::json Session::bench(const Volume& volume, const RenderSettings& s, const Camera& camera,
                              const app::BenchConfig& config, nlohmann::json scene_json) {
  if (!ctx_) throw InputError("bench times the OpenCL backend: drop --backend reference");
  std::lock_guard<std::mutex> lock(mutex_);
  return app::bench_scene(*ctx_, volume, s, camera, config, std::move(scene_json));
}

Counters Session::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Counters c = counters_;
  c.programs = renderer_ ? renderer_->program_count() : 0;
  return c;
}

FrameTimes Session::last_times() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return renderer_ ? renderer_->last_times() : FrameTimes{};
}

nlohmann::ordered_json compare_backends(const app::DeviceOptions& options, const Volume& volume,
                                        const RenderSettings& settings, const Camera& camera, glm::vec3 background,
                                        std::optional<Tolerance> tolerance) {
  const cl::Context ctx(options.select());
  return app::compare_backends(ctx, volume, settings, camera, background, tolerance);
}

}  // namespace vr::python
