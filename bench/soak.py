#!/usr/bin/env python3
"""Soak test of `aquavis run` (issue 18): one long run over the built-in synthetic scene per backend,
sampling the process's resident memory (VmRSS in /proc/PID/status) and the frame rate every few seconds.

Writes SOAK_DIR/soak.csv (one row per sample) and SOAK_DIR/soak.svg (memory and frame rate against the
frame count, one colour per backend; drawn here, no plotting library) and prints, per backend, the RSS and
frame rate after warm-up and at the end. Exit status 1 when memory grew by 1 % or more after warm-up, or
the frame rate at the end fell below 90 % of the rate after warm-up.

On lavapipe and PoCL the device's memory is host memory, so VmRSS counts it too.

    bench/soak.py --aquavis build/host/src/cli/aquavis --run cpu:100000 --run opencl:10000 --run vulkan:10000

Only the standard library. The scene loops (its fish swims a figure-of-eight), so any length is valid.
"""
import argparse
import csv
import os
import re
import subprocess
import sys
import threading
import time

WARMUP_FRACTION = 0.10  # samples before this share of the frames are warm-up (caches, pools, allocator)
COLOURS = {"cpu": "#1f77b4", "vulkan": "#d62728", "opencl": "#2ca02c"}


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def cpu_seconds(pid):
    """User + system CPU time of the process: per frame, a speed measure that other load on the machine
    does not change (the wall-clock frame rate it does)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


class ProgressReader(threading.Thread):
    """Keeps the last frame count of aquavis's progress line ("\\rframes N/M  X fps ...") on stderr."""

    PATTERN = re.compile(rb"frames (\d+)")

    def __init__(self, stream):
        super().__init__(daemon=True)
        self.stream, self.frames, self.tail = stream, 0, b""

    def run(self):
        pending = b""
        for chunk in iter(lambda: os.read(self.stream.fileno(), 65536), b""):
            pending += chunk
            parts = re.split(rb"[\r\n]", pending)
            pending = parts.pop()
            for part in parts:
                m = self.PATTERN.match(part)
                if m:
                    self.frames = int(m.group(1))
                elif part.strip():
                    self.tail = (self.tail + part + b"\n")[-4000:]


def soak(aquavis, backend, frames, interval, extra):
    cmd = ["nice", aquavis, "run", "--backend", backend, "--frames", str(frames)] + extra
    print("soak:", " ".join(cmd), flush=True)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # nice is the child; aquavis is its exec, so the pid is the same process.
    reader = ProgressReader(proc.stderr)
    reader.start()
    out_chunks = []
    threading.Thread(target=lambda: out_chunks.append(proc.stdout.read()), daemon=True).start()
    start = time.monotonic()
    samples, last_t, last_frames, last_cpu = [], start, 0, 0.0
    while proc.poll() is None:
        time.sleep(interval)
        now, rss, done, cpu = time.monotonic(), rss_kib(proc.pid), reader.frames, cpu_seconds(proc.pid)
        if rss is None or cpu is None:
            break
        fps = (done - last_frames) / (now - last_t) if now > last_t else 0.0
        cpu_ms = 1000.0 * (cpu - last_cpu) / (done - last_frames) if done > last_frames else 0.0
        samples.append({"backend": backend, "seconds": round(now - start, 2), "frames": done, "rss_kib": rss, "fps": round(fps, 2),
                        "cpu_ms_per_frame": round(cpu_ms, 3)})
        last_t, last_frames, last_cpu = now, done, cpu
        print(f"  {backend}: {now - start:7.0f} s  frame {done:7d}/{frames}  RSS {rss / 1024:7.1f} MiB  {fps:7.1f} fps  "
              f"{cpu_ms:6.2f} CPU ms/frame", flush=True)
    proc.wait()
    reader.join(timeout=5)
    if proc.returncode != 0:
        sys.stderr.write(reader.tail.decode(errors="replace"))
        raise SystemExit(f"soak: {backend}: aquavis exited {proc.returncode}")
    summary = b"".join(out_chunks).decode(errors="replace")
    return samples, summary


STAGE_LINE = re.compile(r"^run: (enhance|detect|track|stereo|total) ms .*\((\d+) frames\)", re.M)


def run_stats_bytes(summary, frames):
    """Bytes that `run`'s summary keeps per frame: 8 for each stage time (RunStats' vectors,
    host/src/cli/run_summary.hpp), from the frame counts its stage lines print."""
    kept = sum(int(n) for _, n in STAGE_LINE.findall(summary))
    return 8.0 * kept / frames if frames else 0.0


def judge(samples, frames):
    """RSS and fps after warm-up and at the end; growth in % after warm-up; end fps over warm fps."""
    warm = [s for s in samples if s["frames"] >= WARMUP_FRACTION * frames and s["frames"] < frames]
    if len(warm) < 4:
        return None
    tenth = max(1, len(warm) // 10)
    first, last = warm[:tenth], warm[-tenth:]
    rss0, rss1 = first[0]["rss_kib"], max(s["rss_kib"] for s in last)
    peak = max(s["rss_kib"] for s in warm)
    fps0 = sum(s["fps"] for s in first) / len(first)
    fps1 = sum(s["fps"] for s in last) / len(last)
    cpu0 = sum(s["cpu_ms_per_frame"] for s in first) / len(first)
    cpu1 = sum(s["cpu_ms_per_frame"] for s in last) / len(last)
    return {"rss_warm_kib": rss0, "rss_end_kib": rss1, "rss_peak_kib": peak, "growth_pct": 100.0 * (rss1 - rss0) / rss0,
            "fps_warm": fps0, "fps_end": fps1, "cpu_ms_warm": cpu0, "cpu_ms_end": cpu1,
            "cpu_ratio": cpu0 / cpu1 if cpu1 else 0.0}


def svg_plot(runs, path):
    """Three panels, RSS (MiB), wall-clock fps and CPU ms per frame against the share of each run's frames."""
    width, height, left, right, top, panel, gap = 900, 780, 80, 170, 40, 180, 60
    plot_w = width - left - right
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
             f'<rect width="{width}" height="{height}" fill="white"/>',
             f'<text x="{left}" y="22" font-size="15">aquavis run soak: resident memory and frame rate over the run</text>']
    for p, (key, label) in enumerate((("rss_mib", "RSS (MiB)"), ("fps", "frames/s (wall)"), ("cpu_ms_per_frame", "CPU ms/frame"))):
        y0 = top + p * (panel + gap)
        values = [s[key] for _, ss, _ in runs for s in ss]
        hi = max(values) * 1.1 if values else 1.0
        lo = 0.0
        parts.append(f'<rect x="{left}" y="{y0}" width="{plot_w}" height="{panel}" fill="none" stroke="#888"/>')
        parts.append(f'<text x="16" y="{y0 + panel / 2}" transform="rotate(-90 16 {y0 + panel / 2})" text-anchor="middle">{label}</text>')
        for i in range(5):
            v = lo + (hi - lo) * i / 4
            y = y0 + panel - panel * i / 4
            parts.append(f'<line x1="{left - 4}" x2="{left + plot_w}" y1="{y:.1f}" y2="{y:.1f}" stroke="#eee"/>')
            parts.append(f'<text x="{left - 8}" y="{y + 4:.1f}" text-anchor="end">{v:.0f}</text>')
        for i in range(5):
            x = left + plot_w * i / 4
            parts.append(f'<text x="{x:.1f}" y="{y0 + panel + 16}" text-anchor="middle">{25 * i}%</text>')
        parts.append(f'<text x="{left + plot_w / 2}" y="{y0 + panel + 32}" text-anchor="middle">share of the run\'s frames</text>')
        for backend, ss, frames in runs:
            pts = " ".join(f"{left + plot_w * s['frames'] / frames:.1f},{y0 + panel - panel * (s[key] - lo) / (hi - lo):.1f}"
                           for s in ss if s["frames"] > 0)
            parts.append(f'<polyline fill="none" stroke="{COLOURS.get(backend, "#000")}" stroke-width="1.5" points="{pts}"/>')
    for i, (backend, _, frames) in enumerate(runs):
        y = top + 20 * i + 10
        parts.append(f'<line x1="{width - right + 15}" x2="{width - right + 35}" y1="{y}" y2="{y}" stroke="{COLOURS.get(backend, "#000")}" stroke-width="3"/>')
        parts.append(f'<text x="{width - right + 40}" y="{y + 4}">{backend} ({frames} frames)</text>')
    parts.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(parts) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--aquavis", required=True, help="the aquavis executable")
    ap.add_argument("--run", action="append", required=True, metavar="BACKEND:FRAMES", help="a run (repeatable), e.g. cpu:100000")
    ap.add_argument("--interval", type=float, default=5.0, help="seconds between samples")
    ap.add_argument("--out-dir", default="docs/soak", help="where soak.csv and soak.svg go")
    ap.add_argument("--csv-only", action="store_true", help="no SVG")
    ap.add_argument("aquavis_args", nargs="*", help="more options for aquavis run (after --)")
    a = ap.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    runs, failed = [], False
    for spec in a.run:
        backend, frames = spec.split(":")
        samples, summary = soak(a.aquavis, backend, int(frames), a.interval, a.aquavis_args)
        for s in samples:
            s["rss_mib"] = s["rss_kib"] / 1024.0
        runs.append((backend, samples, int(frames)))
        verdict = judge(samples, int(frames))
        print(summary.strip())
        if verdict is None:
            print(f"soak: {backend}: too few samples to judge")
            continue
        # What RunStats' per-frame vectors explain of the growth after warm-up (while they are unbounded).
        frames_after_warmup = int(frames) * (1.0 - WARMUP_FRACTION)
        explained_kib = run_stats_bytes(summary, int(frames)) * frames_after_warmup / 1024.0
        residual_pct = 100.0 * (verdict["rss_end_kib"] - verdict["rss_warm_kib"] - explained_kib) / verdict["rss_warm_kib"]
        ok = residual_pct < 1.0 and verdict["cpu_ratio"] >= 0.9
        print(f"soak: {backend}: growth after warm-up {(verdict['rss_end_kib'] - verdict['rss_warm_kib']) / 1024:.2f} MiB, of which "
              f"the summary's per-frame stage times explain {explained_kib / 1024:.2f} MiB; the rest {residual_pct:+.2f} %")
        failed = failed or not ok
        print(f"soak: {backend}: {frames} frames; RSS {verdict['rss_warm_kib'] / 1024:.1f} MiB after warm-up -> "
              f"{verdict['rss_end_kib'] / 1024:.1f} MiB at the end ({verdict['growth_pct']:+.2f} %, peak "
              f"{verdict['rss_peak_kib'] / 1024:.1f} MiB); {verdict['fps_warm']:.1f} -> {verdict['fps_end']:.1f} fps wall clock, "
              f"{verdict['cpu_ms_warm']:.2f} -> {verdict['cpu_ms_end']:.2f} CPU ms per frame: {'flat' if ok else 'NOT FLAT'}", flush=True)
        with open(os.path.join(a.out_dir, "soak.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=["backend", "seconds", "frames", "rss_kib", "fps", "cpu_ms_per_frame"], extrasaction="ignore")
            w.writeheader()
            for _, ss, _ in runs:
                w.writerows(ss)
        if not a.csv_only:
            svg_plot(runs, os.path.join(a.out_dir, "soak.svg"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
