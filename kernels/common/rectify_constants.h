/* Constants of the rectification kernels (bilinear remap in fixed point, bilinear debayering), shared by
 * C++, GLSL and OpenCL C (only #defines). The remap numbers are OpenCV's (imgproc's INTER_BITS and
 * INTER_REMAP_COEF_BITS), so that maps from cv::initUndistortRectifyMap(..., CV_16SC2, ...) mean here what
 * they mean to cv::remap. */
#ifndef AQUAVIS_RECTIFY_CONSTANTS_H
#define AQUAVIS_RECTIFY_CONSTANTS_H

/* A map's fractional part: 5 bits of x and 5 of y, stored as (fy << 5) | fx (OpenCV's CV_16UC1 map2). */
#define AQV_REMAP_INTER_BITS 5
#define AQV_REMAP_TAB_SIZE 32    /* 1 << AQV_REMAP_INTER_BITS */
#define AQV_REMAP_FRAC_LIMIT 1024 /* fractional indices are below this */
/* Weights in 15-bit fixed point: the four of a pixel sum to 1 << 15; the result is
 * (sum of weight * sample + (1 << 14)) >> 15. */
#define AQV_REMAP_COEF_BITS 15
/* weight = tx * ty * AQV_REMAP_WEIGHT_SCALE with tx, ty in [0, 32]: (1 << 15) / (32 * 32). */
#define AQV_REMAP_WEIGHT_SCALE 32

/* Bayer layouts as 8-bit tables: the colour (0 = B, 1 = G, 2 = R, OpenCV's BGR channel order) of the pixel
 * class (x & 1, y & 1) sits at bits 2 * ((y & 1) * 2 + (x & 1)). Named as OpenCV names them
 * (COLOR_Bayer??2BGR): by the colours of pixels (1, 1) and (2, 1). BG: R at (0, 0), B at (1, 1). */
#define AQV_BAYER_TABLE_BG 22  /* (0,0) R, (1,0) G, (0,1) G, (1,1) B */
#define AQV_BAYER_TABLE_GB 73  /* (0,0) G, (1,0) R, (0,1) B, (1,1) G */
#define AQV_BAYER_TABLE_RG 148 /* (0,0) B, (1,0) G, (0,1) G, (1,1) R */
#define AQV_BAYER_TABLE_GR 97  /* (0,0) G, (1,0) B, (0,1) R, (1,1) G */

#endif
