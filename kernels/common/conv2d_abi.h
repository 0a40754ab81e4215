/* The host <-> shader ABI of the conv2d family: kernels/vulkan/conv2d.comp and
 * host/src/vulkan/vk_conv2d.cpp (see abi.h). */
#ifndef AQUAVIS_CONV2D_ABI_H
#define AQUAVIS_CONV2D_ABI_H
#include "abi.h"

#define AQV_CONV2D_BINDING_INPUT 0    /* float [n][in][y][x] */
#define AQV_CONV2D_BINDING_WEIGHTS 1  /* float [out][in / groups][k][k] */
#define AQV_CONV2D_BINDING_BIAS 2     /* float [out] */
#define AQV_CONV2D_BINDING_RESIDUAL 3 /* float [n][out][y][x]; without a residual another of the call's buffers, unread */
#define AQV_CONV2D_BINDING_OUTPUT 4   /* float [n][out][y][x] */

#define AQV_CONV2D_SPEC_LOCAL_SIZE 0
#define AQV_CONV2D_SPEC_KERNEL 1     /* k, 1..AQV_CONV_MAX_KERNEL */
#define AQV_CONV2D_SPEC_STRIDE 2     /* 1..AQV_CONV_MAX_STRIDE */
#define AQV_CONV2D_SPEC_ACTIVATION 3 /* AQV_ACT_* (nn_constants.h) */
#define AQV_CONV2D_SPEC_RESIDUAL 4   /* 1: add the residual tensor after the activation */
#define AQV_CONV2D_SPEC_PLANES 5     /* output channels per invocation; divides out / groups */
#define AQV_CONV2D_SPEC_VEC4S 6      /* outputs per invocation along x, in vec4s (4 outputs each) */
#define AQV_CONV2D_SPEC_COUNT 7

/* group_in, group_out: channels per group (in / groups, out / groups); pad: zero padding on every side;
 * chunks_x: invocations per output row (out_w / (4 x VEC4S) rounded up); blocks: output-channel
 * blocks per map (out / PLANES); items: invocations in all (count x blocks x out_h x chunks_x). */
#define AQV_CONV2D_PUSH(F) \
  F(uint, in_channels)     \
  F(uint, out_channels)    \
  F(uint, in_h)            \
  F(uint, in_w)            \
  F(uint, out_h)           \
  F(uint, out_w)           \
  F(uint, group_in)        \
  F(uint, group_out)       \
  F(int, pad)              \
  F(uint, chunks_x)        \
  F(uint, blocks)          \
  F(uint, items)

#endif
