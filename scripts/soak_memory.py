#!/usr/bin/env python3
"""Memory soak: `sehdr run` for many frames, resident memory sampled from /proc.

Memory must stay flat in the frame count: per-frame records are streamed to
frames.csv and no histogram or frame is kept once it has been written.  The
run uses 16-bit codes (the largest histograms) on a small array, so that the
per-frame state, not the pixel planes, dominates any growth.

    python3 scripts/soak_memory.py build/sehdr [--frames 20000] [--limit-mb 5]

Prints the resident set size after the first tenth of the frames (the
baseline: every buffer has reached its working size) and at the end; exits 1
when the growth exceeds the limit.  Plain Python 3 (no third-party modules).
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sehdr")
    ap.add_argument("--frames", type=int, default=20000)
    ap.add_argument("--limit-mb", type=float, default=5.0)
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=48)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="sehdr-soak-") as tmp:
        cfg = os.path.join(tmp, "soak.yaml")
        with open(cfg, "w") as f:
            f.write(f"array: {{width: {a.width}, height: {a.height}}}\n"
                    "adc: {bits: 16}\n"
                    "pixel: {v_mid: 1.0}\n"
                    "sequencer: {t_max: 0.01, frame_period: 0.011}\n"
                    "tuner: {policy: paper, delta_t_adj: 800e-6}\n"
                    f"run: {{frames: {a.frames}}}\n"
                    "output: {plots: false, png_every: 0}\n")
        log = open(os.path.join(tmp, "log.txt"), "w+")
        p = subprocess.Popen([a.sehdr, "run", "--config", cfg, "--out", os.path.join(tmp, "out")],
                             stdout=log, stderr=subprocess.STDOUT)
        # sehdr prints a progress line every 2 s, so on a fast machine a window of a tenth of
        # the frames may hold no line at all: each RSS sample gets the frame interpolated in
        # time between the progress lines seen (and the start of the process, frame 0).
        samples = []  # (time s, rss kB)
        seen = [(0.0, 0)]  # (time s, frame reached)
        t0 = time.time()
        while p.poll() is None:
            r = rss_kb(p.pid)
            now = time.time() - t0
            log.flush()
            log.seek(0)
            done = re.findall(r"sehdr: frame (\d+)/", log.read())
            if done and int(done[-1]) > seen[-1][1]:
                seen.append((now, int(done[-1])))
            if r is not None:
                samples.append((now, r))
            time.sleep(0.05)
        wall = time.time() - t0
        log.seek(0)
        done = re.findall(r"sehdr: frame (\d+)/", log.read())
        if done and int(done[-1]) > seen[-1][1]:
            seen.append((wall, int(done[-1])))
        if p.returncode != 0:
            log.seek(0)
            sys.stderr.write(log.read())
            sys.exit(f"soak: sehdr failed with exit code {p.returncode}")
        if seen[-1][1] != a.frames:
            sys.exit(f"soak: the run reported {seen[-1][1]} of {a.frames} frames (progress lines missing?)")

        def frame_at(t):
            for (ta, fa), (tb, fb) in zip(seen, seen[1:]):
                if t <= tb:
                    return fa + (fb - fa) * (t - ta) / (tb - ta) if tb > ta else fb
            return None  # after the last frame: outputs being written, not the steady state

        framed = [(frame_at(t), r) for t, r in samples]
        framed = [(fr, r) for fr, r in framed if fr is not None]
        base = [r for fr, r in framed if a.frames // 10 <= fr <= a.frames // 5]
        end = [r for fr, r in framed if fr >= a.frames * 9 // 10]
        if not base or not end:
            sys.exit(f"soak: too few samples ({len(samples)} in {wall:.1f} s)")
        b, e = max(base), max(end)
        growth_mb = (e - b) / 1024.0
        print(f"soak: {a.frames} frames of {a.width}x{a.height} at 16 bits in {wall:.1f} s wall; "
              f"RSS after {a.frames // 10}-{a.frames // 5} frames {b / 1024:.1f} MB, at the end {e / 1024:.1f} MB, "
              f"growth {growth_mb:+.2f} MB (limit {a.limit_mb} MB); peak {max(r for _, r in samples) / 1024:.1f} MB")
        sys.exit(0 if growth_mb < a.limit_mb else 1)


if __name__ == "__main__":
    main()
