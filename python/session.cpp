// See session.h.
#include "session.h"

#include "render/device_backend.h"

namespace vr::python {

Session::Session(const app::DeviceOptions& options) {
  app::ChosenBackend chosen = app::choose_backend(options);
  backend_ = std::move(chosen.backend);
  device_ = chosen.device;
  if (device_) device_->renderer().set_progress_threshold(0);  // no progress bar on a notebook's stderr
}

Session::~Session() = default;

const cl::DeviceInfo* Session::device() const { return device_ ? &device_->context().device() : nullptr; }

Image Session::render(const std::shared_ptr<const Volume>& volume, const RenderSettings& s, const Camera& camera) {
  std::lock_guard<std::mutex> lock(mutex_);
  // The same Volume object (immutable in Python) with the same device layout: reuse it.
  if (volume != volume_ || s.gradients != gradients_ || s.density_fetch != fetch_ || s.storage != storage_) {
    volume_.reset();
    backend_->prepare(*volume, s);
    volume_ = volume;  // kept alive until the next prepare(), as the backend needs
    gradients_ = s.gradients;
    fetch_ = s.density_fetch;
    storage_ = s.storage;
    ++counters_.volume_uploads;
  }
  Image img = backend_->render(s, camera).rgba;
  ++counters_.renders;
  return img;
}

nlohmann::json Session::bench(const Volume& volume, const RenderSettings& s, const Camera& camera,
                              const app::BenchConfig& config, nlohmann::json scene_json) {
  if (!device_) throw InputError("bench times the OpenCL backend: drop --backend reference");
  std::lock_guard<std::mutex> lock(mutex_);
  return app::bench_scene(device_->context(), volume, s, camera, config, std::move(scene_json));
}

Counters Session::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Counters c = counters_;
  c.programs = device_ ? device_->renderer().program_count() : 0;
  return c;
}

FrameTimes Session::last_times() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return device_ ? device_->renderer().last_times() : FrameTimes{};
}

nlohmann::ordered_json compare_backends(const app::DeviceOptions& options, const Volume& volume,
                                        const RenderSettings& settings, const Camera& camera,
                                        std::optional<Tolerance> tolerance, const std::string& diff_path) {
  if (options.reference()) throw InputError("compare renders on a device and with the reference: drop --backend reference");
  const cl::Context ctx(options.select());
  return app::compare_backends(ctx, volume, settings, camera, tolerance, diff_path);
}

}  // namespace vr::python
