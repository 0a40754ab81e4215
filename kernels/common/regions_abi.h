/* The host <-> shader ABI of the mask-regions family: kernels/vulkan/regions_morphology.comp,
 * kernels/vulkan/regions_label.comp and host/src/vulkan/vk_regions.cpp (see abi.h). */
#ifndef AQUAVIS_REGIONS_ABI_H
#define AQUAVIS_REGIONS_ABI_H
#include "abi.h"

#define AQV_REGIONS_BINDING_SOURCE 0  /* u8 pass source; the mask for the labelling */
#define AQV_REGIONS_BINDING_TARGET 1  /* u8 pass target; the mask for regions_label's filter step */
#define AQV_REGIONS_BINDING_ROI 2     /* u8 region of interest, 255 inside */
#define AQV_REGIONS_BINDING_LABELS 3  /* parent of each pixel, [y*w + x] */
#define AQV_REGIONS_BINDING_STATS 4   /* statistics of each root */
#define AQV_REGIONS_BINDING_RESULTS 5 /* counters, then records (region_constants.h) */

#define AQV_REGIONS_SPEC_LOCAL_SIZE 0
#define AQV_REGIONS_SPEC_SEGMENT 1 /* regions_label: pixels of a row per invocation of init, merge, stats */
#define AQV_REGIONS_SPEC_STEP 2    /* regions_label: AQV_REGIONS_STEP_* */
#define AQV_REGIONS_SPEC_PASS 3    /* regions_morphology: AQV_REGIONS_PASS_* */
#define AQV_REGIONS_SPEC_ROI 4     /* regions_morphology: 1 reads mask & roi */
#define AQV_REGIONS_SPEC_COUNT 5

#define AQV_REGIONS_PASS_ROI_ONLY 0
#define AQV_REGIONS_PASS_ERODE 1
#define AQV_REGIONS_PASS_DILATE 2

#define AQV_REGIONS_STEP_INIT 0
#define AQV_REGIONS_STEP_MERGE 1
#define AQV_REGIONS_STEP_STATS 2
#define AQV_REGIONS_STEP_COMPACT 3
#define AQV_REGIONS_STEP_FILTER 4 /* RegionParams::mask_min_area */

#define AQV_REGIONS_PUSH(F) \
  F(uint, width)            \
  F(uint, height)           \
  F(uint, pixels)           \
  F(uint, items)            \
  F(uint, segments_per_row) \
  F(uint, capacity)         \
  F(uint, min_area)

#endif
