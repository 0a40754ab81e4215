#!/usr/bin/env python3
"""Chooses the stereo matcher's defaults on the tuning split of shared/data/stereo, and only then scores
the validation split (issue 17; docs/benchmarks.md, "Stereo: tuning and validation").

    bench/stereo-tuning.py build/aquavis ../shared/data/stereo [--backend cpu] [--rounds 2]
                           [--fixed KEY=VALUE ...] [--markdown FILE]

Coordinate descent over the candidate values below: each round tries every value of every key with the
others held at the best so far, and keeps a change only when it lowers the objective, the mean bad-2.0 of
the tuning scenes (missing disparities count as errors, so density is part of it). The validation split
is run once at the end, with the chosen values, and never enters a choice.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

# Candidate values per key (the current default first). Ordered so that a tie keeps the earlier value.
# The first search started from OpenCV-like checks (P1 10, P2 120, no P2 gradient, uniqueness 10,
# left-right 1, outside cost 31, speckle 100 / 2) and ended on two edges of these lists (P1 20, outside
# cost 16), which were then widened.
CANDIDATES = {
    "stereo.p1": ["24", "6", "8", "10", "12", "16", "20", "28", "32"],
    "stereo.p2": ["150", "60", "80", "100", "120", "200", "300"],
    "stereo.p2_gradient": ["32", "0", "8", "16", "64"],
    "stereo.uniqueness": ["0", "2", "5", "10", "15"],
    "stereo.lr_max_diff": ["-1", "0", "1", "2", "3"],
    "stereo.outside_cost": ["16", "0", "4", "8", "12", "24", "31", "40", "62"],
    "stereo.speckle_size": ["0", "50", "100", "200", "400"],
    "stereo.speckle_range": ["2", "1", "3", "4"],
}


def scenes(data):
    """The 27 scored scenes: Middlebury 2001 (8), the v2 evaluation pair, 2006 (14), 2005 (2), 2014 (1)."""
    dirs = []
    for collection in ["middlebury-2001", "middlebury-v2eval", "middlebury-2006-third", "middlebury-2005-full",
                       "middlebury-2014-quarter"]:
        root = os.path.join(data, collection)
        dirs += sorted(os.path.join(root, d) for d in os.listdir(root) if os.path.isdir(os.path.join(root, d)))
    return dirs


def run(exe, dirs, split, settings, backend, anchors=False):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    cmd = [exe, "eval", "stereo", *dirs, "--split", split, "--backend", backend, "-q", "--runs", "1", "--json", out]
    cmd += [a for k, v in settings.items() for a in ("--set", f"{k}={v}")]
    if anchors:
        cmd.append("--anchors")
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode == 2:  # settings the matcher refuses together (p1 > p2): not a candidate
        os.unlink(out)
        return None
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{r.stdout}")
    with open(out) as f:
        result = json.load(f)
    os.unlink(out)
    return result


def objective(result):
    return result["means"][split_name(result)]["aquavis"]["bad2_anchor"]


def split_name(result):
    return next(iter(result["means"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("data")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--fixed", action="append", default=[], help="KEY=VALUE held through the search")
    ap.add_argument("--markdown", help="write the search log and the final scores as markdown")
    args = ap.parse_args()
    dirs = scenes(args.data)
    best = {k: v[0] for k, v in CANDIDATES.items()}
    for kv in args.fixed:
        k, v = kv.split("=", 1)
        best[k] = v
    log = []
    best_score = objective(run(args.exe, dirs, "tuning", best, args.backend))
    log.append(f"start: tuning mean bad-2.0 {best_score:.3f} %")
    print(log[-1], flush=True)
    for rnd in range(args.rounds):
        changed = False
        for key, values in CANDIDATES.items():
            if any(kv.startswith(key + "=") for kv in args.fixed):
                continue
            for v in values:
                if v == best[key]:
                    continue
                trial = dict(best, **{key: v})
                result = run(args.exe, dirs, "tuning", trial, args.backend)
                if result is None:
                    continue
                score = objective(result)
                print(f"  round {rnd + 1} {key}={v}: {score:.3f} %", flush=True)
                if score < best_score - 1e-9:
                    best_score, best = score, trial
                    changed = True
                    log.append(f"round {rnd + 1}: {key}={v} -> {score:.3f} %")
                    print(log[-1], flush=True)
        if not changed:
            break
    chosen = " ".join(f"--set {k}={v}" for k, v in best.items())
    log.append(f"chosen on tuning: {chosen}")
    print(log[-1], flush=True)
    final = {s: run(args.exe, dirs, s, best, args.backend, anchors=True) for s in ["tuning", "validation"]}
    lines = ["| split | method | mean bad-2.0 | density |", "|---|---|---|---|"]
    for s, r in final.items():
        for m, v in r["means"][s].items():
            lines.append(f"| {s} | {m} | {v['bad2_anchor']:.2f} % | {v['density']:.1f} % |")
    print("\n".join(lines))
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write("\n".join(["```"] + log + ["```", ""] + lines) + "\n")


if __name__ == "__main__":
    main()
