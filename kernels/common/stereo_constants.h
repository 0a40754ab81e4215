/* Constants of the stereo matcher (semi-global matching), shared by C++, GLSL and OpenCL C (only
 * #defines). The reference is reference/stereo_sgm.cpp; the numerics contract is docs/numerics.md. */
#ifndef AQUAVIS_STEREO_CONSTANTS_H
#define AQUAVIS_STEREO_CONSTANTS_H

/* The census window: 9 columns x 7 rows around the pixel, the centre left out: 62 bits, kept in two
 * 32-bit words (bit i of the raster order of the 62 neighbours is bit i % 32 of word i / 32), so that
 * GLSL and OpenCL C need no 64-bit integers. A neighbour darker than the centre sets its bit. */
#define AQV_CENSUS_HALF_WIDTH 4
#define AQV_CENSUS_HALF_HEIGHT 3
#define AQV_CENSUS_BITS 62

/* Disparities searched per pixel: 1 to this many (the cost volume's third axis). */
#define AQV_STEREO_MAX_DISPARITIES 256

/* Largest penalty for a jump of more than one disparity: eight path costs of at most
 * AQV_CENSUS_BITS + P2 each must fit a 16-bit sum (8 * (62 + 8000) < 65536). */
#define AQV_STEREO_MAX_P2 8000

/* A pixel without a disparity, in the matcher's output (disparity x 16, 16-bit signed): OpenCV's
 * (minDisparity - 1) * 16 for its default minimum 0. Every valid value is >= 0. */
#define AQV_STEREO_INVALID (-16)

/* Sub-pixel disparities are in 1/16 px. */
#define AQV_STEREO_SUBPIXEL_SCALE 16

#endif
