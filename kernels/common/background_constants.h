/* Constants of the background-model kernels, shared by C++, GLSL and OpenCL C (only #defines). */
#ifndef AQUAVIS_BACKGROUND_CONSTANTS_H
#define AQUAVIS_BACKGROUND_CONSTANTS_H

#define AQV_GMM_MAX_COMPONENTS 5
/* A weight below this becomes 0 (the component is free): weights then never reach denormal floats,
 * which GPUs may flush to zero and CPUs do not, so every backend keeps the same bits. */
#define AQV_GMM_MIN_WEIGHT 1e-6f

/* Likewise a mean below this becomes 0: a mean decaying towards a black pixel would otherwise reach
 * denormals (at alpha = 0.9 within ~40 frames). Means are never negative. */
#define AQV_BG_MIN_MEAN 1e-3f

#define AQV_BG_METHOD_GMM 0
#define AQV_BG_METHOD_GBM 1

#endif
