/* Constants of the mask post-processing kernels (morphology, connected regions, downscaling), shared by
 * C++, GLSL and OpenCL C (only #defines). */
#ifndef AQUAVIS_REGION_CONSTANTS_H
#define AQUAVIS_REGION_CONSTANTS_H

/* At most this many 3x3 morphology passes ('e' / 'd') per mask. */
#define AQV_MORPH_MAX_PASSES 16

/* Largest integer downscaling factor of the reduced-frame (idle) detection mode. */
#define AQV_DOWNSCALE_MAX_FACTOR 8

/* One region record as the device writes it: uint32 words. The root is the raster index y * w + x of
 * the region's first pixel (the smallest index in it), which fixes its canonical label; the coordinate
 * sums are 64-bit integers split into low and high words so that the centroid is exact at any size. */
#define AQV_REGION_ROOT 0
#define AQV_REGION_AREA 1
#define AQV_REGION_X0 2
#define AQV_REGION_Y0 3
#define AQV_REGION_X1 4 /* inclusive */
#define AQV_REGION_Y1 5 /* inclusive */
#define AQV_REGION_SUM_X_LO 6
#define AQV_REGION_SUM_X_HI 7
#define AQV_REGION_SUM_Y_LO 8
#define AQV_REGION_SUM_Y_HI 9
#define AQV_REGION_RECORD_WORDS 10

/* The counters the device writes beside the records: regions with area >= min_area (may exceed the
 * record capacity: the host then re-collects with a larger one), and foreground pixels after morphology. */
#define AQV_REGION_COUNTER_REGIONS 0
#define AQV_REGION_COUNTER_FOREGROUND 1
#define AQV_REGION_COUNTER_WORDS 2

/* Region records one download holds at first; doubled when a frame has more. */
#define AQV_REGION_INITIAL_CAPACITY 256

#endif
