// Definitions of the render flags; names and defaults are the interface (README "render").
#include "app/render_options.h"

#include "util/error.h"

namespace vr::app {
namespace {

void add_vec3(CLI::App& cmd, const char* name, std::vector<float>& target, const char* help) {
  cmd.add_option(name, target, help)->delimiter(',')->expected(3);
}

glm::vec3 to_vec3(const std::vector<float>& v) { return {v[0], v[1], v[2]}; }

}  // namespace

void add_render_options(CLI::App& cmd, RenderOptions& o) {
  RenderSettings& s = o.settings;
  cmd.add_option("--width", s.width, "image width")->capture_default_str();
  cmd.add_option("--height", s.height, "image height")->capture_default_str();
  cmd.add_option("--interp", o.interp, "interpolation")->check(CLI::IsMember({"nearest", "trilinear"}))->capture_default_str();
  cmd.add_option("--composite", o.composite, "compositing order")
      ->check(CLI::IsMember({"forward", "backward"}))
      ->capture_default_str();
  cmd.add_option("--shadows", o.shadows, "volumetric shadows")->check(CLI::IsMember({"none", "rays"}))->capture_default_str();
  cmd.add_option("--dt", s.dt, "ray step, world units")->capture_default_str();
  cmd.add_option("--shadow-dt", s.shadow_dt, "shadow-ray step, world units")->capture_default_str();
  cmd.add_option("--gain", s.gain, "classifier gain G")->capture_default_str();
  cmd.add_option("--gradient-boost", s.gradient_boost, "classifier gradient enhancement gamma")->capture_default_str();
  cmd.add_option("--ambient", s.ambient, "ambient light (white)")->capture_default_str();
  cmd.add_option("--shininess", s.shininess, "integer Phong exponent")->capture_default_str();
  cmd.add_option("--kappa", s.kappa, "shadow extinction coefficient")->capture_default_str();
  cmd.add_option("--early-termination", s.early_termination,
                 "forward compositing stops at this accumulated opacity (1 = off)")
      ->capture_default_str();
  auto* light = cmd.add_option("--light", o.light, "absolute light position X,Y,Z")->delimiter(',')->expected(3);
  auto* offset = cmd.add_option("--light-offset", o.light_offset, "light position relative to the camera (default 0,5,0)")
                     ->delimiter(',')
                     ->expected(3);
  light->excludes(offset);
  add_vec3(cmd, "--light-color", o.light_color, "light colour R,G,B (default 1,1,1)");
  add_vec3(cmd, "--background", o.background, "background colour R,G,B, linear (default 0,0,0)");
  add_vec3(cmd, "--camera-pos", o.camera_pos, "camera position X,Y,Z (default: fitted view from -z)");
  add_vec3(cmd, "--look-at", o.look_at, "look-at point (default: box centre)");
  add_vec3(cmd, "--up", o.up, "up vector (default 0,1,0)");
  cmd.add_option("--fov", s.camera.fov_degrees, "vertical field of view, degrees")->capture_default_str();
  cmd.add_flag("--report-camera", s.camera.report_camera, "the report's camera: box centre - 2.5*(0,0,Lz)");
  cmd.add_option("--gamma", o.gamma, "display gamma of PNG output (1 = linear)")->capture_default_str();
  cmd.add_flag("--alpha", o.alpha, "PNG with alpha: un-premultiplied colour, no background");
}

RenderSettings RenderOptions::resolve() const {
  RenderSettings s = settings;
  s.interp = interp == "nearest" ? Interp::nearest : Interp::trilinear;
  s.composite = composite == "backward" ? Composite::backward : Composite::forward;
  s.shadows = shadows == "rays" ? Shadows::rays : Shadows::none;
  if (!light.empty()) s.light_position = to_vec3(light);
  if (!light_offset.empty()) s.light_offset = to_vec3(light_offset);
  if (!light_color.empty()) s.light_color = to_vec3(light_color);
  if (!camera_pos.empty()) s.camera.position = to_vec3(camera_pos);
  if (!look_at.empty()) s.camera.look_at = to_vec3(look_at);
  if (!up.empty()) s.camera.up = to_vec3(up);
  if (s.camera.report_camera && s.camera.position) throw InputError("--report-camera and --camera-pos exclude each other");
  return s;
}

EncodeOptions RenderOptions::encode_options() const {
  EncodeOptions e;
  if (!background.empty()) e.background = to_vec3(background);
  e.gamma = gamma;
  e.alpha = alpha;
  if (!(gamma > 0.0f)) throw InputError("--gamma must be positive");
  return e;
}

}  // namespace vr::app
