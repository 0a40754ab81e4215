#!/usr/bin/env python3
"""Writes a tiny SiamRPN-style backbone with known weights as ONNX, for the backbone test.

One 8x8 convolution of stride 8 (one output cell per 8x8 crop cell, like the hand-made features), then a
ReLU: input `crop` 1 x C x S x S (B,G,R floats 0..255), output `features` 1 x 4 x S/8 x S/8.
Weight w[o][c][i][j] = s_o ((o + 1) (c + 2) (i * 8 + j) % 7 - 2) / 1000 with s_o = -1 for o = 3, else 1,
bias [0.1, -0.2, 0.3, 30] (so that every output stays above the ReLU on ordinary crops); the C++ test
computes the same convolution directly.
usage: make_tiny_backbone.py OUT.onnx CHANNELS
"""
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def main():
    out, channels = sys.argv[1], int(sys.argv[2])
    w = np.zeros((4, channels, 8, 8), dtype=np.float32)
    for o in range(4):
        for c in range(channels):
            for i in range(8):
                for j in range(8):
                    sign = -1.0 if o == 3 else 1.0
                    w[o, c, i, j] = sign * ((((o + 1) * (c + 2) * (i * 8 + j)) % 7) - 2) / 1000.0
    b = np.array([0.1, -0.2, 0.3, 30.0], dtype=np.float32)
    conv = helper.make_node("Conv", ["crop", "w", "b"], ["conv"], kernel_shape=[8, 8], strides=[8, 8])
    relu = helper.make_node("Relu", ["conv"], ["features"])
    graph = helper.make_graph(
        [conv, relu], "tiny_siam_backbone",
        [helper.make_tensor_value_info("crop", TensorProto.FLOAT, [1, channels, "S", "S"])],
        [helper.make_tensor_value_info("features", TensorProto.FLOAT, [1, 4, "s", "s"])],
        [numpy_helper.from_array(w, "w"), numpy_helper.from_array(b, "b")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, out)


if __name__ == "__main__":
    main()
