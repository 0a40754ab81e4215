/* Constants of the Fast Compressive Tracker kernels, shared by C++, GLSL and OpenCL C (only #defines). */
#ifndef AQUAVIS_FCT_CONSTANTS_H
#define AQUAVIS_FCT_CONSTANTS_H

#define AQV_FCT_MAX_RECTS 4
#define AQV_FCT_MAX_FEATURES 256

/* One feature as the kernels read it: int32 words. Word 0 is the number of rectangles (2..4); rectangle r
 * is words 1 + 5r .. 5 + 5r: x, y, w, h (relative to the sample's top-left corner) and its weight (+1/-1). */
#define AQV_FCT_FEATURE_WORDS 24

/* One feature's classifier terms as the kernels read them: float words mu_pos, k_pos, mu_neg, k_neg, with
 * k = 1 / (2 sigma^2). H(v) = offset + sum_i (k_neg (v - mu_neg)^2 - k_pos (v - mu_pos)^2), in i order. */
#define AQV_FCT_TERM_WORDS 4

/* The score of a candidate whose box leaves the image: below every real score. */
#define AQV_FCT_INVALID_SCORE (-3.0e38f)

#endif
