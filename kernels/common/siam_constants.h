/* Constants of the Siamese tracker's kernels (features and cross-correlation), shared by C++, GLSL and
 * OpenCL C (only #defines). See reference/siam_features.hpp and reference/xcorr.hpp. */
#ifndef AQUAVIS_SIAM_CONSTANTS_H
#define AQUAVIS_SIAM_CONSTANTS_H

/* A feature cell is AQV_SIAM_CELL x AQV_SIAM_CELL crop samples. */
#define AQV_SIAM_CELL 8
/* Unsigned gradient orientation bins over [0, 180) degrees, 20 degrees each (HOG's choice). */
#define AQV_SIAM_ORIENTATIONS 9
/* Channels per cell: the orientation bins, then grey, then the red-green and yellow-blue opponents. */
#define AQV_SIAM_CHANNELS 12
#define AQV_SIAM_GREY_CHANNEL 9
#define AQV_SIAM_RG_CHANNEL 10
#define AQV_SIAM_YB_CHANNEL 11
/* Crop sample positions and spacings are fixed point with this many fraction bits (1/256 px). */
#define AQV_SIAM_FRAC_BITS 8
/* The orientation bin boundaries k * 20 degrees (k = 1..8) as round(4096 cos), round(4096 sin). */
#define AQV_SIAM_TRIG_ONE 4096
#define AQV_SIAM_BIN_COS 3849, 3138, 2048, 711, -711, -2048, -3138, -3849
#define AQV_SIAM_BIN_SIN 1401, 2633, 3547, 4034, 4034, 3547, 2633, 1401
/* Added to a cell's gradient sum before it divides the bins: 4 grey levels per sample, so that a flat
 * cell gives small orientation features rather than amplified noise. */
#define AQV_SIAM_GRADIENT_EPS 256.0f
/* Largest template and search maps (cells) and channels the correlation kernels accept. */
#define AQV_XCORR_MAX_TEMPLATE 32
#define AQV_XCORR_MAX_CHANNELS 1024

#endif
