// Squeeze-excite, second dispatch: out = after(in x gate[n][c]) (reference::squeeze_excite), one
// invocation per element, reading the gates the first dispatch (squeeze_excite_gates.comp) wrote; the
// stream's barrier between the two dispatches makes them visible.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "squeeze_excite_abi.h"
#include "nn_constants.h"
#include "nn_activate.h"

layout(local_size_x_id = AQV_SE_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_SE_SPEC_AFTER) const int AFTER = AQV_ACT_NONE;  // AQV_ACT_*

layout(push_constant) uniform Push { AQV_SE_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_SE_BINDING_INPUT) readonly buffer Input { float src[]; };
layout(std430, binding = AQV_SE_BINDING_GATES) readonly buffer Gates { float gates[]; };
layout(std430, binding = AQV_SE_BINDING_OUTPUT) writeonly buffer Output { float dst[]; };

void main() {
  const uint i = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  if (i >= pc.elements) return;
  dst[i] = aqv_activate(AFTER, src[i] * gates[i / pc.plane]);  // i / plane = n x channels + c
}
