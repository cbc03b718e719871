#!/usr/bin/python3
"""Compare the tuner policies with real closed-loop runs: the table of
docs/models/tuner.md ("Which policy: measured").

For every case (a builtin scene or sequence, and the real scenes of
../shared/scenes when present) it runs `sehdr run` once per policy (the
choices of tuner.policy as `sehdr params` lists them, except `fixed`) and once
per fixed T_adj of a scan (tuner.policy=fixed, sequencer.t_adj=...), reads
frames.csv and prints one markdown table.

Figures (J = corr - sat/(W*H), the search policies' objective at the default
tuner.sat_weight = 1; it also serves as the image-quality figure here):
  lock    frames until the first lock: index of the first frame captured with
          the locked T_adj after the first stop ("-" if it never locks)
  T_lock  that T_adj; sat, corr, J at it
  regret  mean over the run of J(best fixed T_adj) - J(policy), frame by frame,
          where the best fixed T_adj is the scan value with the highest mean J
          (negative: the policy beat every fixed value of the scan)
  restarts, react: restarts in the run, and the mean frames from a restart to
          the next lock
  moves   T_adj changes in the last 10 frames (0 = settled; a limit cycle
          would show here)

Run from the repository root after building (no shell: every run is an argv):
    /usr/bin/python3 scripts/tuner_policy_table.py [--jobs 2] [--out FILE.md]
"""
import argparse
import concurrent.futures
import csv
import os
import subprocess
import sys
import tempfile

BIN = os.path.join("build", "sehdr")
SHARED = os.path.join("..", "shared", "scenes")
FIXED_MS = [0.0, 0.8, 1.6, 3.2, 4.8, 6.4, 9.6, 12.8, 19.2, 25.6, 38.4, 51.2, 76.8, 100.0]


def policies():
    out = subprocess.run([BIN, "params"], check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.startswith("| `tuner.policy`"):
            choices = line.split(" | ")[3].replace("\\|", "|")
            return [c.strip() for c in choices.split("|") if c.strip() and c.strip() != "fixed"]
    raise SystemExit("tuner.policy not found in `sehdr params`")


def cases():
    c = [
        ("room, default scenario (room light x0.1 at frame 20)", [], 40),
        ("room, default scenario, Vmid 0.75 V", ["--set", "pixel.v_mid=0.75"], 40),
        ("illumination ramp (60 dB dawn, dips)",
         ["--config", "stimuli/configs/illumination_ramp.yaml"], 60),
        ("lamp switch (x1000 on 10..30)", ["--config", "stimuli/configs/lamp_switch.yaml"], 40),
        ("flicker 100 Hz at 30 fps", ["--config", "stimuli/configs/flicker_100hz.yaml"], 40),
        ("moving spot", ["--config", "stimuli/configs/moving_spot.yaml"], 50),
    ]
    if os.path.isdir(SHARED):
        mem = ["--config", "stimuli/configs/memorial_luminance.yaml"]
        c.append(("memorial (real HDR), Vmid 0.75 V", mem, 30))
        c.append(("memorial (real HDR), Vmid 1.0 V", mem + ["--set", "pixel.v_mid=1.0"], 30))
    return c


def run(args, frames, tmp, tag):
    out = os.path.join(tmp, tag)
    argv = [BIN, "run", "--quiet", "--frames", str(frames), "--set", "output.plots=false",
            "--set", "output.png_every=0", "--out", out] + args
    r = subprocess.run(argv, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(argv), r.returncode, r.stderr))
    with open(os.path.join(out, "frames.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(out, "summary.json")) as f:
        text = f.read()
    return rows, text


def j_of(row, pixels):
    return float(row["corr"]) - int(row["sat_pixels"]) / pixels


def pixels_of(summary_text):
    import json
    s = json.loads(summary_text)
    cfg = s.get("config", {})
    arr = cfg.get("array", {})
    return int(arr.get("width", 320)) * int(arr.get("height", 240))


def figures(rows, pixels, best_fixed_j):
    j = [j_of(r, pixels) for r in rows]
    lock = None
    for i, r in enumerate(rows):
        if r["tuner_event"] in ("stop", "cap_stop"):
            target = float(r["next_t_adj_s"])
            for k in range(i, len(rows)):
                if abs(float(rows[k]["t_adj_s"]) - target) <= 1e-9:
                    lock = k
                    break
            break
    react, restarts = [], 0
    for i, r in enumerate(rows):
        if r["tuner_event"] == "restart":
            restarts += 1
            for k in range(i, len(rows)):
                if rows[k]["tuner_event"] in ("stop", "cap_stop"):
                    react.append(k - i + 1)
                    break
    tail = rows[-10:]
    moves = sum(1 for a, b in zip(tail, tail[1:]) if a["t_adj_s"] != b["t_adj_s"])
    regret = sum(b - a for a, b in zip(j, best_fixed_j)) / len(j)
    return lock, react, restarts, moves, regret, j


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", help="also write the table to this file")
    a = ap.parse_args()
    pols = policies()
    lines = ["| case | policy | lock (frames) | T_lock (ms) | sat | corr | J | regret | "
             "restarts | react (frames) | moves |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp, \
            concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for ci, (name, args, frames) in enumerate(cases()):
            jobs = {}
            for t in FIXED_MS:
                jobs[("fixed", t)] = pool.submit(
                    run, args + ["--set", "tuner.policy=fixed", "--set",
                                 "sequencer.t_adj=%.7g" % (t * 1e-3)], frames, tmp,
                    "c%d_fixed_%g" % (ci, t))
            for p in pols:
                jobs[(p, None)] = pool.submit(run, args + ["--set", "tuner.policy=" + p],
                                              frames, tmp, "c%d_%s" % (ci, p))
            res = {k: f.result() for k, f in jobs.items()}
            pixels = pixels_of(res[(pols[0], None)][1])
            best_t, best_mean, best_j = None, None, None
            for t in FIXED_MS:
                j = [j_of(r, pixels) for r in res[("fixed", t)][0]]
                m = sum(j) / len(j)
                if best_mean is None or m > best_mean:
                    best_t, best_mean, best_j = t, m, j
            last = res[("fixed", best_t)][0][-1]
            lines.append("| %s | best fixed %.1f ms | - | %.1f | %s | %.3f | %.3f | 0 | - | - | - |"
                         % (name, best_t, best_t, last["sat_pixels"], float(last["corr"]),
                            j_of(last, pixels)))
            for p in pols:
                rows = res[(p, None)][0]
                lock, react, restarts, moves, regret, j = figures(rows, pixels, best_j)
                at = rows[lock] if lock is not None else rows[-1]
                lines.append("| | %s | %s | %.1f | %s | %.3f | %.3f | %.3f | %d | %s | %d |" % (
                    p, str(lock) if lock is not None else "-", float(at["t_adj_s"]) * 1e3,
                    at["sat_pixels"], float(at["corr"]), j_of(at, pixels), regret, restarts,
                    ("%.1f" % (sum(react) / len(react))) if react else "-", moves))
            print("\n".join(lines[-1 - len(pols):]), file=sys.stderr, flush=True)
    table = "\n".join(lines) + "\n"
    sys.stdout.write(table)
    if a.out:
        with open(a.out, "w") as f:
            f.write(table)


if __name__ == "__main__":
    main()
