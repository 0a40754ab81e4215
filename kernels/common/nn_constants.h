/* Constants of the network kernels (convolution and squeeze-excite, reference/conv2d.hpp and
 * reference/squeeze_excite.hpp), shared by C++, GLSL and OpenCL C (only #defines). */
#ifndef AQUAVIS_NN_CONSTANTS_H
#define AQUAVIS_NN_CONSTANTS_H

/* Activations, applied to a convolution's sum + bias or to a gated value (reference::Activation). */
#define AQV_ACT_NONE 0
#define AQV_ACT_RELU 1
#define AQV_ACT_RELU6 2        /* min(max(x, 0), 6): ONNX Clip(0, 6) */
#define AQV_ACT_HARD_SWISH 3   /* x * clamp(x / 6 + 1/2, 0, 1): ONNX HardSwish */
#define AQV_ACT_HARD_SIGMOID 4 /* clamp(x / 6 + 1/2, 0, 1): ONNX HardSigmoid with alpha 1/6, beta 1/2 */
#define AQV_ACT_SIGMOID 5      /* 1 / (1 + exp(-x)) */
#define AQV_ACT_EXP 6          /* exp(x): NanoTrack's box distances */
#define AQV_ACT_COUNT 7

/* The slope of the hard activations: the float nearest 1/6, as ONNX exporters write alpha. */
#define AQV_ACT_HARD_SLOPE 0.16666667f

/* Largest convolution kernel side, stride, and channels of either family. */
#define AQV_CONV_MAX_KERNEL 7
#define AQV_CONV_MAX_STRIDE 4
#define AQV_NN_MAX_CHANNELS 1024

#endif
