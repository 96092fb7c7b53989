// The scalar reference behind the Backend seam (scene/backend.h).
#pragma once
#include <vector>

#include "scene/backend.h"

namespace vr::reference {

class ReferenceBackend final : public Backend {
 public:
  std::string description() const override { return "reference"; }
  void prepare(const Volume& volume, const RenderSettings& settings) override;
  float max_gradient_norm() const override { return max_gradient_norm_; }
  std::vector<glm::vec4> gradient_density() const override { return gradient_density_; }
  Frame render(const RenderSettings& settings, const Camera& camera) override;

 private:
  const Volume* volume_ = nullptr;
  std::vector<glm::vec4> gradient_density_;
  float max_gradient_norm_ = 0;
};

}  // namespace vr::reference
