/* Constants of the MSRCR kernels, shared by C++ (reference and host), GLSL and OpenCL C.
 * Only #defines: this file must stay valid in all three languages. */
#ifndef AQUAVIS_MSRCR_CONSTANTS_H
#define AQUAVIS_MSRCR_CONSTANTS_H

/* Retinex values v = CRF*MSR are provably inside (-32, 32): |MSR| <= ln 256 = 5.55 and
 * CRF = ln(alpha*I_c / sum_k I_k) lies in [ln(alpha/766), ln(alpha)], |CRF| <= 4.83 for alpha = 125.
 * The colour balance histogram covers that range with 2^16 bins of width 1/1024, so that bin = v*1024 +
 * 32768 is exact in float and a bin is ~0.1 of an output grey level on real images. */
#define AQV_MSRCR_HIST_BINS 65536
#define AQV_MSRCR_HIST_SCALE 1024.0f
#define AQV_MSRCR_HIST_OFFSET 32768.0f

/* The logarithm used for the blurred planes: frexp-style split, a 256-entry table of ln(c) and 1/c at
 * the cell centres c, and a degree-4 polynomial of log1p. Only correctly rounded operations (add, sub,
 * mul) are used, so every backend computes the same bits as the reference. */
#define AQV_LOG_TABLE_BITS 8
#define AQV_LOG_TABLE_SIZE 256
#define AQV_LN2 0.693147180559945309f

/* Sizes of the value tables the host uploads once per MSRCR plan. */
#define AQV_LN_PIXEL_TABLE_SIZE 257  /* ln(i) for i = pixel + 1 in 1..256 (index 0 unused) */
#define AQV_LN_SUM_TABLE_SIZE 769    /* ln(s) for s = sum of I_k over 3 channels, 3..768 */

#define AQV_MSRCR_MAX_SCALES 8
#define AQV_MSRCR_MAX_BOX_PASSES 6

/* Output modes. */
#define AQV_MSRCR_OUTPUT_BALANCE 0
#define AQV_MSRCR_OUTPUT_GAIN_OFFSET 1

#endif
