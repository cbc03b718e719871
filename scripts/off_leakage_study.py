#!/usr/bin/python3
"""Switch off-leakage study: image error against rho = R_off*C_a/T_adj.

For every scene and T_adj of stimuli/studies/off_leakage_study.yml, runs one frame
of `build/sehdr run` with switches.r_off = inf (the reference) and with each
finite R_off, reads the 16-bit raw codes back as Vpx (23 uV resolution) and
compares with the reference:

  err_lsb8_max / _p99 / mean   |Vpx - Vpx_ref| in LSBs of the prototype's 8-bit ADC
  err_lsb10_max / _p99         the same in 10-bit LSBs
  code8_changed                fraction of pixels whose 8-bit code changes
  tmqi, tmqi_ref               TMQI of the 8-bit image against the scene (when
                               `sehdr compare` is not used: empty; see the docs)

A locality check runs one scene at check_size (1080p) for check_r_off.
Writes OUT/off_leakage.csv, OUT/off_leakage.json (minimum rho and R_off for a
1-LSB error, the leakage currents they mean) and OUT/off_leakage.png (also
copied to docs/figures/off_leakage.png with --figure).  Scenes whose file is
absent (../shared not beside the checkout) are skipped, saying so.

Usage: off_leakage_study.py [--exe build/sehdr] [--spec stimuli/studies/off_leakage_study.yml]
                            [--out out/off_leakage] [--figure] [--quick]
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
V_DARK, V_SAT = 1.5, 0.0          # adc.v_dark, adc.v_sat defaults
LSB8, LSB10 = (V_DARK - V_SAT) / 255.0, (V_DARK - V_SAT) / 1023.0


def read_codes(path):
    import cv2  # Debian python3-opencv
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise RuntimeError("cannot read " + path)
    return img.astype(np.float64)


def run_one(exe, out, sets, frames=1):
    if os.path.exists(out):
        shutil.rmtree(out)
    argv = [exe, "run", "--quiet", "--out", out, "--frames", str(frames)]
    for k, v in sets.items():
        argv += ["--set", "%s=%s" % (k, v)]
    r = subprocess.run(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        raise RuntimeError("sehdr run failed (%d): %s\n%s" % (r.returncode, " ".join(argv), r.stdout))
    codes = read_codes(os.path.join(out, "frame_0000_raw.png"))
    return V_DARK - codes * (V_DARK - V_SAT) / 65535.0


def compare(vpx, ref):
    d = np.abs(vpx - ref)
    c8 = np.clip(np.floor((V_DARK - vpx) / LSB8), 0, 255)
    c8r = np.clip(np.floor((V_DARK - ref) / LSB8), 0, 255)
    return {
        "err_lsb8_max": float(d.max() / LSB8),
        "err_lsb8_p99": float(np.percentile(d, 99) / LSB8),
        "err_lsb8_mean": float(d.mean() / LSB8),
        "err_lsb10_max": float(d.max() / LSB10),
        "err_lsb10_p99": float(np.percentile(d, 99) / LSB10),
        "code8_changed": float(np.mean(c8 != c8r)),
    }


def scene_available(scene):
    f = scene["set"].get("scene.file", "builtin:room")
    if f.startswith("builtin:"):
        return True
    return os.path.exists(os.path.join(ROOT, f))


def min_rho(rows, key, limit):
    """Smallest rho above which every point of the curve is within limit (log interpolation)."""
    pts = sorted((r["rho"], r[key]) for r in rows)
    ok_from = None
    for i in range(len(pts) - 1, -1, -1):
        if pts[i][1] <= limit:
            ok_from = i
        else:
            break
    if ok_from is None:
        return float("nan")
    if ok_from == 0:
        return pts[0][0]
    (r0, e0), (r1, e1) = pts[ok_from - 1], pts[ok_from]
    # log-log interpolation between the last failing and first passing point
    t = (math.log(e0) - math.log(limit)) / (math.log(e0) - math.log(max(e1, 1e-12)))
    return math.exp(math.log(r0) + t * (math.log(r1) - math.log(r0)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "sehdr"))
    ap.add_argument("--spec", default=os.path.join(ROOT, "stimuli", "studies", "off_leakage_study.yml"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "off_leakage"))
    ap.add_argument("--figure", action="store_true", help="also write docs/figures/off_leakage.png")
    ap.add_argument("--quick", action="store_true", help="first T_adj only, no locality check, no TMQI")
    ap.add_argument("--check-only", action="store_true",
                    help="only the locality check at check_size: writes OUT/off_leakage_check.json")
    ap.add_argument("--tmqi-only", action="store_true",
                    help="only the closed-loop TMQI part: writes OUT/off_leakage_tmqi.json")
    a = ap.parse_args()
    import yaml
    spec = yaml.safe_load(open(a.spec))
    # YAML 1.1 reads 3e11 (no dot) as text.
    for k in ("t_adj", "r_off", "check_r_off", "tmqi_r_off"):
        spec[k] = [float(v) for v in spec.get(k, [])]
    spec["c_a"] = float(spec["c_a"])
    os.makedirs(a.out, exist_ok=True)
    runs = os.path.join(a.out, "runs")
    w, h = spec["size"]
    rows = []
    for scene in spec["scenes"] if not (a.tmqi_only or a.check_only) else []:
        if not scene_available(scene):
            print("skipped scene %s: %s not found (../shared absent)" % (scene["name"], scene["set"]["scene.file"]))
            continue
        for t_adj in spec["t_adj"][: 1 if a.quick else None]:
            base = dict(spec["common"])
            base.update(scene["set"])
            base.update({"array.width": w, "array.height": h, "sequencer.t_adj": t_adj, "pixel.c_a": spec["c_a"]})
            tag = "%s_%g" % (scene["name"], t_adj)
            ref = run_one(a.exe, os.path.join(runs, tag + "_inf"), dict(base, **{"switches.r_off": "inf"}))
            for r_off in spec["r_off"]:
                vpx = run_one(a.exe, os.path.join(runs, "%s_%g" % (tag, r_off)), dict(base, **{"switches.r_off": r_off}))
                row = {"scene": scene["name"], "width": w, "height": h, "t_adj_s": t_adj, "r_off_ohm": r_off,
                       "rho": r_off * spec["c_a"] / t_adj}
                row.update(compare(vpx, ref))
                rows.append(row)
                print("%-10s T_adj %.1f ms R_off %.0e: rho %.3g  max %.3g LSB8  p99 %.3g  codes changed %.3f"
                      % (scene["name"], t_adj * 1e3, r_off, row["rho"], row["err_lsb8_max"], row["err_lsb8_p99"],
                         row["code8_changed"]), flush=True)
    check = []
    if not a.quick and not a.tmqi_only and spec.get("check_size"):
        cw, ch = spec["check_size"]
        scene = spec["scenes"][0]
        t_adj = spec["t_adj"][0]
        base = dict(spec["common"])
        base.update(scene["set"])
        base.update({"array.width": cw, "array.height": ch, "sequencer.t_adj": t_adj, "pixel.c_a": spec["c_a"]})
        base.update(spec.get("check_set", {}))
        ref = run_one(a.exe, os.path.join(runs, "check_inf"), dict(base, **{"switches.r_off": "inf"}))
        for r_off in spec["check_r_off"]:
            vpx = run_one(a.exe, os.path.join(runs, "check_%g" % r_off), dict(base, **{"switches.r_off": r_off}))
            row = {"scene": scene["name"], "width": cw, "height": ch, "t_adj_s": t_adj, "r_off_ohm": r_off,
                   "rho": r_off * spec["c_a"] / t_adj}
            row.update(compare(vpx, ref))
            check.append(row)
            print("check %dx%d R_off %.0e: max %.3g LSB8" % (cw, ch, r_off, row["err_lsb8_max"]), flush=True)
    tmqi = []
    if not a.quick and not a.check_only and spec.get("tmqi_r_off"):
        # The closed loop (paper policy) with leakage, scored by TMQI against the scene
        # (sehdr compare): the tuner adapts T_adj to what the leakage does to the image.
        for scene in spec["scenes"]:
            if scene["name"] not in spec.get("tmqi_scenes", []) or not scene_available(scene):
                continue
            for r_off in ["inf"] + spec["tmqi_r_off"]:
                out = os.path.join(runs, "tmqi_%s_%s" % (scene["name"], r_off))
                argv = [a.exe, "compare", "--quiet", "--out", out, "--techniques", "paper",
                        "--loop-frames", str(spec.get("tmqi_loop_frames", 12))]
                for k, v in dict(scene["set"], **{"switches.r_off": r_off, "scenario.window_light": "false",
                                                  "scenario.dim_frame": 0}).items():
                    argv += ["--set", "%s=%s" % (k, v)]
                r = subprocess.run(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                if r.returncode != 0:
                    raise RuntimeError("sehdr compare failed: %s\n%s" % (" ".join(argv), r.stdout))
                with open(os.path.join(out, "compare.csv")) as f:
                    row = next(x for x in csv.DictReader(f) if x["technique"] == "paper")
                rec = {"scene": scene["name"], "r_off_ohm": r_off, "tmqi": float(row["tmqi"]),
                       "t_adj_s": float(row["t_adj_s"]), "sat_pixels": int(float(row["sat_pixels"]))}
                tmqi.append(rec)
                print("tmqi %-8s R_off %s: TMQI %.4f, locked T_adj %.1f ms, sat %d"
                      % (scene["name"], r_off, rec["tmqi"], rec["t_adj_s"] * 1e3, rec["sat_pixels"]), flush=True)
    shutil.rmtree(runs, ignore_errors=True)
    if a.check_only:
        with open(os.path.join(a.out, "off_leakage_check.json"), "w") as f:
            json.dump(check, f, indent=1)
        return
    if a.tmqi_only:
        with open(os.path.join(a.out, "off_leakage_tmqi.json"), "w") as f:
            json.dump(tmqi, f, indent=1)
        return
    keys = list(rows[0].keys()) if rows else []
    with open(os.path.join(a.out, "off_leakage.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=keys)
        wr.writeheader()
        for r in rows + check:
            wr.writerow(r)
    # The designer's rule: the smallest rho for which every scene stays within 1 LSB (max over pixels).
    summary = {"per_scene": {}, "rule": {}}
    for s in sorted(set(r["scene"] for r in rows)):
        sr = [r for r in rows if r["scene"] == s]
        summary["per_scene"][s] = {
            "rho_min_1lsb8_max": min_rho(sr, "err_lsb8_max", 1.0),
            "rho_min_1lsb8_p99": min_rho(sr, "err_lsb8_p99", 1.0),
            "rho_min_1lsb10_max": min_rho(sr, "err_lsb10_max", 1.0),
        }
    if summary["per_scene"]:
        for k in ("rho_min_1lsb8_max", "rho_min_1lsb8_p99", "rho_min_1lsb10_max"):
            vals = [v[k] for v in summary["per_scene"].values() if not math.isnan(v[k])]
            summary["rule"][k] = max(vals) if vals else float("nan")
        # Minimum R_off at the hottest operating point, and what it means at 300 K with the
        # leakage doubling every 10 K (switches.r_off_doubling_temperature default); the leakage
        # current across an open switch at the operating differences 0.75 V (V_mid) and 1.5 V (V_rst).
        cases = [("prototype_8bit", 20e-15, "rho_min_1lsb8_max"), ("1080p_4k_same_pixel_10bit", 20e-15,
                  "rho_min_1lsb10_max"), ("1080p_10um_10bit", 5.2e-15, "rho_min_1lsb10_max"),
                 ("4k_5um_10bit", 1.3e-15, "rho_min_1lsb10_max")]
        summary["rule"]["cases"] = []
        for label, c_a, k in cases:
            for t_adj in spec["t_adj"]:
                r_min = summary["rule"][k] * t_adj / c_a
                rec = {"case": label, "c_a_f": c_a, "t_adj_s": t_adj, "r_off_min_ohm": r_min,
                       "i_leak_a_at_0.75V": 0.75 / r_min, "i_leak_a_at_1.5V": 1.5 / r_min}
                for t_k in (300.0, 333.0, 358.0):
                    rec["r_off_min_at_300K_if_operated_at_%dK" % t_k] = r_min * 2 ** ((t_k - 300.0) / 10.0)
                summary["rule"]["cases"].append(rec)
    summary["locality_check"] = check
    summary["tmqi_closed_loop"] = tmqi
    with open(os.path.join(a.out, "off_leakage.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary["rule"], indent=1))
    plot(rows, check, os.path.join(a.out, "off_leakage.png"))
    if a.figure:
        os.makedirs(os.path.join(ROOT, "docs", "figures"), exist_ok=True)
        shutil.copy(os.path.join(a.out, "off_leakage.png"), os.path.join(ROOT, "docs", "figures", "off_leakage.png"))


def plot(rows, check, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    styles = {5.6e-3: "-", 12.8e-3: "--"}
    for s in sorted(set(r["scene"] for r in rows)):
        for t in sorted(set(r["t_adj_s"] for r in rows if r["scene"] == s)):
            sr = sorted((r for r in rows if r["scene"] == s and r["t_adj_s"] == t), key=lambda r: r["rho"])
            lab = "%s, T_adj %.1f ms" % (s, t * 1e3)
            ax[0].loglog([r["rho"] for r in sr], [max(r["err_lsb8_max"], 1e-3) for r in sr], styles.get(t, ":"),
                         marker="o", ms=3, label=lab)
            ax[1].semilogx([r["rho"] for r in sr], [r["code8_changed"] * 100 for r in sr], styles.get(t, ":"),
                           marker="o", ms=3, label=lab)
    if check:
        ax[0].loglog([r["rho"] for r in check], [max(r["err_lsb8_max"], 1e-3) for r in check], "kx", ms=8,
                     label="room at 1080p")
    ax[0].axhline(1.0, color="grey", lw=0.8)
    ax[0].set_xlabel("rho = R_off C_a / T_adj")
    ax[0].set_ylabel("max |dVpx| (8-bit LSB)")
    ax[0].set_title("image error from switch off-leakage")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("rho = R_off C_a / T_adj")
    ax[1].set_ylabel("pixels whose 8-bit code changes (%)")
    ax[1].grid(True, which="both", alpha=0.3)
    ax[0].grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    try:
        main()
    except RuntimeError as e:
        print("off_leakage_study: %s" % e, file=sys.stderr)
        sys.exit(1)
