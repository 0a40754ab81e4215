#!/usr/bin/env python3
"""Chooses the detector's defaults on the tuning split of shared/data/detection, and only then scores the
validation split (issue 16; docs/benchmarks.md, "Detection: tuning and validation").

    bench/detection-tuning.py build/aquavis ../shared/data/detection [--backend cpu] [--rounds 2]
                              [--fixed KEY=VALUE ...] [--markdown FILE]

Coordinate descent from the current defaults over the candidate values below: each round tries every
value of every key with the others held at the best so far, and keeps a change only when it raises the
objective. The objective is CDnet's overall score on the tuning split: the mean over categories of the
mean F over each category's sequences (so one category with many clips does not outvote the others).
The validation split is run twice at the end, with the old defaults and the chosen ones, and never
enters a choice.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

# Candidate values per key (the current default among them). Ordered so that a tie keeps the earlier,
# simpler value.
CANDIDATES = {
    "detect.background.background_ratio": ["0.6", "0.4", "0.5", "0.7", "0.8", "0.9"],
    "detect.background.min_sigma": ["5", "3", "4", "6", "8", "10", "12"],
    "detect.background.match_sigmas": ["2.5", "2", "3", "3.5"],
    "detect.background.history": ["200", "30", "50", "100", "500"],
    "detect.background.initial_sigma": ["15", "10", "20", "30"],
    "detect.background.initial_weight": ["0.05", "0.02", "0.1", "0.2"],
    "detect.background.components": ["4", "3", "5"],
    "detect.regions.morphology": ["ed", "", "de", "edde", "deed", "eedd", "ddee", "dede", "eded"],
}
OPTIONAL_KEYS = {  # keys that only exist once their feature has landed; tried when `config --dump` lists them
    "detect.background.shadows": ["false", "true"],
    "detect.background.shadow_tau": ["0.5", "0.4", "0.6", "0.7"],
    "detect.regions.mask_min_area": ["false", "true"],
    "detect.regions.min_area": ["20", "5", "10", "40", "80"],
}


def sequences(data):
    dirs = [os.path.join(data, "highway_dev")]
    more = os.path.join(data, "more")
    dirs += sorted(os.path.join(more, d) for d in os.listdir(more) if os.path.isdir(os.path.join(more, d)))
    return dirs


def run(exe, dirs, split, settings, backend, anchors=False):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    cmd = [exe, "eval", "detect", *dirs, "--split", split, "--backend", backend, "-q", "--json", out]
    cmd += [a for k, v in settings.items() for a in ("--set", f"{k}={v}")]
    if anchors:
        cmd.append("--anchors")
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode == 2:  # settings the model refuses together (say min_sigma > initial_sigma): not a candidate
        os.unlink(out)
        return None
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}")
    with open(out) as f:
        report = json.load(f)
    os.unlink(out)
    return report


def category_mean_f(report, method):
    cats = [m["methods"][method]["f"] for m in report["means"] if m["over"].startswith("category ")]
    return sum(cats) / len(cats)


def mean_f(report, method):
    return next(m["methods"][method]["f"] for m in report["means"] if m["over"] == "all")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("data")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--fixed", action="append", default=[], help="KEY=VALUE held fixed (not searched)")
    ap.add_argument("--start", action="append", default=[], help="KEY=VALUE to start the search from (else the defaults)")
    ap.add_argument("--markdown")
    args = ap.parse_args()

    dump = subprocess.run([args.exe, "config", "--dump"], stdout=subprocess.PIPE, text=True, check=True).stdout
    candidates = dict(CANDIDATES)
    for key, values in OPTIONAL_KEYS.items():
        if key.split(".")[-1] + ":" in dump:
            candidates[key] = values
    fixed = dict(kv.split("=", 1) for kv in args.fixed)
    for k in fixed:
        candidates.pop(k, None)
    dirs = sequences(args.data)
    method = "aquavis gmm"
    best = {k: v[0] for k, v in candidates.items()}
    best.update(fixed)
    defaults = dict(best)
    best.update(dict(kv.split("=", 1) for kv in args.start))
    cache = {}

    def score(settings):
        key = tuple(sorted(settings.items()))
        if key not in cache:
            report = run(args.exe, dirs, "tuning", settings, args.backend)
            cache[key] = category_mean_f(report, method) if report else -1.0
            print(f"  {cache[key]:.4f}  {' '.join(f'{k.split(chr(46))[-1]}={v}' for k, v in settings.items())}", flush=True)
        return cache[key]

    best_score = score(best)
    for rnd in range(args.rounds):
        changed = False
        for key, values in candidates.items():
            for v in values:
                trial = dict(best, **{key: v})
                s = score(trial)
                if s > best_score + 1e-4:
                    best, best_score, changed = trial, s, True
        print(f"round {rnd + 1}: {best_score:.4f} with {best}", flush=True)
        if not changed:
            break

    rows = []
    for name, settings in (("old defaults", defaults), ("chosen on tuning", best)):
        t = run(args.exe, dirs, "tuning", settings, args.backend)
        v = run(args.exe, dirs, "validation", settings, args.backend)
        rows.append((name, category_mean_f(t, method), mean_f(t, method), category_mean_f(v, method), mean_f(v, method)))
    lines = ["| settings | tuning: category mean F | tuning: sequence mean F | validation: category mean F | validation: sequence mean F |",
             "|---|---|---|---|---|"]
    lines += [f"| {n} | {a:.3f} | {b:.3f} | {c:.3f} | {d:.3f} |" for n, a, b, c, d in rows]
    changed = {k: v for k, v in best.items() if defaults.get(k) != v}
    lines += ["", "Chosen (changed from the defaults): " + (", ".join(f"`{k}={v}`" for k, v in changed.items()) or "nothing"),
              f"Configurations scored on the tuning split: {len(cache)}"]
    print("\n".join(lines))
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
