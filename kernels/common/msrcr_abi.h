/* The host <-> shader ABI of the MSRCR family: kernels/vulkan/msrcr_{load,box,combine,bounds,output}.comp
 * and host/src/vulkan/vk_msrcr.cpp (see abi.h). MSRCR is the largest family: its 16 bindings are the
 * shape of the Vulkan device's one shared descriptor-set layout (host/src/vulkan/vk_abi.hpp). */
#ifndef AQUAVIS_MSRCR_ABI_H
#define AQUAVIS_MSRCR_ABI_H
#include "abi.h"
#include "msrcr_constants.h"

/* Storage buffers, except TABLES_UNIFORM (a uniform buffer) and the *_TEXELS / *_SCALARS bindings
 * (uniform texel buffers). */
#define AQV_MSRCR_BINDING_INPUT 0             /* u8 input image, as uint words */
#define AQV_MSRCR_BINDING_OUTPUT 1            /* u8 output image, as uint words */
#define AQV_MSRCR_BINDING_TABLES 2            /* the tables (AQV_MSRCR_TABLE_*) and box pass constants */
#define AQV_MSRCR_BINDING_INTENSITY 3         /* I = pixel + 1, [c][y][x] floats */
#define AQV_MSRCR_BINDING_PLANES_A 4          /* blur ping-pong planes, [c][s][y][x] */
#define AQV_MSRCR_BINDING_PLANES_B 5          /* blur ping-pong planes; holds the blurred planes at the end */
#define AQV_MSRCR_BINDING_RETINEX 6           /* v, [c][y][x] */
#define AQV_MSRCR_BINDING_HISTOGRAM 7         /* [c][AQV_MSRCR_HIST_BINS] uint */
#define AQV_MSRCR_BINDING_BOUNDS 8            /* [c][lo, hi] uint */
#define AQV_MSRCR_BINDING_TABLES_UNIFORM 9    /* the tables buffer again, as a uniform buffer */
#define AQV_MSRCR_BINDING_INTENSITY_TEXELS 10 /* RGBA32F views of intensity, planes A and B */
#define AQV_MSRCR_BINDING_A_TEXELS 11
#define AQV_MSRCR_BINDING_B_TEXELS 12
#define AQV_MSRCR_BINDING_INTENSITY_SCALARS 13 /* R32F view of intensity */
#define AQV_MSRCR_BINDING_RETINEX_SCALARS 14   /* R32F view of retinex */
#define AQV_MSRCR_BINDING_BOUNDS_SCALARS 15    /* R32UI view of bounds */
#define AQV_MSRCR_BINDING_COUNT 16

#define AQV_MSRCR_SPEC_LOCAL_SIZE 0
#define AQV_MSRCR_SPEC_CHANNELS 1     /* output channels C */
#define AQV_MSRCR_SPEC_SCALES 2       /* S */
#define AQV_MSRCR_SPEC_PASSES 3       /* box passes per axis */
#define AQV_MSRCR_SPEC_IN_CHANNELS 4  /* input channels */
#define AQV_MSRCR_SPEC_MODE 5         /* AQV_MSRCR_OUTPUT_* (msrcr_constants.h) */
#define AQV_MSRCR_SPEC_SOURCE 6       /* box: AQV_MSRCR_PLANES_* read */
#define AQV_MSRCR_SPEC_TARGET 7       /* box: AQV_MSRCR_PLANES_A or _B written */
#define AQV_MSRCR_SPEC_LONG 8         /* box: 1 when a radius exceeds line length - 2 (repeated reflection) */
#define AQV_MSRCR_SPEC_TABLES_UBO 9   /* combine: 1 reads the tables through the uniform buffer */
#define AQV_MSRCR_SPEC_TRANSPOSE 10   /* box: 1 stores the pass's result transposed ([y][x] -> [x][y]) */
#define AQV_MSRCR_SPEC_TEXEL_READS 11 /* box, combine, output: 1 read the planes through uniform texel buffers */
#define AQV_MSRCR_SPEC_COUNT 12

/* The box passes' SOURCE / TARGET planes. */
#define AQV_MSRCR_PLANES_INTENSITY 0
#define AQV_MSRCR_PLANES_A 1
#define AQV_MSRCR_PLANES_B 2

/* The tables buffer: box pass constants (16 bytes each: radius, end weight, inverse weight, reserved)
 * [axis][scale][pass], then the value tables, one float array packed into vec4s, at these float offsets. */
#define AQV_MSRCR_TABLE_BOX_PASSES (2 * AQV_MSRCR_MAX_SCALES * AQV_MSRCR_MAX_BOX_PASSES)
#define AQV_MSRCR_TABLE_INV_CELL 0
#define AQV_MSRCR_TABLE_LN_CELL AQV_LOG_TABLE_SIZE
#define AQV_MSRCR_TABLE_LN_PIXEL (2 * AQV_LOG_TABLE_SIZE)
#define AQV_MSRCR_TABLE_LN_ALPHA_PIXEL (AQV_MSRCR_TABLE_LN_PIXEL + AQV_LN_PIXEL_TABLE_SIZE)
#define AQV_MSRCR_TABLE_LN_SUM (AQV_MSRCR_TABLE_LN_ALPHA_PIXEL + AQV_LN_PIXEL_TABLE_SIZE)
#define AQV_MSRCR_TABLE_FLOATS (AQV_MSRCR_TABLE_LN_SUM + AQV_LN_SUM_TABLE_SIZE)
#define AQV_MSRCR_TABLE_VEC4S ((AQV_MSRCR_TABLE_FLOATS + 3) / 4)

/* One block for all five kernels. width, height: the image's; items: work items of the dispatch (per z
 * slice); out_bytes: of the output image; plane_size: floats per work plane, padded_width x
 * padded_height (both rounded up to multiples of 4); box passes: line_length samples per line,
 * line_stride4 vec4s between a line's samples, pass_index k of the axis (0 columns, 1 rows). */
#define AQV_MSRCR_PUSH(F) \
  F(uint, width)          \
  F(uint, height)         \
  F(uint, pixels)         \
  F(uint, items)          \
  F(uint, rank_lo)        \
  F(uint, rank_hi)        \
  F(uint, out_bytes)      \
  F(uint, plane_size)     \
  F(uint, padded_width)   \
  F(uint, padded_height)  \
  F(uint, line_length)    \
  F(uint, line_stride4)   \
  F(uint, pass_index)     \
  F(uint, axis)           \
  F(float, inv_scales)    \
  F(float, gain)          \
  F(float, offset)

#endif
