// The Siamese tracker's hand-made feature maps (reference::siam::crop_features), the integer pipeline of
// the reference step for step. One workgroup per tile of TILE_CELLS x TILE_CELLS cells of one crop:
//  1. the tile's (TILE_SAMPLES + 2)^2 crop samples (with the one-sample border the gradients need) are
//     sampled from the u8 frame -- fixed-point bilinear, the fill colour for neighbours outside the frame,
//     rounded half up -- and kept in shared memory, one word each: grey, and for colour frames R - G and
//     R + G - 2B (offset to unsigned) in the bits above;
//  2. each invocation takes one row of 8 samples of one cell: central-difference gradients, L1 magnitude,
//     orientation bin by the integer cos/sin sign test, and its row's integer sums;
//  3. one invocation per cell adds the 8 row sums (integers: exact in any order) and writes the 12
//     channels with the reference's float divisions (within 2.5 ulp in Vulkan; the integer sums are exact).
// `>>` on int is an arithmetic shift in GLSL, as the reference's floor of negative positions needs.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "siam_constants.h"
#include "siam_features_abi.h"

const uint TILE_CELLS = uint(AQV_SIAM_FEATURES_TILE_CELLS);
const uint TILE_SAMPLES = TILE_CELLS * uint(AQV_SIAM_CELL);
const uint STAGE_SIDE = TILE_SAMPLES + 2u;
const uint LOCAL = TILE_CELLS * TILE_CELLS * uint(AQV_SIAM_CELL);  // one invocation per cell row
layout(local_size_x = AQV_SIAM_FEATURES_LOCAL_SIZE) in;  // = LOCAL
layout(constant_id = AQV_SIAM_FEATURES_SPEC_CHANNELS) const uint C = 1;  // frame channels: 1 grey, 3 B,G,R

layout(push_constant) uniform Push { AQV_SIAM_FEATURES_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_SIAM_FEATURES_BINDING_FRAME) readonly buffer Frame { uint frame_words[]; };
layout(std430, binding = AQV_SIAM_FEATURES_BINDING_CROPS) readonly buffer Crops { int crop_words[]; };  // [crop][x0, y0, step_x, step_y]
layout(std430, binding = AQV_SIAM_FEATURES_BINDING_MAPS) writeonly buffer Maps { float maps[]; };     // [crop][channel][y][x]

const int BIN_COS[8] = int[8](AQV_SIAM_BIN_COS);
const int BIN_SIN[8] = int[8](AQV_SIAM_BIN_SIN);
const uint SUMS = uint(AQV_SIAM_CHANNELS);  // per row: the 9 bins, grey, R - G, R + G - 2B

shared uint samples[STAGE_SIDE * STAGE_SIDE];
shared int row_sums[LOCAL * SUMS];

int frame_byte(uint i) { return int((frame_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu); }

int pixel(int x, int y, uint c) {
  if (x < 0 || y < 0 || x >= int(pc.width) || y >= int(pc.height)) return int(c == 0u ? pc.fill_b : c == 1u ? pc.fill_g : pc.fill_r);
  return frame_byte((uint(y) * pc.width + uint(x)) * C + c);
}

// Sample (i, j) of the crop whose window starts at crop_words[w]: grey | (R - G + 255) << 8 | (R + G - 2B + 510) << 17.
uint crop_sample(uint w, int i, int j) {
  const int one = 1 << AQV_SIAM_FRAC_BITS;
  const int py = crop_words[w + 1u] + i * crop_words[w + 3u];
  const int px = crop_words[w] + j * crop_words[w + 2u];
  const int y = py >> AQV_SIAM_FRAC_BITS, fy = py & (one - 1);
  const int x = px >> AQV_SIAM_FRAC_BITS, fx = px & (one - 1);
  int v[3];
  for (uint c = 0u; c < C; ++c) {
    const int top = pixel(x, y, c) * (one - fx) + pixel(x + 1, y, c) * fx;
    const int bottom = pixel(x, y + 1, c) * (one - fx) + pixel(x + 1, y + 1, c) * fx;
    v[c] = (top * (one - fy) + bottom * fy + (1 << 15)) >> 16;
  }
  if (C == 1u) return uint(v[0]);
  const int grey = (29 * v[0] + 150 * v[1] + 77 * v[2] + 128) >> 8;
  return uint(grey) | (uint(v[2] - v[1] + 255) << 8) | (uint(v[2] + v[1] - 2 * v[0] + 510) << 17);
}

int grey_at(uint sy, uint sx) { return int(samples[sy * STAGE_SIDE + sx] & 0xffu); }

void main() {
  const uint g = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  if (g >= pc.groups) return;  // the whole workgroup
  const uint crop = g / pc.tiles_per_crop, tile = g - crop * pc.tiles_per_crop;
  const uint tile_cy = tile / pc.tiles_x, tile_cx = tile - tile_cy * pc.tiles_x;
  const uint lid = gl_LocalInvocationID.x;
  const uint w = 4u * crop;
  // Stage entry (sy, sx) is crop sample (i, j) = (tile origin + sy - 1, tile origin + sx - 1).
  const int i0 = int(tile_cy * TILE_SAMPLES) - 1, j0 = int(tile_cx * TILE_SAMPLES) - 1;
  for (uint e = lid; e < STAGE_SIDE * STAGE_SIDE; e += LOCAL) {
    const uint sy = e / STAGE_SIDE, sx = e - sy * STAGE_SIDE;
    samples[e] = crop_sample(w, i0 + int(sy), j0 + int(sx));
  }
  barrier();

  // This invocation's row: cell (cx, cy) of the tile, row r of the cell.
  const uint cell = lid / uint(AQV_SIAM_CELL), r = lid - cell * uint(AQV_SIAM_CELL);
  const uint cy = cell / TILE_CELLS, cx = cell - cy * TILE_CELLS;
  const uint sy = cy * uint(AQV_SIAM_CELL) + r + 1u;
  int bins[AQV_SIAM_ORIENTATIONS];
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) bins[b] = 0;
  int grey = 0, red_green = 0, yellow_blue = 0;
  for (uint k = 0u; k < uint(AQV_SIAM_CELL); ++k) {
    const uint sx = cx * uint(AQV_SIAM_CELL) + k + 1u;
    int dx = grey_at(sy, sx + 1u) - grey_at(sy, sx - 1u);
    int dy = grey_at(sy + 1u, sx) - grey_at(sy - 1u, sx);
    const int magnitude = abs(dx) + abs(dy);
    if (dy < 0 || (dy == 0 && dx < 0)) {
      dx = -dx;
      dy = -dy;
    }
    int bin = 0;
    for (int b = 0; b < 8; ++b) bin += BIN_COS[b] * dy - BIN_SIN[b] * dx > 0 ? 1 : 0;
    // Constant indices keep the bins in registers.
    for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) bins[b] += bin == b ? magnitude : 0;
    const uint s = samples[sy * STAGE_SIDE + sx];
    grey += int(s & 0xffu);
    if (C == 3u) {
      red_green += int((s >> 8) & 0x1ffu) - 255;
      yellow_blue += int(s >> 17) - 510;
    }
  }
  const uint at = lid * SUMS;
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) row_sums[at + uint(b)] = bins[b];
  row_sums[at + uint(AQV_SIAM_GREY_CHANNEL)] = grey;
  row_sums[at + uint(AQV_SIAM_RG_CHANNEL)] = red_green;
  row_sums[at + uint(AQV_SIAM_YB_CHANNEL)] = yellow_blue;
  barrier();

  if (lid >= TILE_CELLS * TILE_CELLS) return;
  const uint out_cy = tile_cy * TILE_CELLS + lid / TILE_CELLS, out_cx = tile_cx * TILE_CELLS + lid % TILE_CELLS;
  if (out_cy >= pc.cells || out_cx >= pc.cells) return;
  int sums[AQV_SIAM_CHANNELS];
  for (uint ch = 0u; ch < SUMS; ++ch) {
    int total = 0;
    for (uint row = 0u; row < uint(AQV_SIAM_CELL); ++row) total += row_sums[(lid * uint(AQV_SIAM_CELL) + row) * SUMS + ch];
    sums[ch] = total;
  }
  int gradient = 0;
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) gradient += sums[b];
  const float norm = float(gradient) + AQV_SIAM_GRADIENT_EPS;
  const float cell_levels = float(AQV_SIAM_CELL * AQV_SIAM_CELL) * 255.0;
  const uint plane = pc.cells * pc.cells;
  const uint base = crop * SUMS * plane + out_cy * pc.cells + out_cx;
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) maps[base + uint(b) * plane] = float(sums[b]) / norm;
  maps[base + uint(AQV_SIAM_GREY_CHANNEL) * plane] = float(sums[AQV_SIAM_GREY_CHANNEL]) / cell_levels;
  maps[base + uint(AQV_SIAM_RG_CHANNEL) * plane] = float(sums[AQV_SIAM_RG_CHANNEL]) / cell_levels;
  maps[base + uint(AQV_SIAM_YB_CHANNEL) * plane] = float(sums[AQV_SIAM_YB_CHANNEL]) / (2.0 * cell_levels);
}
