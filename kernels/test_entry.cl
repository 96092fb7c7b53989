/* Test-only kernels: a layout probe that reports sizeof/offsetof of the shared structs as the
 * device compiler sees them (tests/test_layout.cpp compares them with the host's). */

/* A member's offset as the distance between two addresses in one object. The classic
 * &((type*)0)->member is arithmetic on a null pointer (undefined), and rusticl 22.3 gave every
 * offset one less that way (seen in tests/test_layout.cpp; its renders agree with the host). */
#define VR_PROBE_OFFSET(type, member) ((int)((__private char*)&probe_##type.member - (__private char*)&probe_##type))

__kernel void layout_probe(__global int* out) {
  if (get_global_id(0) != 0) return;
  VolumeDesc probe_VolumeDesc;
  CameraDesc probe_CameraDesc;
  RenderParams probe_RenderParams;
  out[0] = (int)sizeof(VolumeDesc);
  out[1] = VR_PROBE_OFFSET(VolumeDesc, origin);
  out[2] = VR_PROBE_OFFSET(VolumeDesc, box_max);
  out[3] = VR_PROBE_OFFSET(VolumeDesc, max_gradient_norm);
  out[4] = (int)sizeof(CameraDesc);
  out[5] = VR_PROBE_OFFSET(CameraDesc, tan_half_fov);
  out[6] = VR_PROBE_OFFSET(CameraDesc, height);
  out[7] = (int)sizeof(RenderParams);
  out[8] = VR_PROBE_OFFSET(RenderParams, camera);
  out[9] = VR_PROBE_OFFSET(RenderParams, light_position);
  out[10] = VR_PROBE_OFFSET(RenderParams, light_color);
  out[11] = VR_PROBE_OFFSET(RenderParams, dt);
  out[12] = VR_PROBE_OFFSET(RenderParams, shading_flags);
  out[13] = VR_PROBE_OFFSET(RenderParams, early_termination);
  out[14] = VR_PROBE_OFFSET(RenderParams, clip_max);
  out[15] = VR_PROBE_OFFSET(RenderParams, frame_index);
  out[16] = VR_PROBE_OFFSET(RenderParams, macro_dims);
  out[17] = VR_PROBE_OFFSET(RenderParams, light_grid);
}
