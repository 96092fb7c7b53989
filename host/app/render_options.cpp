// Definitions of the render flags; names and defaults are the interface (docs/usage.md "Render flags").
#include "app/render_options.h"

#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "scene/colormaps.h"
#include "util/error.h"

namespace vr::app {
namespace {

void add_vec3(CLI::App& cmd, const char* name, std::vector<float>& target, const char* help) {
  cmd.add_option(name, target, help)->delimiter(',')->expected(3);
}

glm::vec3 to_vec3(const std::vector<float>& v) { return {v[0], v[1], v[2]}; }

// "x:0.1:0.6" -> keep x in [0.1, 0.6].
ClipRange parse_clip(const std::string& text) {
  ClipRange c;
  const std::string bad = "--clip '" + text + "': expected AXIS:MIN:MAX with AXIS x, y or z and finite MIN <= MAX";
  if (text.size() < 5 || text[1] != ':') throw InputError(bad);
  const std::string axes = "xyz";
  const auto axis = axes.find(char(std::tolower(static_cast<unsigned char>(text[0]))));
  if (axis == std::string::npos) throw InputError(bad);
  c.axis = int(axis);
  const std::string rest = text.substr(2);
  const auto colon = rest.find(':');
  if (colon == std::string::npos) throw InputError(bad);
  try {
    size_t used = 0;
    c.min = std::stof(rest.substr(0, colon), &used);
    if (used != colon) throw InputError(bad);
    const std::string hi = rest.substr(colon + 1);
    c.max = std::stof(hi, &used);
    if (used != hi.size()) throw InputError(bad);
  } catch (const std::logic_error&) {
    throw InputError(bad);
  }
  if (!(c.min <= c.max) || !std::isfinite(c.min) || !std::isfinite(c.max)) throw InputError(bad);
  return c;
}

// The camera: placement, projection, orbit.
void add_camera_options(CLI::App& cmd, RenderOptions& o) {
  RenderSettings& s = o.settings;
  add_vec3(cmd, "--camera-pos", o.camera_pos, "camera position X,Y,Z (default: fitted view from -z)");
  add_vec3(cmd, "--look-at", o.look_at, "look-at point (default: box centre)");
  add_vec3(cmd, "--up", o.up, "up vector (default 0,1,0)");
  cmd.add_option("--fov", s.camera.fov_degrees, "vertical field of view, degrees")->capture_default_str();
  cmd.add_flag("--report-camera", s.camera.report_camera, "the report's camera: box centre - 2.5*(0,0,Lz)");
  cmd.add_option("--projection", o.projection, "camera projection")
      ->check(CLI::IsMember(mode_names<Projection>()))
      ->capture_default_str();
  cmd.add_option("--ortho-height", o.ortho_height, "orthographic view height (default: the perspective view's at the look-at point)");
  cmd.add_option("--azimuth", o.azimuth, "orbit: degrees about the view-up through the box centre (vtkCamera::Azimuth)");
  cmd.add_option("--elevation", o.elevation, "orbit: degrees about the camera's right axis (vtkCamera::Elevation)");
  cmd.add_option("--distance", o.distance, "orbit: camera distance from the box centre (default: fitted)");
}

// --classifier media's flags (docs/media.md).
void add_media_options(CLI::App& cmd, RenderOptions& o) {
  RenderSettings::Media& m = o.settings.media;
  add_vec3(cmd, "--absorb", o.absorb, "media: absorption R,G,B per unit density per world unit (default 1,1,1)");
  add_vec3(cmd, "--scatter", o.scatter, "media: scattering R,G,B per unit density per world unit (default 9,9,9)");
  cmd.add_option("--phase-g", m.phase_g, "media: Henyey-Greenstein asymmetry in (-1, 1), 0 isotropic")
      ->capture_default_str();
  cmd.add_option("--emission", m.emission, "media: the channel that emits (--channel, or a .vdb grid)");
  cmd.add_option("--emission-range", o.emission_range,
                 "media: LO,HI of the emitting channel's stored values mapped to t in [0, 1] (default 0,1)")
      ->delimiter(',')
      ->expected(2);
  cmd.add_option("--emission-map", m.emission_map,
                 "media: emission colour over t: blackbody or a colormap preset (" + colormap_names_joined("|") + ")")
      ->capture_default_str();
  cmd.add_option("--blackbody-kelvin", o.blackbody_kelvin, "media: temperatures K0,K1 of t = 0 and 1 (default 800,2500)")
      ->delimiter(',')
      ->expected(2);
  cmd.add_option("--emission-scale", m.emission_scale, "media: emitted radiance per world unit at t = 1")
      ->capture_default_str();
}

}  // namespace

void add_render_options(CLI::App& cmd, RenderOptions& o) {
  RenderSettings& s = o.settings;
  cmd.add_option("--width", s.width, "image width")->capture_default_str();
  cmd.add_option("--height", s.height, "image height")->capture_default_str();
  cmd.add_option("--interp", o.interp, "interpolation")->check(CLI::IsMember(mode_names<Interp>()))->capture_default_str();
  cmd.add_option("--composite", o.composite, "compositing order")
      ->check(CLI::IsMember(mode_names<Composite>()))
      ->capture_default_str();
  cmd.add_option("--shadows", o.shadows, "volumetric shadows: none, rays (a shadow ray per shaded sample) or volume (a precomputed light volume)")
      ->check(CLI::IsMember(mode_names<Shadows>()))
      ->capture_default_str();
  cmd.add_option("--light-volume-size", s.light_volume_max_dim, "--shadows volume: light grid dims, capped at this per axis")
      ->capture_default_str();
  cmd.add_option("--gradients", o.gradients,
                 "shading gradients on the device: stored (20 bytes a voxel), on-the-fly (from the density, 4 bytes a "
                 "voxel) or auto (stored when it fits the device)")
      ->check(CLI::IsMember(mode_names<GradientStorage>()))
      ->capture_default_str();
  cmd.add_option("--density-fetch", o.density_fetch,
                 "primary-ray densities from the float buffer (interpolated in code) or a 3-D image (the device's "
                 "sampler); auto: an image on GPUs, the buffer elsewhere")
      ->check(CLI::IsMember(mode_names<DensityFetch>()))
      ->capture_default_str();
  cmd.add_option("--storage", o.storage,
                 "the volume on the device: dense, bricks (an index of 8^3 bricks and an atlas of the non-constant "
                 "ones) or auto (bricks when they take at most 2/3 of the dense bytes)")
      ->check(CLI::IsMember(mode_names<Storage>()))
      ->capture_default_str();
  cmd.add_flag("--no-empty-space-skipping", o.no_skipping, "march every sample (for timing; the image is the same)");
  cmd.add_option("--dt", s.dt, "ray step, world units")->capture_default_str();
  cmd.add_option("--shadow-dt", s.shadow_dt, "shadow-ray step, world units")->capture_default_str();
  cmd.add_option("--gain", s.gain, "classifier gain G")->capture_default_str();
  cmd.add_option("--gradient-boost", s.gradient_boost, "classifier gradient enhancement gamma")->capture_default_str();
  cmd.add_option("--gradient-max", s.gradient_max,
                 "gradient norm the boost and --gradient-opacity divide by (0: the volume's largest, see `info`; "
                 "fix it for a --sequence)")
      ->capture_default_str();
  cmd.add_option("--ambient", s.ambient, "ambient light (white)")->capture_default_str();
  cmd.add_option("--shininess", s.shininess, "integer Phong exponent")->capture_default_str();
  cmd.add_option("--kappa", s.kappa, "shadow extinction coefficient")->capture_default_str();
  cmd.add_option("--early-termination", s.early_termination,
                 "forward compositing stops at this accumulated opacity (1 = off; backward never stops)")
      ->capture_default_str();
  auto* light = cmd.add_option("--light", o.light, "absolute light position X,Y,Z")->delimiter(',')->expected(3);
  auto* offset = cmd.add_option("--light-offset", o.light_offset, "light position relative to the camera (default 0,5,0)")
                     ->delimiter(',')
                     ->expected(3);
  light->excludes(offset);
  auto* light_dir = cmd.add_option("--light-dir", o.light_dir,
                                   "directional light arriving from X,Y,Z (towards the light), instead of the point light")
                        ->delimiter(',')
                        ->expected(3);
  light_dir->excludes(light)->excludes(offset);
  add_vec3(cmd, "--light-color", o.light_color, "light colour R,G,B (default 1,1,1)");
  add_vec3(cmd, "--background", o.background, "background colour R,G,B, linear (default 0,0,0)");
  add_camera_options(cmd, o);
  cmd.add_option("--clip", o.clips, "keep AXIS:MIN:MAX (x|y|z, world units); repeatable");

  cmd.add_option("--classifier", o.classifier,
                 "report (the report's formula), tf (1D transfer function) or media (absorbing, scattering and "
                 "emitting medium)")
      ->check(CLI::IsMember(mode_names<Classifier>()))
      ->capture_default_str();
  cmd.add_option("--tf", o.tf_file, "transfer-function JSON (our schema or a ParaView colour-map export); implies --classifier tf");
  cmd.add_option("--colormap", o.colormap, "preset colours: " + colormap_names_joined("|") + "; implies --classifier tf");
  cmd.add_option("--opacity-points", o.opacity_points, "TF opacity D:A,D:A,... over mapped density (default 0:0,1:1)");
  cmd.add_option("--opacity-unit-distance", s.opacity_unit_distance,
                 "TF opacity is per this distance; per sample 1-(1-a)^(dt/U) (VTK convention)")
      ->capture_default_str();
  cmd.add_option("--lut-size", s.lut_size, "entries of the device's TF table")->capture_default_str();
  cmd.add_option("--diffuse", s.diffuse, "tf/isosurface diffuse coefficient")->capture_default_str();
  cmd.add_option("--specular", s.specular, "tf/isosurface specular coefficient")->capture_default_str();
  cmd.add_option("--specular-power", s.specular_power, "tf/isosurface integer specular exponent")->capture_default_str();
  cmd.add_flag("--headlight", s.headlight, "light at the camera (instead of --light/--light-offset)");
  cmd.add_flag("--one-sided", o.one_sided, "tf/isosurface: no two-sided lighting");
  cmd.add_flag("--no-shading", o.no_shading, "tf/isosurface: the TF colour without lighting");
  cmd.add_flag("--gradient-opacity", s.gradient_opacity, "tf: scale opacity by |gradient| / max |gradient|");
  cmd.add_flag("--preintegrate", s.preintegrate,
               "tf + composite: classify each segment between two samples from a pre-integrated (front, back) "
               "density table: sharp TFs at a larger --dt");
  add_media_options(cmd, o);
  cmd.add_option("--blend", o.blend, "composite, mip, minip, average or isosurface")
      ->check(CLI::IsMember(mode_names<Blend>()))
      ->capture_default_str();
  cmd.add_option("--iso", s.iso_value, "isosurface density (mapped units)")->capture_default_str();
  cmd.add_flag("--jitter", s.jitter, "per-pixel start offset in [0,dt) from a hash of pixel and frame");
  cmd.add_option("--frame", s.frame_index, "frame index (seeds the jitter)")->capture_default_str();
  cmd.add_option("--gamma", o.gamma, "display gamma of PNG output (1 = linear)")->capture_default_str();
  cmd.add_flag("--alpha", o.alpha, "PNG with alpha: un-premultiplied colour, no background");
  cmd.add_option("--bit-depth", o.bit_depth, "PNG bits a channel")->check(CLI::IsMember({8, 16}))->capture_default_str();
  cmd.add_option("--exr-type", o.exr_type, "EXR colour channels: half or float (Z is float)")
      ->check(CLI::IsMember({"half", "float"}))
      ->capture_default_str();
  cmd.add_option("--depth-threshold", s.depth_threshold,
                 "depth of compositing: the first sample where the accumulated opacity reaches this")
      ->capture_default_str();
}

RenderSettings RenderOptions::resolve() const {
  RenderSettings s = settings;
  s.interp = parse_mode<Interp>(interp);
  s.composite = parse_mode<Composite>(composite);
  s.shadows = parse_mode<Shadows>(shadows);
  s.empty_space_skipping = !no_skipping;
  s.gradients = parse_mode<GradientStorage>(gradients);
  s.density_fetch = parse_mode<DensityFetch>(density_fetch);
  s.storage = parse_mode<Storage>(storage);
  if (!light.empty()) s.light_position = to_vec3(light);
  if (!light_offset.empty()) s.light_offset = to_vec3(light_offset);
  if (!light_color.empty()) s.light_color = to_vec3(light_color);
  if (!light_dir.empty()) s.light_direction = to_vec3(light_dir);
  if (!absorb.empty()) s.media.absorb = to_vec3(absorb);
  if (!scatter.empty()) s.media.scatter = to_vec3(scatter);
  if (!emission_range.empty()) s.media.emission_range = {emission_range[0], emission_range[1]};
  if (!blackbody_kelvin.empty()) s.media.blackbody_kelvin = {blackbody_kelvin[0], blackbody_kelvin[1]};
  if (!camera_pos.empty()) s.camera.position = to_vec3(camera_pos);
  if (!look_at.empty()) s.camera.look_at = to_vec3(look_at);
  if (!up.empty()) s.camera.up = to_vec3(up);
  if (s.camera.report_camera && s.camera.position) throw InputError("--report-camera and --camera-pos exclude each other");
  s.camera.projection = parse_mode<Projection>(projection);
  s.camera.ortho_height = ortho_height;
  s.camera.azimuth = azimuth;
  s.camera.elevation = elevation;
  s.camera.distance = distance;
  for (const auto& text : clips) s.clips.push_back(parse_clip(text));
  s.shading = !no_shading;
  s.two_sided = !one_sided;
  s.blend = parse_mode<Blend>(blend);
  // A TF source selects the tf classifier; --classifier tf alone uses viridis with the default ramp.
  if (classifier == "media") {
    if (!tf_file.empty() || !colormap.empty() || !opacity_points.empty())
      throw InputError("--classifier media takes no --tf, --colormap or --opacity-points (a medium's colours come "
                       "from --absorb, --scatter and --emission-map)");
    s.classifier = Classifier::media;
  } else if (classifier == "tf" || !tf_file.empty() || !colormap.empty()) {
    s.classifier = Classifier::tf;
    if (!tf_file.empty() && !colormap.empty()) throw InputError("--tf and --colormap exclude each other");
    if (!tf_file.empty()) {
      auto tf = load_transfer_function(tf_file);
      if (!opacity_points.empty()) tf.opacity = parse_opacity_points(opacity_points);
      s.tf = std::make_shared<TransferFunction>(std::move(tf));
    } else {
      s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function(
          colormap.empty() ? "viridis" : colormap,
          opacity_points.empty() ? std::nullopt : std::optional<std::string_view>(opacity_points)));
    }
  } else if (!opacity_points.empty()) {
    throw InputError("--opacity-points needs --classifier tf (or --tf / --colormap)");
  }
  return s;
}

EncodeOptions RenderOptions::encode_options() const {
  EncodeOptions e;
  if (!background.empty()) e.background = to_vec3(background);
  e.gamma = gamma;
  e.alpha = alpha;
  e.bit_depth = bit_depth;
  e.exr_type = exr_type == "float" ? ExrType::float32 : ExrType::half;
  if (!(gamma > 0.0f)) throw InputError("--gamma must be positive");
  return e;
}

Scene load_scene(const VolumeOptions& volume, const RenderOptions& render) {
  Scene scene{volume.for_render(render.resolve()).load(), {}, {}};
  auto [settings, camera] = resolve_for(scene.volume, render);
  scene.settings = std::move(settings);
  scene.camera = camera;
  return scene;
}

ResolvedRender resolve_for(const Volume& volume, const RenderOptions& render) {
  ResolvedRender r{render.resolve(), {}};
  r.camera = make_camera(r.settings.camera, volume, r.settings.width, r.settings.height);
  validate(r.settings, volume);
  return r;
}

void add_render_run_options(CLI::App& cmd, RenderRunOptions& a) {
  cmd.add_option("--out", a.out,
                 "output: image (.png, .pfm, .exr with depth as Z; with --frames or --sequence NAME_0000.png ...) "
                 "or video (.mp4 H.264, .webm VP9; needs --frames or --sequence)");
  cmd.add_option("--depth", a.depth, "also write the depth as a one-channel PFM (numbered like the frames)");
  cmd.add_option("--fps", a.fps, "video frame rate (default 24)");
  cmd.add_option("--crf", a.crf, "video quality, lower is better (default 18 for .mp4, 32 for .webm)");
  cmd.add_flag("--keep-frames", a.keep_frames, "video: also write the frames as NAME_0000.png ...");
  auto* progress = cmd.add_flag("--progress", a.progress, "show the progress line even when stderr is not a terminal");
  cmd.add_flag("--quiet", a.quiet, "no progress line")->excludes(progress);
  cmd.add_option("--frames", a.frames, "turntable: render N frames orbiting the box centre")->check(CLI::Range(1, 100000));
  cmd.add_option("--orbit", a.orbit, "turntable: degrees turned over all frames")->capture_default_str();
  cmd.add_option("--sequence", a.sequence,
                 "time series: one frame per file, NAME_0000.png ... (all on one grid, mapped by one value window)")
      ->excludes(cmd.get_option("--volume"))
      ->excludes(cmd.get_option("--procedural"))
      ->excludes(cmd.get_option("--frames"));
}

// On raw premultiplied RGBA (docs/accuracy.md). Trilinear: the same samples on both sides, so
// only float rounding differs (measured ~3e-6 on PoCL); no channel may be off by more than 1/255,
// the 8-bit display step. Nearest: a sample exactly between two voxels may round to either, so
// the difference is unbounded on a few pixels: bound their fraction (0.5 %) and the mean error
// over the image.
Tolerance compare_tolerance(const RenderSettings& s, bool gpu_sampler) {
  if (s.interp == Interp::nearest) return {std::numeric_limits<double>::max(), kNearestMaxFracOver, kNearestMaxMean};  // NaN still fails
  // --preintegrate: the device reads its 256x256 table bilinearly, the reference integrates each
  // segment exactly (docs/accuracy.md): 5/255 per channel, at most 5 % of pixels off by more
  // than 1/255, a mean of 0.5/255.
  if (s.preintegrate) return {5.0 / 255.0, 0.05, 0.5 / 255.0};
  const double max_abs = (gpu_sampler ? 4.0 : 1.0) / 255.0;
  return {max_abs, 0.0, max_abs};
}

}  // namespace vr::app
