#!/usr/bin/env bash
# Mutation testing: plants one fault at a time in a copy of kernels/ (loaded through
# VOLRENDER_KERNEL_DIR, no rebuild), runs the tests that should see it, and counts the mutants the
# tests kill. A mutant that survives is a hole in the tests, unless the table argues that it is
# equivalent (the same image by construction). `--full` also plants faults in host code that
# derives data for the device path only (in place, rebuilding BUILD_DIR per fault, then restoring
# each file with git checkout: commit first).
#   scripts/mutants.sh [BUILD_DIR]              every kernel mutant (default BUILD_DIR: build/)
#   scripts/mutants.sh --full [BUILD_DIR]       ... and the host-side mutants
#   scripts/mutants.sh --canaries [BUILD_DIR]   three kernel mutants (test.sh's release pass)
#   scripts/mutants.sh --only ID[,ID...] [BUILD_DIR]   scripts/mutants.sh --list
# Prints one line per mutant, then "mutants: killed K/T" and the survivors; exits 1 if any mutant
# survives without an argument, or if a planted fault no longer matches its file (each must
# change the text exactly once: a stale table is an error, not a pass).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

mode=kernel
only=""
while (($#)); do
  case $1 in
    --full) mode=full; shift ;;
    --canaries) mode=canaries; shift ;;
    --only) only=",${2:?--only needs IDs},"; shift 2 ;;
    --list) mode=list; shift ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
build=${1:-$root/build}

# --- The table. mutant ID FILE TAGS FROM TO WHAT: in FILE (under kernels/, or host/... for the
# --- host mutants), the literal text FROM (which must occur exactly once) becomes TO; TAGS is the
# --- vr_tests test spec that must fail (tags, or a test's name; no commas inside one spec). `equivalent ID "argument"` marks a survivor as equivalent.
ids=() files=() tags=() froms=() tos=() whats=()
declare -A equivalent=()
mutant() { ids+=("$1"); files+=("$2"); tags+=("$3"); froms+=("$4"); tos+=("$5"); whats+=("$6"); }
equivalent() { equivalent[$1]=$2; }

# Sampling (common.cl)
mutant cell-index common.cl "[stage]" \
  'const int3 c = clamp(convert_int3(u), (int3)(0), max(n - 2, (int3)(0)));' \
  'const int3 c = clamp(convert_int3(u) + (int3)(1, 0, 0), (int3)(0), max(n - 2, (int3)(0)));' \
  "off-by-one cell index on x"
mutant lerp-weights common.cl "[stage]" \
  'inline float lerp(float a, float b, float t) { return a + t * (b - a); }' \
  'inline float lerp(float a, float b, float t) { return b + t * (a - b); }' \
  "scalar lerp with swapped weights"
mutant lerp4-weights common.cl "[stage]" \
  'inline float4 lerp4(float4 a, float4 b, float t) { return a + t * (b - a); }' \
  'inline float4 lerp4(float4 a, float4 b, float t) { return b + t * (a - b); }' \
  "vector lerp (gradients, TF table) with swapped weights"
mutant trilinear-axis common.cl "[stage]" \
  'return lerp(lerp(x00, x10, f.y), lerp(x01, x11, f.y), f.z);' \
  'return lerp(lerp(x00, x10, f.y), lerp(x01, x11, f.y), f.y);' \
  "trilinear density weighs z by the y fraction"
mutant nearest-tie common.cl "[stage]" \
  '(c.f.y >= 0.5f ? (size_t)c.dj : 0)' \
  '(c.f.y >= 0.25f ? (size_t)c.dj : 0)' \
  "nearest rounds y at a quarter"
mutant gradient-sign common.cl "[stage]" \
  'n.y >= 3 ? (density[at + sy] - density[at - sy]) / (2.0f * v->spacing.y) : 0.0f,' \
  'n.y >= 3 ? (density[at - sy] - density[at + sy]) / (2.0f * v->spacing.y) : 0.0f,' \
  "stored/voxel gradient: y component's sign flipped"
mutant gradient-spacing common.cl "[stage]" \
  'n.z >= 3 ? (density[at + sz] - density[at - sz]) / (2.0f * v->spacing.z) : 0.0f);' \
  'n.z >= 3 ? (density[at + sz] - density[at - sz]) / (2.0f * v->spacing.x) : 0.0f);' \
  "voxel gradient divides z by the x spacing (equivalent on isotropic volumes)"
mutant otf-spacing common.cl "[stage]" \
  'return diff / (2.0f * spacing);' \
  'return diff / (2.0f * spacing.yxz);' \
  "on-the-fly interior gradient: x and y spacing swapped"
mutant otf-stencil common.cl "[stage]" \
  'trilerp2(r10.yz - ym0, yp0 - r00.yz, r11.yz - ym1, yp1 - r01.yz, c.f),' \
  'trilerp2(r10.yz - ym0, yp0 - r00.yz, yp1 - r01.yz, r11.yz - ym1, c.f),' \
  "on-the-fly interior gradient: y differences of two corners swapped"
mutant slab-far-face common.cl "[stage],[clip]" \
  'const float t0 = fmax(fmax(lo.x, lo.y), lo.z), t1 = fmin(fmin(hi.x, hi.y), hi.z);' \
  'const float t0 = fmax(fmax(lo.x, lo.y), lo.z), t1 = fmin(hi.x, hi.y);' \
  "slab test ignores the far z face (a clip face ignored)"
mutant slab-parallel common.cl "[stage]" \
  'if (any(parallel & (o < bmin | o > bmax))) return 0;' \
  '' \
  "axis-parallel rays outside a slab are not rejected"
mutant slab-empty-box common.cl "[clip]" \
  'if (any(bmin > bmax)) return 0;' \
  '' \
  "an empty (clipped-away) box is swapped into a slab again (the bug of issue 12)"
mutant shadow-step common.cl "[shadow]" \
  'sum += volume_sample_trilinear(density, P, p + ((float)j * step) * L);' \
  'sum += volume_sample_trilinear(density, P, p + ((float)j * 2.0f * step) * L);' \
  "shadow samples at twice the step"
mutant shadow-count common.cl "[shadow]" \
  'for (; j <= count && !(sum > limit); ++j)' \
  'for (; j < count && !(sum > limit); ++j)' \
  "the last shadow sample dropped"
mutant shadow-cutoff common.cl "[shadow]" \
  'for (; j <= count && !(sum > limit); ++j)' \
  'for (; j <= count; ++j)' \
  "shadow rays never stop at the transmittance cutoff"
mutant shadow-dt common.cl "[shadow]" \
  'return exp(-P->kappa * P->shadow_dt * shadow_density_sum(density, P, p, samples));' \
  'return exp(-P->kappa * shadow_density_sum(density, P, p, samples));' \
  "optical depth without the step length"
mutant pow-int common.cl "[stage]" \
  'VR_POW_INT_STEP(0) VR_POW_INT_STEP(1)' \
  'VR_POW_INT_STEP(1)' \
  "x^n loses bit 0 of n (odd exponents wrong)"

# Classification, shading and compositing (ray_sample.cl), the stages (march_*.cl) and the ray
# set-up (raymarch.cl)
mutant jet-channels ray_sample.cl "[stage]" \
  'return clamp((float3)(1.5f - fabs(4.0f * x - 3.0f), 1.5f - fabs(4.0f * x - 2.0f), 1.5f - fabs(4.0f * x - 1.0f)),' \
  'return clamp((float3)(1.5f - fabs(4.0f * x - 1.0f), 1.5f - fabs(4.0f * x - 2.0f), 1.5f - fabs(4.0f * x - 3.0f)),' \
  "jet with red and blue swapped"
mutant tf-entry ray_sample.cl "[stage]" \
  'return lerp4(lut[i], lut[i + 1], t - (float)i);' \
  'return lerp4(lut[max(i - 1, 0)], lut[i], t - (float)i);' \
  "TF lookup one entry low"
mutant report-boost ray_sample.cl "[stage]" \
  'const float boost = 1.0f + (g_max > 0.0f ? P->gradient_boost * g_norm / g_max : 0.0f);' \
  'const float boost = 1.0f + (g_max > 0.0f ? P->gradient_boost * g_norm : 0.0f);' \
  "gradient boost not normalised by the largest norm"
mutant report-ambient ray_sample.cl "[stage]" \
  'float3 phong = P->ambient * base;' \
  'float3 phong = (float3)(P->ambient);' \
  "report classifier's ambient term white instead of the colormap's colour"
mutant report-highlight ray_sample.cl "[stage]" \
  'const float specular = nl_rv.x > 0.0f ? pow_int(fmax(nl_rv.y, 0.0f), VR_SHININESS) : 0.0f;' \
  'const float specular = pow_int(fmax(nl_rv.y, 0.0f), VR_SHININESS);' \
  "report classifier's highlight on surfaces lit from behind"
mutant report-shadow ray_sample.cl "[aniso]" \
  'phong += T * P->light_color.xyz * (diffuse * base + (float3)(specular));' \
  'phong += P->light_color.xyz * (diffuse * base + (float3)(specular));' \
  "report classifier ignores the transmittance (shadows dropped)"
mutant phong-light-dir ray_sample.cl "[stage]" \
  'return (float2)(n_dot_l, dot(2.0f * n_dot_l * N - L, -view_dir));' \
  'return (float2)(n_dot_l, dot(2.0f * n_dot_l * N + L, -view_dir));' \
  "reflection vector R = 2(N.L)N + L"
mutant two-sided ray_sample.cl "[tf]" \
  'if ((P->shading_flags & VR_SHADE_TWO_SIDED) && dot(N, V) < 0.0f) N = -N;' \
  'if ((P->shading_flags & VR_SHADE_TWO_SIDED) && dot(N, V) > 0.0f) N = -N;' \
  "two-sided lighting flips the normals that face the viewer"
mutant surface-normal ray_sample.cl "[tf]" \
  'float3 N = -g / g_norm;' \
  'float3 N = g / g_norm;' \
  "surface normal along +gradient"
mutant gradient-opacity march_composite.cl "[tf]" \
  'a *= g_max > 0.0f ? fmin(fast_norm(g) / g_max, 1.0f) : 0.0f;' \
  'a *= g_max > 0.0f ? fmin(fast_norm(g) / g_max, 0.5f) : 0.0f;' \
  "gradient opacity capped at 0.5"
mutant ray-aspect raymarch.cl "[aniso]" \
  'const float x = (2.0f * ((float)px + 0.5f) / (float)W - 1.0f) * P->camera.aspect;' \
  'const float x = (2.0f * ((float)px + 0.5f) / (float)W - 1.0f);' \
  "primary rays ignore the aspect ratio"
mutant ortho-offset raymarch.cl "[tf]" \
  '*o = P->camera.position.xyz + P->ortho_half_height * (x * P->camera.right.xyz + y * P->camera.up.xyz);' \
  '*o = P->camera.position.xyz + P->ortho_half_height * (x * P->camera.right.xyz + y * P->camera.forward.xyz);' \
  "orthographic rays offset along the view direction instead of up"
mutant sample-count raymarch.cl "[mip]" \
  'ray.count = span >= 0.0f ? (int)span + 1 : 0;' \
  'ray.count = span >= 0.0f ? (int)span : 0;' \
  "the last sample of every ray dropped"
mutant jitter-dropped raymarch.cl "[tf]" \
  'const float j = jitter_offset((uint)px, (uint)py, (uint)P->frame_index);' \
  'const float j = 0.0f * jitter_offset((uint)px, (uint)py, (uint)P->frame_index);' \
  "jitter dropped"
mutant early-termination-backward march_composite.cl "[composite]" \
  'A = src.w + (1.0f - src.w) * A;' \
  'A = src.w + (1.0f - src.w) * A;
        if (A >= P->early_termination) { terminated = 1; break; }' \
  "backward compositing stops early (its first samples are the farthest)"
mutant early-termination-forward march_composite.cl "early ray termination changes a premultiplied image by at most 1 - threshold" \
  'if (A >= P->early_termination) {' \
  'if (A >= 0.5f * P->early_termination) {' \
  "forward compositing stops at half the threshold"
mutant forward-over march_composite.cl "[aniso]" \
  'C += (1.0f - A) * src.xyz;' \
  'C += src.xyz;' \
  "forward compositing without the (1 - A) factor"
mutant mip-first march_projection.cl "[mip]" \
  'v = fmax(v, rho);' \
  'v = k == 0 ? rho : v;' \
  "MIP keeps the first sample"
mutant minip-max march_projection.cl "[mip]" \
  'v = fmin(v, rho);' \
  'v = fmax(v == INFINITY ? rho : v, rho);' \
  "MinIP takes the maximum"
mutant average-count ray_sample.cl "[mip]" \
  'v /= (float)n;' \
  'v /= (float)(n + 1);' \
  "average divides by one sample too many"
mutant iso-refine march_isosurface.cl "[tf]" \
  'if (rho_mid >= P->iso_value) {' \
  'if (rho_mid < P->iso_value) {' \
  "isosurface bisection keeps the wrong half"
mutant light-volume-shift ray_sample.cl "[aniso],[shadow]" \
  'return vol_sample_trilinear(light_volume, &P->light_grid, p);' \
  'return vol_sample_trilinear(light_volume, &P->light_grid, p + P->light_grid.spacing.xyz);' \
  "light volume sampled one cell off"
mutant leap-radius march_composite.cl "empty-space skipping leaves the image unchanged to the bit" \
  'const float r = (float)(code < 128 ? code - 1 : code - 128);' \
  'const float r = (float)(code < 128 ? code : code - 128);' \
  "empty-space leap one cube too large"
mutant report-extinction ray_sample.cl "[stage]" \
  'return lerp(lut[i].x, lut[i + 1].x, t - (float)i);' \
  'return lut[i].x;' \
  "report extinction from the table without interpolation"
mutant iso-sample-count march_isosurface.cl "[stage]" \
  '++r.primary_samples;' \
  '(void)0;' \
  "the isosurface stage counts no samples (bench's samples/s)"
mutant kernel-arg-order raymarch.cl "[args]" \
  '__global const float4* lut, __global const uchar* macro_leap_codes,' \
  '__global const uchar* macro_leap_codes, __global const float4* lut,' \
  "render_image's signature reordered without its host table"

# Pre-integrated classification (preintegrate.cl, march_composite.cl)
mutant preint-front-back march_composite.cl "[preint]" \
  'return preintegrated_lookup(preint_table, rho_a, rho_b);' \
  'return preintegrated_lookup(preint_table, rho_b, rho_a);' \
  "forward segments looked up back to front"
mutant preint-partial preintegrate.cl "[preint]" \
  'const float exponent = ratio / (float)steps;' \
  'const float exponent = 1.0f / (float)steps;' \
  "a partial end segment integrated as a whole step"
mutant preint-bilinear preintegrate.cl "[preint]" \
  'e[VR_PREINT_SIZE + 1], fx), y - (float)k);' \
  'e[VR_PREINT_SIZE + 1], fx), 0.0f);' \
  "the table read without interpolating the back density"
mutant preint-shading-point march_composite.cl "[preint]" \
  'const float3 p = o + (0.5f * (t_a + t_b)) * d;' \
  'const float3 p = o + t_b * d;' \
  "a segment shaded at its back end instead of its midpoint"
mutant preint-entry-segment march_composite.cl "[preint]" \
  'segment_partial(lut, P, rho_a, rho, fabs(t - t_prev) / P->dt)' \
  'segment_partial(lut, P, rho_a, rho, 1.0f)' \
  "the segment from the ray's entry to its first sample taken as a whole step"
mutant preint-leap-entry march_composite.cl "[preint]" \
  'if (leapt) { /* an empty cube right after one: no sample (see above) */' \
  'if (1) { /* an empty cube right after one: no sample (see above) */' \
  "every empty cube leapt without the sample whose segment enters it"
mutant preint-leap-chain march_composite.cl "[preint]" \
  '      else
        leapt = 0;' \
  '      else
        leapt = leapt;' \
  "an occupied cell does not end a run of empty cubes (the next one's entering segment skipped)"
mutant preint-end-cell march_composite.cl "[preint]" \
  'return leap_codes[a.x + g.x * (a.y + g.y * a.z)] < 128;' \
  'return 1;' \
  "a ray's end segment skipped where it shares a macrocell with its sample, empty or not"

# Participating media (march_media.cl, common.cl, macrocell.cl)
mutant media-step-weight march_media.cl "[media]" \
  'const float3 weight = select(-em1 / sigma_t, (float3)(P->dt), sigma_t <= 0.0f);' \
  'const float3 weight = select(-em1 / sigma_t, (float3)(0.0f), sigma_t <= 0.0f);' \
  "a step without extinction emits nothing (its length dropped)"
mutant media-transmittance march_media.cl "[media]" \
  '*step_T = 1.0f + em1;' \
  '*step_T = 1.0f + 0.5f * em1;' \
  "a step lets through half of what it should stop"
mutant media-phase march_media.cl "[media]" \
  'const float phase = hg_phase_4pi(P->phase_g, dot(L, d));' \
  'const float phase = hg_phase_4pi(P->phase_g, -dot(L, d));' \
  "the scattering angle taken from the other side (forward scattering as backward)"
mutant media-hg-exponent march_media.cl "[media]" \
  'return (1.0f - g * g) / (denom * sqrt(denom));' \
  'return (1.0f - g * g) / denom;' \
  "the phase function's denominator to the power 1 instead of 3/2"
mutant media-light-channel march_media.cl "[media]" \
  'return exp(-P->media_extinction.xyz * (P->shadow_dt * shadow_density_sum(density, P, p, samples)));' \
  'return (float3)(exp(-P->media_extinction.x * (P->shadow_dt * shadow_density_sum(density, P, p, samples))));' \
  "shadow rays attenuate every channel with the red extinction"
mutant media-alpha march_media.cl "[media]" \
  'r.A = 1.0f - (T.x + T.y + T.z) / 3.0f;' \
  'r.A = 1.0f - fmin(fmin(T.x, T.y), T.z);' \
  "the opacity from the smallest transmittance instead of the mean"
mutant media-emission-range march_media.cl "[media]" \
  'const float t = clamp((value - P->emission_lo) * P->emission_inv_width, 0.0f, 1.0f);' \
  'const float t = clamp(value * P->emission_inv_width, 0.0f, 1.0f);' \
  "the emission range's low end ignored"
mutant media-tint march_media.cl "[media]" \
  'const float3 sigma_s = rho * P->media_scatter.xyz * tint;' \
  'const float3 sigma_s = rho * P->media_scatter.xyz;' \
  "the colour grid does not tint the scattering"
mutant media-light-volume macrocell.cl "[media]" \
  'transmittance[voxel] = P->shadow_dt * shadow_density_sum(density, P, p, &unused);' \
  'transmittance[voxel] = shadow_density_sum(density, P, p, &unused);' \
  "the light volume's optical depth without the shadow step"
mutant light-dir-shadow common.cl "[media]" \
  'const float3 L = P->light_direction.xyz;' \
  'const float3 L = -P->light_direction.xyz;' \
  "directional shadow rays march away from the light"
mutant media-backward march_media.cl "[media]" \
  'C = added + step_T * C;' \
  'C = added + C;' \
  "back-to-front media compositing without the step's attenuation"

# Preprocessing (gradient.cl, macrocell.cl)
mutant macrocell-apron macrocell.cl "empty-space skipping leaves the image unchanged to the bit" \
  'const int x0 = max(cx * B - 1, 0), y0 = max(cy * B - 1, 0), z0 = max(cz * B - 1, 0);' \
  'const int x0 = max(cx * B + 1, 0), y0 = max(cy * B - 1, 0), z0 = max(cz * B - 1, 0);' \
  "macrocell min/max misses its first two x planes"
mutant light-volume-build macrocell.cl "[aniso],[shadow]" \
  'const float3 p = P->light_grid.origin.xyz + (float3)((float)i, (float)j, (float)k) * P->light_grid.spacing.xyz;' \
  'const float3 p = P->light_grid.origin.xyz + (float3)((float)i, (float)k, (float)j) * P->light_grid.spacing.xyz;' \
  "light volume built with y and z swapped"
mutant norm-max gradient.cl "[gradient]" \
  'for (uint idx = begin; idx < end; ++idx) m = fmax(m, length(gradient_density[idx].xyz));' \
  'for (uint idx = begin + 1; idx < end; ++idx) m = fmax(m, length(gradient_density[idx].xyz));' \
  "max gradient norm skips the first voxel of every chunk"
# Brick storage (common.cl, bricks.cl): each against the dense path, which must match to the bit.
mutant brick-apron bricks.cl "[bricks]" \
  'const int k = clamp(bz * VR_BRICK_SIZE + lz - VR_BRICK_APRON_LO, 0, n.z - 1);' \
  'const int k = clamp(bz * VR_BRICK_SIZE + min(lz, VR_BRICK_SLOT - 2) - VR_BRICK_APRON_LO, 0, n.z - 1);' \
  "the atlas's upper z apron repeats the plane below it"
mutant brick-constant common.cl "[bricks]" \
  'return index + (size_t)P->brick_layout.x + (size_t)(entry & ~VR_BRICK_CONSTANT) * VR_BRICK_WORDS;' \
  'return index + (size_t)P->brick_layout.x;' \
  "every constant brick reads the table's first constant"
mutant brick-otf-stencil common.cl "[bricks]" \
  'vol_stencil_center(i, n.x), vol_stencil_center(j, n.y),' \
  'i, vol_stencil_center(j, n.y),' \
  "brick gradients on the fly do not clamp the x stencil at the faces"
mutant brick-page common.cl "[bricks]" \
  'return bricks->page[entry >> shift] + (size_t)(entry & ((1u << shift) - 1u)) * VR_BRICK_SLOT_FLOATS;' \
  'return bricks->page[0] + (size_t)(entry & ((1u << shift) - 1u)) * VR_BRICK_SLOT_FLOATS;' \
  "a paged atlas reads every slot from its first page"

# Host code that derives data for the device path only (render/params.cpp, render/lut.cpp and the
# TF model's evaluate(), which only the device's table bakes; the reference derives its rays,
# light, clip box, grids and TF values itself), render_image's parameter table, the device
# volume's plan and the pre-integration table (the reference integrates segments itself). --full only: each needs a rebuild of BUILD_DIR.
host_ids=() host_files=() host_tags=() host_froms=() host_tos=() host_whats=()
host_mutant() { host_ids+=("$1"); host_files+=("$2"); host_tags+=("$3"); host_froms+=("$4"); host_tos+=("$5"); host_whats+=("$6"); }
host_mutant camera-right host/render/params.cpp "[aniso]" \
  'b.right = glm::normalize(glm::cross(b.forward, c.up));' \
  'b.right = glm::normalize(glm::cross(c.up, b.forward));' \
  "camera basis mirrored: right = up x forward"
host_mutant camera-fov host/render/params.cpp "[aniso]" \
  'd.tan_half_fov = std::tan(0.5f * glm::radians(c.fov_degrees));' \
  'd.tan_half_fov = std::tan(0.55f * glm::radians(c.fov_degrees));' \
  "field of view 10 % too wide in the camera descriptor"
host_mutant clip-min host/render/params.cpp "[aniso],[clip]" \
  'lo[c.axis] = std::max(lo[c.axis], c.min);' \
  '(void)c.min;' \
  "clip interval: the minimum ignored"
host_mutant light-offset host/render/params.cpp "[aniso]" \
  'return s.light_position ? *s.light_position : c.position + s.light_offset;' \
  'return s.light_position ? *s.light_position : c.position - s.light_offset;' \
  "light position: the camera offset subtracted"
host_mutant shadow-cutoff-channel host/render/params.cpp "[shadow]" \
  's.classifier == Classifier::media ? std::min({extinction.x, extinction.y, extinction.z}) : s.kappa;' \
  's.classifier == Classifier::media ? std::max({extinction.x, extinction.y, extinction.z}) : s.kappa;' \
  "media's shadow rays stop when the most attenuated channel passes the cutoff"
host_mutant light-grid-spacing host/render/params.cpp "[aniso]" \
  'g.spacing.s[a] = ln[a] > 1 ? (bmax[a] - bmin[a]) / float(ln[a] - 1) : 0.0f;' \
  'g.spacing.s[a] = ln[a] > 1 ? (bmax[a] - bmin[a]) / float(ln[a]) : 0.0f;' \
  "light grid spacing one cell short of the box"
host_mutant lut-entries host/render/lut.cpp "[stage]" \
  'static_cast<double>(i) / static_cast<double>(size - 1)' \
  'static_cast<double>(i) / static_cast<double>(size)' \
  "TF table: entry i baked at i/size instead of i/(size-1)"
host_mutant opacity-correction host/render/lut.cpp "[tf]" \
  'e.w = corrected_opacity(e.w, s.dt, s.opacity_unit_distance);' \
  'e.w = corrected_opacity(e.w, s.opacity_unit_distance, s.opacity_unit_distance);' \
  "TF table: opacity correction for the step dropped"
host_mutant report-table host/render/lut.cpp "[stage]" \
  'table[size_t(i)].x = float(std::exp(-double(i) / double(s.lut_size - 1) * double(s.dt)));' \
  'table[size_t(i)].x = float(std::exp(-double(i) / double(s.lut_size) * double(s.dt)));' \
  "report extinction table over [0, 1 - 1/size]"
host_mutant tf-evaluate host/scene/transfer_function.cpp "[stage]" \
  'const glm::vec3 rgb = colors.empty() ? glm::vec3(0.0f) : interpolate(colors, x, &ColorPoint::rgb);' \
  'const glm::vec3 rgb = colors.empty() ? glm::vec3(0.0f) : interpolate(colors, std::sqrt(x), &ColorPoint::rgb);' \
  "TF model's colour evaluated at sqrt(density) (only the device table bakes it)"

host_mutant arg-name host/render/raymarch_program.cpp "[args]" \
  '{"macro_leap_codes", In::every_build, [](A a) { return a.macro_leap_codes; }},' \
  '{"leap_codes", In::every_build, [](A a) { return a.macro_leap_codes; }},' \
  "render_image's host table names a parameter the kernel does not have"
host_mutant plan-brick-fetch host/render/volume_plan.cpp "[plan]" \
  'p.fetch = DensityFetch::buffer;' \
  '(void)0;' \
  "bricks chosen on a GPU keep the dense layout's image fetch"
host_mutant plan-auto-gradients host/render/volume_plan.cpp "[plan]" \
  'p.gradients = GradientStorage::stored;' \
  'p.gradients = GradientStorage::on_the_fly;' \
  "automatic gradients with bricks never stored"
host_mutant preint-diagonal host/render/lut.cpp "[preint]" \
  'const float a = corrected_opacity(tf.w, s.dt, s.opacity_unit_distance);' \
  'const float a = tf.w;' \
  "pre-integration table: constant segments without the opacity correction"
host_mutant preint-substeps host/render/lut.cpp "[preint]" \
  'step_alpha[size_t(d) * cells + size_t(c)] = float(-std::expm1(-tau[size_t(c)] * double(s.dt) / (2.0 * d)));' \
  'step_alpha[size_t(d) * cells + size_t(c)] = float(-std::expm1(-tau[size_t(c)] * double(s.dt) / double(d)));' \
  "pre-integration table: sub-steps twice their length"

# The three canaries of test.sh's release pass: sampling (common.cl), a stage of the ray march
# (march_projection.cl) and preprocessing (macrocell.cl).
canaries=(lerp-weights mip-first macrocell-apron)

if [[ $mode == list ]]; then
  for i in "${!ids[@]}"; do printf '%-28s %-12s %-22s %s\n' "${ids[$i]}" "${files[$i]}" "${tags[$i]}" "${whats[$i]}"; done
  for i in "${!host_ids[@]}"; do
    printf '%-28s %-12s %-22s %s\n' "${host_ids[$i]}" "${host_files[$i]##*/}" "${host_tags[$i]}" "${host_whats[$i]} (--full)"
  done
  exit 0
fi

tests=$build/vr_tests
[[ -x "$tests" ]] || { echo "mutants.sh: no vr_tests in $build (build it first)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/vr_mutants.XXXXXX")
trap 'rm -rf "$work"' EXIT
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$build/pocl-cache}
# Every program is built from the mutated text, never taken from volrender's binary cache.
export VOLRENDER_CACHE_DIR=off

# plant DIR FILE FROM TO: the literal replacement, which must match exactly once and change the text.
plant() {
  local file=$1/$2
  [[ -f "$file" ]] || { echo "no file $2"; return 1; }
  cp "$file" "$work/before"
  FROM=$3 TO=$4 perl -0pi -e 'BEGIN { $f = $ENV{FROM}; $t = $ENV{TO} } $n = () = /\Q$f\E/g;
    die "matches $n times (want 1)\n" unless $n == 1; s/\Q$f\E/$t/' "$file" || return 1
  if cmp -s "$file" "$work/before"; then echo "the replacement leaves the text unchanged"; return 1; fi
}

# run_tests LOG TAGS [ENV...]: 0 when every selected test passes.
run_tests() {
  local log=$1 spec=$2
  shift 2
  env "$@" timeout 900 "$tests" "$spec" >"$log" 2>&1
}

selected=()
for i in "${!ids[@]}"; do
  id=${ids[$i]}
  [[ $mode == canaries && " ${canaries[*]} " != *" $id "* ]] && continue
  [[ -n "$only" && "$only" != *",$id,"* ]] && continue
  selected+=("$i")
done

# The tests must pass on the real kernels first, or a "kill" means nothing.
all_tags=$(for i in "${selected[@]}"; do echo "${tags[$i]}"; done | tr ',' '\n' | sort -u | paste -sd, -)
start=$SECONDS
if ((${#selected[@]})) && ! run_tests "$work/baseline.log" "$all_tags"; then
  tail -n 30 "$work/baseline.log" >&2
  echo "mutants.sh: the selected tests ($all_tags) fail without any mutant" >&2
  exit 1
fi
((${#selected[@]})) && echo "mutants: baseline $all_tags passes ($((SECONDS - start))s)"

killed=0 total=0 stale=0
survivors=() equivalents=()
for i in "${selected[@]}"; do
  id=${ids[$i]}
  rm -rf "$work/kernels"
  cp -r "$root/kernels" "$work/kernels"
  if ! why=$(plant "$work/kernels" "${files[$i]}" "${froms[$i]}" "${tos[$i]}" 2>&1); then
    echo "mutants: STALE    $id: ${files[$i]}: $why" >&2
    stale=$((stale + 1))
    continue
  fi
  total=$((total + 1))
  t0=$SECONDS
  log=$work/$id.log
  if run_tests "$log" "${tags[$i]}" VOLRENDER_KERNEL_DIR="$work/kernels"; then
    if [[ -n "${equivalent[$id]:-}" ]]; then
      equivalents+=("$id")
      printf 'mutants: equiv.   %-28s %3ds  %s (%s)\n' "$id" $((SECONDS - t0)) "${whats[$i]}" "${equivalent[$id]}"
    else
      survivors+=("$id")
      printf 'mutants: SURVIVED %-28s %3ds  %s  [%s]\n' "$id" $((SECONDS - t0)) "${whats[$i]}" "${tags[$i]}"
    fi
  elif grep -q "OpenCL kernel build failed" "$log"; then
    # A mutant that does not compile proves nothing about the tests: the table is wrong.
    echo "mutants: STALE    $id: the mutated kernels do not build" >&2
    grep -m 3 "error:" "$log" >&2 || true
    stale=$((stale + 1))
    total=$((total - 1))
  else
    killed=$((killed + 1))
    failed=$(grep -c "FAILED:" "$log" || true)
    printf 'mutants: killed   %-28s %3ds  %s (%s failures in %s)\n' "$id" $((SECONDS - t0)) "${whats[$i]}" "$failed" "${tags[$i]}"
  fi
done
echo "mutants: killed $killed/$total kernel mutants in $((SECONDS - start))s"

# --- Host mutants (--full): planted in place in the source tree, one at a time, BUILD_DIR rebuilt
# --- (volrender + vr_tests) and the tests run, then the file is restored with `git checkout` (also
# --- on exit or interrupt; each file must have no uncommitted changes, so that restore loses
# --- nothing). A scratch copy would cost a whole extra build on a 2-core machine.
host_killed=0 host_total=0
if [[ $mode == full ]]; then
  hstart=$SECONDS
  for f in $(printf '%s\n' "${host_files[@]}" | sort -u); do
    git -C "$root" diff --quiet HEAD -- "$f" || { echo "mutants.sh: $f has uncommitted changes: commit them first (--full restores it with git checkout)" >&2; exit 2; }
  done
  planted=""
  restore() { [[ -n "$planted" ]] && git -C "$root" checkout -q -- "$planted"; planted=""; }
  trap 'restore; rm -rf "$work"' EXIT
  trap 'exit 130' INT TERM
  rebuild() { cmake --build "$build" -j"$(nproc)" --target volrender vr_tests >"$1" 2>&1; }
  for i in "${!host_ids[@]}"; do
    id=${host_ids[$i]}
    [[ -n "$only" && "$only" != *",$id,"* ]] && continue
    planted=${host_files[$i]}
    if ! why=$(plant "$root" "${host_files[$i]}" "${host_froms[$i]}" "${host_tos[$i]}" 2>&1); then
      restore
      echo "mutants: STALE    $id: ${host_files[$i]}: $why (does the function still live there?)" >&2
      stale=$((stale + 1))
      continue
    fi
    t0=$SECONDS
    log=$work/$id.log
    if ! rebuild "$log"; then
      echo "mutants: STALE    $id: the mutated host code does not build" >&2
      grep -m 3 "error" "$log" >&2 || true
      stale=$((stale + 1))
    else
      host_total=$((host_total + 1))
      if run_tests "$log" "${host_tags[$i]}"; then
        survivors+=("$id")
        printf 'mutants: SURVIVED %-28s %3ds  %s  [%s]\n' "$id" $((SECONDS - t0)) "${host_whats[$i]}" "${host_tags[$i]}"
      else
        host_killed=$((host_killed + 1))
        printf 'mutants: killed   %-28s %3ds  %s (%s failures in %s)\n' "$id" $((SECONDS - t0)) "${host_whats[$i]}" \
          "$(grep -c "FAILED:" "$log" || true)" "${host_tags[$i]}"
      fi
    fi
    restore
  done
  # Leave BUILD_DIR built from the real sources again.
  rebuild "$work/restore-build.log" || { tail -n 20 "$work/restore-build.log" >&2; echo "mutants.sh: rebuilding $build failed" >&2; exit 1; }
  echo "mutants: killed $host_killed/$host_total host mutants in $((SECONDS - hstart))s"
  echo "mutants: killed $((killed + host_killed))/$((total + host_total)) in all"
fi
((${#equivalents[@]})) && echo "mutants: equivalent (argued in the table): ${equivalents[*]}"
((${#survivors[@]})) && echo "mutants: survivors: ${survivors[*]}"
rc=0
((${#survivors[@]} == 0)) || rc=1
((stale == 0)) || { echo "mutants.sh: $stale stale mutants (the table no longer matches the code)" >&2; rc=1; }
exit $rc
