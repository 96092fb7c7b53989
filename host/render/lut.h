// The device path's transfer-function table: the TF baked into `--lut-size` entries (the kernel
// samples it; the reference evaluates the TF's control points itself), the opacity correction
// for the step, and the bounds empty-space skipping needs.
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "scene/settings.h"
#include "scene/transfer_function.h"

namespace vr {

// --- The device lookup table.
//
// bake_lut returns `size` RGBA entries (straight colour, same layout as cl_float4), entry i =
// tf.evaluate(i / (size - 1.0)). Every consumer on the device path (the kernel, lut_sample below)
// samples it with this rule, written here once:
//
//   x = density;  if (!(x >= 0)) x = 0;  if (x > 1) x = 1;   // clamp; NaN -> 0
//   t = x * (size - 1);
//   i = min((int)t, size - 2);                               // floor, since t >= 0
//   f = t - i;
//   return lut[i] + f * (lut[i + 1] - lut[i]);               // OpenCL mix(lut[i], lut[i+1], f)
//
// Entry i sits at density i/(size-1), not at the texel centre (i+0.5)/size that an OpenCL
// image with CLK_FILTER_LINEAR uses (which on typical GPUs also quantises f, often to 8 bits):
// a kernel that samples an image must use coordinate (t + 0.5)/size and accept that difference.
// Throws InputError if size is outside [kMinLutSize, kMaxLutSize].
std::vector<glm::vec4> bake_lut(const TransferFunction& tf, int size);

// The rule above, on the host (lut.size() >= 2).
glm::vec4 lut_sample(const std::vector<glm::vec4>& lut, float density) noexcept;

// --- Opacity bounds over a density interval, for empty-space skipping. lo and hi are clamped
// --- to [0,1] (NaN -> 0) and swapped if lo > hi.

// The exact maximum of lut_sample(lut, x).a over x in [lo, hi], found in the rule's own scaled
// coordinate t = x * (size - 1), so float rounding of t cannot drop an entry (only the final
// interpolation may round, by an ulp, as it does in the kernel too). Use this one when the
// renderer samples the baked LUT: between entries the LUT can exceed the TF's own maximum over
// [lo, hi] (an entry just outside [lo, hi] leaks in through the interpolation).
float lut_max_alpha(const std::vector<glm::vec4>& lut, float lo, float hi) noexcept;


// The opacity of a TF value after correction for the step: 1 - (1 - a)^(dt / unit distance).
float corrected_opacity(float alpha, float dt, float unit_distance);

// The device lookup table, lut_size entries over density [0,1]: for the tf classifier the TF,
// its opacity corrected for dt when compositing (projections use the TF's own opacity); for the
// report's classifier exp(-density dt) in .x; for media the emission colours over t in [0, 1]
// (render/emission_table.h).
std::vector<glm::vec4> make_device_lut(const RenderSettings& settings);

// --- The pre-integration table (--preintegrate).
//
// VR_PREINT_SIZE^2 entries (N per axis), entry [b * N + f]: the premultiplied colour and opacity
// of a ray segment of length dt whose density runs linearly from s_f = f/(N-1) at its front (the
// end nearer the eye) to s_b = b/(N-1) at its back. The TF (its baked table, `lut_size` entries)
// gives along the ramp a straight colour c(s) and an opacity a(s) per opacity_unit_distance u,
// that is an extinction tau(s) = -ln(1 - a(s)) / u; the entry is the emission-absorption
// integral over the segment, C = int c tau T dx, A = 1 - T(dt), T(x) = exp(-int_0^x tau). It is
// evaluated in 2|b - f| equal sub-steps (each spans half a table step of density), each with c
// and tau at its middle density, exactly integrated as a constant slab: so a constant segment
// (f = b) is one slab, 1 - (1 - a)^(dt/u) with colour c times it, the post-classified sample's
// opacity correction. The kernel interpolates the table bilinearly (kernels/preintegrate.cl).
std::vector<glm::vec4> make_preintegration_table(const RenderSettings& settings);

// A density below which the table's lookup (kernels/raymarch.cl, tf_lookup) gives zero opacity
// exactly: both entries it mixes lie in the table's run of leading zero opacities, with half an
// entry of margin for rounding; -inf when that run is shorter than two entries.
float tf_zero_below(const std::vector<glm::vec4>& lut);

}  // namespace vr
