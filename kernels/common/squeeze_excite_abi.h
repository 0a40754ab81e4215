/* The host <-> shader ABI of the squeeze-excite family: kernels/vulkan/squeeze_excite_gates.comp,
 * kernels/vulkan/squeeze_excite_apply.comp and host/src/vulkan/vk_squeeze_excite.cpp (see abi.h). Both
 * kernels use the same bindings, push block and constant ids. */
#ifndef AQUAVIS_SQUEEZE_EXCITE_ABI_H
#define AQUAVIS_SQUEEZE_EXCITE_ABI_H
#include "abi.h"

#define AQV_SE_BINDING_INPUT 0    /* float [n][c][y][x] */
#define AQV_SE_BINDING_FC1 1      /* float [hidden][c] */
#define AQV_SE_BINDING_FC1_BIAS 2 /* float [hidden] */
#define AQV_SE_BINDING_FC2 3      /* float [c][hidden] */
#define AQV_SE_BINDING_FC2_BIAS 4 /* float [c] */
#define AQV_SE_BINDING_GATES 5    /* float [n][c]: the op's own buffer, written by _gates, read by _apply */
#define AQV_SE_BINDING_OUTPUT 6   /* float [n][c][y][x] */

#define AQV_SE_SPEC_LOCAL_SIZE 0 /* _gates: a power of two */
#define AQV_SE_SPEC_LANES 1      /* _gates: invocations per channel sum, a power of two dividing LOCAL_SIZE */
#define AQV_SE_SPEC_GATE 2       /* _gates: AQV_ACT_* of the gate */
#define AQV_SE_SPEC_AFTER 3      /* _apply: AQV_ACT_* of the gated values */
#define AQV_SE_SPEC_COUNT 4

/* plane: h x w; elements: count x channels x plane. */
#define AQV_SE_PUSH(F) \
  F(uint, count)       \
  F(uint, channels)    \
  F(uint, hidden)      \
  F(uint, plane)       \
  F(uint, elements)

#endif
