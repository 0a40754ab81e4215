#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets: fuzz/corpus/<target>/<seed>, small generated files.

    fuzz/make_corpus.py [--aquavis build/aquavis]

Only the Python standard library: PNGs are written with zlib, BMP / PGM / PPM / TIFF by hand. With
--aquavis (a built aquavis binary) it adds what only aquavis can make: the configuration dump and
sections of it, and JPEG / WebP / TIFF versions of a PNG (aquavis enhance writes them through OpenCV).
Every file is rewritten from scratch; run it after changing a seed and commit the result. Regression
seeds of findings (named finding-*) are not made here: they are kept as committed.
"""
import argparse
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def write(target, name, data):
    folder = os.path.join(ROOT, target)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogateescape")
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def clear(target):
    """Removes a target's generated seeds, keeping the committed regression seeds (finding-*)."""
    folder = os.path.join(ROOT, target)
    if os.path.isdir(folder):
        for name in os.listdir(folder):
            if not name.startswith("finding-"):
                os.remove(os.path.join(folder, name))


# --- images ---------------------------------------------------------------------------------------

def png_chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def png(width, height, colour_type, bit_depth, rows=None, interlace=0, palette=None):
    """A PNG; rows: the raw scanlines (each with its filter byte), made up when not given."""
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour_type]
    if rows is None:
        row_bytes = (width * channels * bit_depth + 7) // 8
        rows = b"".join(b"\x00" + bytes((x * 37 + y * 11) & 0xFF for x in range(row_bytes)) for y in range(height))
    out = b"\x89PNG\r\n\x1a\n"
    out += png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, interlace))
    if palette is not None:
        out += png_chunk(b"PLTE", palette)
    out += png_chunk(b"IDAT", zlib.compress(rows))
    out += png_chunk(b"IEND", b"")
    return out


def bmp(width, height, bits=24, top_down=False):
    row = ((width * bits + 31) // 32) * 4
    palette = b"".join(bytes((i, i, i, 0)) for i in range(256)) if bits == 8 else b""
    pixels = bytes((i * 7) & 0xFF for i in range(row * height))
    offset = 14 + 40 + len(palette)
    header = b"BM" + struct.pack("<IHHI", offset + len(pixels), 0, 0, offset)
    info = struct.pack("<IiiHHIIiiII", 40, width, -height if top_down else height, 1, bits, 0, len(pixels), 2835, 2835,
                       256 if bits == 8 else 0, 0)
    return header + info + palette + pixels


def tiff(width, height, samples, bits=8):
    """An uncompressed little-endian TIFF, one strip."""
    pixels = bytes((i * 13) & 0xFF for i in range(width * height * samples * bits // 8))
    entries = [(256, 3, 1, width), (257, 3, 1, height), (258, 3, 1, bits), (259, 3, 1, 1),
               (262, 3, 1, 2 if samples >= 3 else 1), (273, 4, 1, 0), (277, 3, 1, samples), (278, 3, 1, height),
               (279, 4, 1, len(pixels))]
    ifd_offset = 8
    data_offset = ifd_offset + 2 + 12 * len(entries) + 4
    ifd = struct.pack("<H", len(entries))
    for tag, kind, count, value in entries:
        if tag == 273:
            value = data_offset
        ifd += struct.pack("<HHII", tag, kind, count, value) if kind == 4 else struct.pack("<HHIHH", tag, kind, count, value, 0)
    return b"II*\x00" + struct.pack("<I", ifd_offset) + ifd + b"\x00\x00\x00\x00" + pixels


def image_seeds(aquavis):
    seeds = {
        "grey-1x1.png": png(1, 1, 0, 8),
        "rgb-1x1.png": png(1, 1, 2, 8),
        "rgb-5x3.png": png(5, 3, 2, 8),
        "rgba-4x3.png": png(4, 3, 6, 8),
        "grey-alpha-3x3.png": png(3, 3, 4, 8),
        "grey16-4x4.png": png(4, 4, 0, 16),
        "rgb16-3x2.png": png(3, 2, 2, 16),
        "rgba16-2x2.png": png(2, 2, 6, 16),
        "grey1bit-9x3.png": png(9, 3, 0, 1),
        "palette-4x4.png": png(4, 4, 3, 8, palette=bytes(range(48))),
        "interlaced-7x7.png": png(7, 7, 2, 8, interlace=1),
        # A header that declares 65535x65535 (over OpenCV's 2^30 pixels) and one that declares 0 x 5.
        "huge-65535x65535.png": png(65535, 65535, 2, 8, rows=b"\x00" * 16),
        "zero-width.png": png(0, 5, 0, 8, rows=b""),
        "bmp24-3x2.bmp": bmp(3, 2),
        "bmp8-5x3.bmp": bmp(5, 3, bits=8),
        "bmp-top-down-2x2.bmp": bmp(2, 2, top_down=True),
        "pgm-3x2.pgm": b"P5\n3 2\n255\n" + bytes(range(6)),
        "pgm16-2x2.pgm": b"P5 2 2 65535\n" + bytes(range(8)),
        "ppm-2x2.ppm": b"P6\n2 2\n255\n" + bytes(range(12)),
        "pgm-ascii.pgm": b"P2\n2 2\n15\n0 5\n10 15\n",
        "pgm-huge-declared.pgm": b"P5\n65535 65535\n255\n\x00\x00",
        "tiff-rgb-3x2.tif": tiff(3, 2, 3),
        "tiff-grey-4x1.tif": tiff(4, 1, 1),
        "tiff-rgba-2x2.tif": tiff(2, 2, 4),
        "empty": b"",
        "not-an-image.txt": b"hello, not an image\n",
    }
    whole = seeds["rgb-5x3.png"]
    seeds["truncated-half.png"] = whole[: len(whole) // 2]
    seeds["truncated-after-header.png"] = whole[:33]
    bad_crc = bytearray(whole)
    bad_crc[29] ^= 0xFF
    seeds["bad-crc.png"] = bytes(bad_crc)
    if aquavis:
        with tempfile.TemporaryDirectory() as tmp:
            src = os.path.join(tmp, "in.png")
            with open(src, "wb") as f:
                f.write(png(6, 4, 2, 8))
            for ext in ("jpg", "webp", "tiff"):
                out = os.path.join(tmp, "out." + ext)
                subprocess.run([aquavis, "enhance", src, "-o", out, "--backend", "cpu", "-q"], check=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                with open(out, "rb") as f:
                    seeds["opencv-6x4." + ext] = f.read()
            seeds["truncated.jpg"] = seeds["opencv-6x4.jpg"][: len(seeds["opencv-6x4.jpg"]) // 2]
    return seeds


# --- text -----------------------------------------------------------------------------------------

CONFIG_SEEDS = {
    "empty.yaml": "",
    "comment-only.yaml": "# nothing set\n",
    "enhance.yaml": "enhance:\n  enabled: true\n  msrcr:\n    sigmas: [5, 24, 48]\n    alpha: 125\n    output: gain\n",
    "detect.yaml": "detect:\n  every: 2\n  downscale: 2\n  target: nearest-center\n  background:\n    method: gbm\n    components: 4\n",
    "track.yaml": "track:\n  tracker: fct\n  kalman:\n    model: ca\n    gate: 6\n  fct:\n    features: 50\n",
    "stereo.yaml": "stereo:\n  num_disparities: 64\n  altimeter_region: [0.25, 0.75, 0.5, 0.25]\n  subpixel: false\n",
    "flow-style.yaml": "{enhance: {msrcr: {sigmas: [3, 9]}}, guidance: {dead_band: 0.2}}\n",
    "unknown-key.yaml": "enhance:\n  msrcr:\n    sigmass: [5]\n",
    "wrong-type.yaml": "detect:\n  every: two\n",
    "out-of-range.yaml": "detect:\n  downscale: 99\n",
    "not-a-map.yaml": "- 1\n- 2\n",
    "bad-syntax.yaml": "enhance: [\n",
    "anchors.yaml": "a: &x {every: 3}\ndetect: *x\n",
    "duplicate-key.yaml": "detect:\n  every: 2\n  every: 3\n",
    "tabs.yaml": "detect:\n\tevery: 2\n",
    "nan.yaml": "guidance:\n  dead_band: .nan\n",
    "list-too-long.yaml": "enhance:\n  msrcr:\n    sigmas: [1, 2, 3, 4, 5, 6, 7, 8, 9]\n",
    "nested-list.yaml": "enhance:\n  msrcr:\n    sigmas: [[1], [2]]\n",
    "null-value.yaml": "track:\n  tracker: ~\n",
    "bool-words.yaml": "enhance:\n  enabled: off\n",
    "quoted.yaml": "track:\n  kalman:\n    model: \"off\"\n  siam:\n    backbone_onnx: \"\"\n",
    "bom.yaml": "\ufeffdetect:\n  every: 1\n",
    "multi-document.yaml": "detect: {every: 1}\n---\ndetect: {every: 2}\n",
}

SET_SEEDS = {
    "kalman.txt": "track.kalman.model=ca\n",
    "sigmas.txt": "enhance.msrcr.sigmas=5,24,48\n",
    "several.txt": "guidance.dead_band=0.2\ndetect.every=3\ntrack.tracker=fct\n",
    "bool.txt": "enhance.enabled=false\n",
    "no-equals.txt": "track.kalman.model\n",
    "empty-key.txt": "=3\n",
    "empty-value.txt": "detect.every=\n",
    "unknown.txt": "no.such.key=1\n",
    "out-of-range.txt": "detect.downscale=0\n",
    "list-empty-items.txt": "enhance.msrcr.sigmas=,,\n",
    "equals-in-value.txt": "track.siam.backbone_onnx=a=b.onnx\n",
    "hex.txt": "detect.every=0x10\n",
    "huge.txt": "detect.every=99999999999999999999\n",
    "nan.txt": "guidance.dead_band=nan\n",
    "region.txt": "stereo.altimeter_region=0.25,0.75,0.5,0.25\n",
}

GROUNDTRUTH_SEEDS = {
    "otb-comma.txt": "1,2,30,40\n3,4,30,40\n5,6,31,41\n",
    "otb-tab.txt": "1\t2\t30\t40\n3\t4\t30\t40\n",
    "otb-space.txt": "1 2 30 40\n3 4 30 40",
    "otb-crlf.txt": "1,2,30,40\r\n3,4,30,40\r\n",
    "otb-nan.txt": "1,2,30,40\nNaN,NaN,NaN,NaN\n3,4,30,40\n",
    "otb-zeros.txt": "1,2,30,40\n0,0,0,0\n",
    "otb-blank-lines.txt": "1,2,30,40\n\n\n3,4,30,40\n\n",
    "vot-polygon.txt": "10,10,50,10,50,40,10,40\n12,11,52,12,51,41,11,40\n",
    "vot-rotated.txt": "30.5,10.2,50.1,30.7,30.2,50.9,10.4,30.1\n",
    "seven-values.txt": "1,2,3,4,5,6,7\n",
    "three-values.txt": "1,2,3\n",
    "not-a-number.txt": "1,2,x,4\n",
    "empty.txt": "",
    "only-newlines.txt": "\n\n\n",
    "huge-values.txt": "1e308,1e308,1e308,1e308\n-1e308,0,1e308,5\n",
    "inf.txt": "inf,0,10,10\n",
    "negative-size.txt": "5,5,-10,20\n",
    "mixed-4-and-8.txt": "1,2,30,40\n10,10,50,10,50,40,10,40\n",
    "hex-float.txt": "0x1p3,2,3,4\n",
    "separators.txt": "1,, 2 ,\t30,40,\n",
}

INIT_BOX_SEEDS = {
    "plain.txt": "10,20,30,40",
    "decimals.txt": "10.5,20.25,30.75,40.125",
    "huge.txt": "0,0,1e9,1e9",
    "negative.txt": "-5,-5,20,20",
    "outside.txt": "1000,1000,10,10",
    "nan.txt": "nan,1,2,3",
    "inf.txt": "inf,1,2,3",
    "zero-size.txt": "1,2,0,4",
    "three.txt": "1,2,3",
    "five.txt": "1,2,3,4,5",
    "empty-part.txt": "1,,2,3",
    "letters.txt": "a,b,c,d",
    "spaces.txt": " 1, 2, 3, 4",
    "hex.txt": "0x10,1,2,3",
    "trailing-comma.txt": "1,2,3,4,",
    "empty.txt": "",
    "overflow.txt": "1e400,1,2,3",
    "denormal.txt": "4.9e-324,1,2,3",
}

BOARD_SEEDS = {
    "nine-by-six": b"\x18" + b"9x6",
    "capital-x": b"\x18" + b"7X5",
    "too-small": b"\x18" + b"1x1",
    "too-large": b"\x18" + b"65x6",
    "no-x": b"\x18" + b"96",
    "negative-square": b"\x00" + b"9x6",
    "zero-square": b"\x10" + b"9x6",
    "letters": b"\x18" + b"axb",
    "overflow": b"\x18" + b"99999999999x6",
    "signs": b"\x18" + b"+9x-6",
}

JSON_NAME_SEEDS = {
    "ascii": "fish01",
    "space-and-quote": 'my "sequence" 1',
    "backslash": "back\\slash\\",
    "controls": "tab\tnew\nline\r\x01\x1f\x7f",
    "latin1-utf8": "na\u00efve caf\u00e9",
    "cjk": "\u6c34\u4e2d\u9b5a",
    "emoji": "\U0001f41f\U0001f30a",
    "empty": "",
    "invalid-byte": b"seq\xff\xfe",
    "overlong-slash": b"\xc0\xaf",
    "surrogate": b"\xed\xa0\x80",
    "truncated-utf8": b"abc\xe6\xb0",
    "nul-inside": b"a\x00b",
    "html": "</script><!--",
    "u2028": "line\u2028sep",
}

RIG_YAML = """%YAML:1.0
---
image_width: 640
image_height: 480
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0.01, -0.02, 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0.01, -0.02, 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.1, 0., 0. ]
"""

RIG_XML = """<?xml version="1.0"?>
<opencv_storage>
<imageSize>640 480</imageSize>
<K1 type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>500. 0. 320. 0. 500. 240. 0. 0. 1.</data></K1>
<D1 type_id="opencv-matrix"><rows>1</rows><cols>4</cols><dt>d</dt><data>0. 0. 0. 0.</data></D1>
<K2 type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>500. 0. 320. 0. 500. 240. 0. 0. 1.</data></K2>
<D2 type_id="opencv-matrix"><rows>1</rows><cols>4</cols><dt>d</dt><data>0. 0. 0. 0.</data></D2>
<R>0. 0.01 0.</R>
<T>-0.1 0. 0.</T>
</opencv_storage>
"""

RIG_JSON = """{
  "image_size": [640, 480],
  "M1": [500, 0, 320, 0, 500, 240, 0, 0, 1], "D1": [0, 0, 0, 0, 0],
  "M2": [500, 0, 320, 0, 500, 240, 0, 0, 1], "D2": [0, 0, 0, 0, 0],
  "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "T": [-0.1, 0, 0]
}
"""


def rig_seeds():
    yml, xml, json = 0, 1, 2  # the first byte picks the extension (fuzz_stereo_rig.cpp)
    seeds = {
        "opencv.yml": (yml, RIG_YAML),
        "rodrigues.xml": (xml, RIG_XML),
        "plain.json": (json, RIG_JSON),
        "no-size.yml": (yml, RIG_YAML.replace("image_width: 640\nimage_height: 480\n", "")),
        "bad-rows.yml": (yml, RIG_YAML.replace("rows: 3\n   cols: 1", "rows: 7\n   cols: 1")),
        "d-three.yml": (yml, RIG_YAML.replace("cols: 5\n   dt: d\n   data: [ 0.01, -0.02, 0., 0., 0. ]",
                                              "cols: 3\n   dt: d\n   data: [ 0.01, -0.02, 0. ]", 1)),
        "missing-t.json": (json, RIG_JSON.replace(', "T": [-0.1, 0, 0]', "")),
        "nan.json": (json, RIG_JSON.replace("-0.1", "NaN")),
        "zero-focal.json": (json, RIG_JSON.replace("[500, 0, 320", "[0, 0, 320")),
        "string-value.yml": (yml, "%YAML:1.0\n---\nM1: hello\n"),
        "empty.yml": (yml, ""),
        "not-yaml.yml": (yml, "\x00\x01\x02"),
        "truncated.xml": (xml, RIG_XML[:200]),
        "huge-size.json": (json, RIG_JSON.replace("[640, 480]", "[2000000000, 2000000000]")),
    }
    return {name: bytes([ext]) + text.encode() for name, (ext, text) in seeds.items()}


def cdnet_seeds():
    # temporalROI.txt, then a NUL and ROI.bmp (fuzz_cdnet_sequence.cpp: frames 1-3 of 8x6).
    return {
        "all-frames": b"1 3",
        "one-frame": b"2 2",
        "newline": b"1 3\n",
        "warm-up": b"3 3",
        "reversed": b"3 1",
        "negative": b"-1 3",
        "past-the-end": b"5 9",
        "one-number": b"1",
        "words": b"first last",
        "huge": b"1 99999999999",
        "roi-8x6": b"1 3\x00" + bmp(8, 6, bits=8),
        "roi-24bit": b"1 3\x00" + bmp(8, 6),
        "roi-wrong-size": b"1 3\x00" + bmp(4, 4, bits=8),
        "roi-not-an-image": b"1 3\x00garbage",
        "roi-empty": b"1 3\x00",
        "roi-png": b"1 3\x00" + png(8, 6, 0, 8),
        "roi-huge-declared": b"1 3\x00" + png(65535, 65535, 0, 8, rows=b"\x00" * 8),
    }


def onnx_seeds():
    """Tiny ONNX models through python3-onnx (Debian's); none when it is missing."""
    try:
        import onnx
        from onnx import TensorProto, helper
    except ImportError:
        print("make_corpus: python3-onnx missing, no onnx_model seeds", file=sys.stderr)
        return {}
    weight = helper.make_tensor("w", TensorProto.FLOAT, [2, 1, 3, 3], [0.1] * 18)
    shape = helper.make_tensor("shape", TensorProto.INT64, [2], [1, -1])
    raw = helper.make_tensor("raw", TensorProto.FLOAT, [2], vals=b"\x00\x00\x80\x3f\x00\x00\x00\x40", raw=True)
    nodes = [
        helper.make_node("Conv", ["x", "w"], ["c"], name="conv", pads=[1, 1, 1, 1], group=1),
        helper.make_node("Relu", ["c"], ["r"], name="relu"),
        helper.make_node("Constant", [], ["k"], value=helper.make_tensor("k", TensorProto.FLOAT, [1], [0.5])),
        helper.make_node("Mul", ["r", "k"], ["m"], name="mul"),
        helper.make_node("Reshape", ["m", "shape"], ["y"], name="reshape"),
        helper.make_node("LeakyRelu", ["y", ""], ["z"], alpha=0.1),
    ]
    graph = helper.make_graph(nodes, "tiny", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 1, 4, 4])],
                              [helper.make_tensor_value_info("z", TensorProto.FLOAT, [1, 32])], [weight, shape, raw])
    model = helper.make_model(graph).SerializeToString()
    external = onnx.TensorProto()
    external.CopyFrom(weight)
    external.data_location = onnx.TensorProto.EXTERNAL
    graph_ext = helper.make_graph(nodes[:1], "ext", [], [], [external])
    int8 = helper.make_tensor("w8", TensorProto.INT8, [2], [1, 2])
    graph_int8 = helper.make_graph(nodes[1:2], "int8", [], [], [int8])
    no_nodes = helper.make_graph([], "empty", [], [], [])
    return {
        "tiny.onnx": model,
        "truncated.onnx": model[: len(model) // 2],
        "external-data.onnx": helper.make_model(graph_ext).SerializeToString(),
        "int8-initializer.onnx": helper.make_model(graph_int8).SerializeToString(),
        "no-nodes.onnx": helper.make_model(no_nodes).SerializeToString(),
        "no-graph.onnx": onnx.ModelProto(ir_version=7).SerializeToString(),
        "empty.onnx": b"",
        "garbage.onnx": b"\x0a\xff\xff\xff\xff\x0f",
    }


def config_dump_seeds(aquavis):
    """The dump of every key, and each top-level section of it on its own (shorter seeds fuzz faster)."""
    dump = subprocess.run([aquavis, "config", "--dump"], check=True, capture_output=True, text=True).stdout
    seeds = {"dump.yaml": dump}
    section, lines = None, []
    for line in dump.splitlines(keepends=True):
        if line and not line[0].isspace() and not line.startswith("#") and line.rstrip().endswith(":"):
            if section:
                seeds["dump-" + section + ".yaml"] = "".join(lines)
            section, lines = line.strip().rstrip(":"), []
        if section:
            lines.append(line)
    if section:
        seeds["dump-" + section + ".yaml"] = "".join(lines)
    return seeds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aquavis", help="a built aquavis binary: adds the config dump and JPEG/WebP/TIFF seeds")
    args = parser.parse_args()
    aquavis = shutil.which(args.aquavis) if args.aquavis else None
    if args.aquavis and not aquavis:
        sys.exit(f"make_corpus: {args.aquavis}: not an executable")
    corpora = {
        "config_yaml": dict(CONFIG_SEEDS, **(config_dump_seeds(aquavis) if aquavis else {})),
        "config_set": SET_SEEDS,
        "groundtruth": GROUNDTRUTH_SEEDS,
        "init_box": INIT_BOX_SEEDS,
        "board_text": BOARD_SEEDS,
        "image_decode": image_seeds(aquavis),
        "cdnet_sequence": cdnet_seeds(),
        "json_names": JSON_NAME_SEEDS,
        "stereo_rig": rig_seeds(),
        "onnx_model": onnx_seeds(),
    }
    for target, seeds in corpora.items():
        clear(target)
        for name, data in seeds.items():
            write(target, name, data)
        print(f"{target}: {len(seeds)} seeds")


if __name__ == "__main__":
    main()
