#!/usr/bin/python3
"""Redistribution-timing sweep: pulse width needed for a one-LSB residual.

Runs the redistribution testbench (`sehdr redistribution`) over array sizes
(QVGA .. 4K) and switch time constants R_on*C_a, collects the JSON outputs and
writes

  OUT/redistribution_sweep.csv   one row per (resolution, R_on*C_a)
  OUT/redistribution_sweep.png   left: pulse width for a 1-LSB residual vs
                                 array size, one line per R_on*C_a (8-bit
                                 solid, 10-bit dashed); right: residual vs
                                 pulse width at the default R_on*C_a

"One LSB": a full-scale Va step left with a spread of one ADC code, i.e.
residual_rel = 1/(2^bits - 1) (1/255 for the prototype's 8-bit ADC).  Run with
/usr/bin/python3 (numpy, matplotlib).

Usage: redistribution_sweep.py [--exe PATH] [--out DIR] [--c-a F]
                               [--rc-ps 50,100,200,500,1000] [--sizes 320x240,...]
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

SIZES = {"QVGA": (320, 240), "VGA": (640, 480), "1080p": (1920, 1080), "4K": (3840, 2160)}
DEFAULT_RC_PS = [50, 100, 200, 500, 1000]
DEFAULT_C_A_F = 20e-15      # pixel.c_a default
DEFAULT_R_ON_OHM = 10e3     # switches.r_on default -> R_on*C_a = 200 ps


def find_exe(explicit):
    """`sehdr redistribution` of the given binary, or of the first build found."""
    if explicit:
        return [explicit, "redistribution"]
    for d in ("build", "build-rc", "build-release"):
        sehdr = os.path.join(ROOT, d, "sehdr")
        if os.access(sehdr, os.X_OK):
            return [sehdr, "redistribution"]
    sys.exit("redistribution_sweep: no build*/sehdr found; build one or pass --exe")


def run_one(cmd, w, h, r_on, c_a, out):
    args = cmd + ["--width", str(w), "--height", str(h), "--r-on", repr(r_on),
                  "--c-a", repr(c_a), "--out", out]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("redistribution_sweep: %s failed (%d): %s" % (" ".join(args), r.returncode,
                                                             r.stderr.strip()))
    with open(os.path.join(out, "redistribution.json")) as f:
        j = json.load(f)
    curve = []
    with open(os.path.join(out, "redistribution.csv")) as f:
        rd = csv.reader(f)
        header = next(rd)
        assert header == ["pulse_width_s", "residual_rel"], header
        for t, res in rd:
            curve.append((float(t), float(res)))
    return j, curve


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", help="the sehdr binary")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "redistribution_sweep"))
    ap.add_argument("--c-a", type=float, default=DEFAULT_C_A_F, help="node capacitance (F)")
    ap.add_argument("--rc-ps", default=",".join(str(v) for v in DEFAULT_RC_PS),
                    help="R_on*C_a values (ps), comma separated")
    ap.add_argument("--sizes", default=",".join("%dx%d" % v for v in SIZES.values()))
    a = ap.parse_args()

    cmd = find_exe(a.exe)
    sizes = [tuple(int(v) for v in s.split("x")) for s in a.sizes.split(",")]
    names = {v: k for k, v in SIZES.items()}
    rcs = [float(v) * 1e-12 for v in a.rc_ps.split(",")]
    default_rc = DEFAULT_R_ON_OHM * DEFAULT_C_A_F
    if not any(abs(rc - default_rc) < 1e-18 for rc in rcs):
        rcs.append(default_rc)
    rcs.sort()
    os.makedirs(a.out, exist_ok=True)

    rows, curves = [], {}
    work = tempfile.mkdtemp(prefix="sehdr-redist-")
    try:
        for rc in rcs:
            r_on = rc / a.c_a
            for (w, h) in sizes:
                j, curve = run_one(cmd, w, h, r_on, a.c_a, os.path.join(work, "%dx%d_%g" % (w, h, rc)))
                lsb = j["pulse_width_s_for_lsb"]
                rows.append({
                    "name": names.get((w, h), "%dx%d" % (w, h)), "width": w, "height": h,
                    "n_max": max(w, h), "r_on_ohm": r_on, "c_a_f": a.c_a, "rc_s": rc,
                    "tau_slow_s": j["tau_slow_s"],
                    "pulse_width_s_residual_1e-2": j["pulse_width_s_for_residual"]["1e-2"],
                    "pulse_width_s_residual_1e-3": j["pulse_width_s_for_residual"]["1e-3"],
                    "pulse_width_s_residual_1e-6": j["pulse_width_s_for_residual"]["1e-6"],
                    "pulse_width_s_lsb_8bit": lsb["8"]["pulse_width_s"],
                    "pulse_width_s_lsb_10bit": lsb["10"]["pulse_width_s"],
                })
                if abs(rc - default_rc) < 1e-18:
                    curves[(w, h)] = curve
    finally:
        shutil.rmtree(work, ignore_errors=True)

    csv_path = os.path.join(a.out, "redistribution_sweep.csv")
    tmp = csv_path + ".tmp"
    with open(tmp, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        wr.writeheader()
        for r in rows:
            wr.writerow(r)
    os.replace(tmp, csv_path)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5.2))
    cmap = plt.get_cmap("viridis")
    for k, rc in enumerate(rcs):
        sel = [r for r in rows if abs(r["rc_s"] - rc) < 1e-18]
        n = np.array([r["n_max"] for r in sel])
        col = cmap(k / max(len(rcs) - 1, 1))
        lbl = "R_on*C_a = %g ps%s" % (rc * 1e12, " (default)" if abs(rc - default_rc) < 1e-18 else "")
        ax.loglog(n, [r["pulse_width_s_lsb_8bit"] for r in sel], "o-", color=col, label=lbl,
                  lw=2.5 if abs(rc - default_rc) < 1e-18 else 1.5)
        ax.loglog(n, [r["pulse_width_s_lsb_10bit"] for r in sel], "--", color=col, lw=1)
    for (w, h) in sizes:
        ax.annotate(names.get((w, h), "%dx%d" % (w, h)), (max(w, h), ax.get_ylim()[0]),
                    textcoords="offset points", xytext=(0, 4), ha="center", fontsize=8)
    ax.set_xlabel("array size N = max(W, H) (pixels)")
    ax.set_ylabel("GL_EN pulse width for a 1-LSB residual (s)")
    ax.set_title("Step test: pulse width for residual 1/255 (solid, 8 bit)\n"
                 "and 1/1023 (dashed, 10 bit); C_a = %g fF" % (a.c_a * 1e15))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)

    for (w, h), curve in curves.items():
        t = np.array([c[0] for c in curve])
        res = np.array([c[1] for c in curve])
        ax2.loglog(t, np.maximum(res, 1e-17), label=names.get((w, h), "%dx%d" % (w, h)))
    ax2.axhline(1 / 255, color="k", ls="--", lw=1)
    ax2.text(1.2e-6, 1 / 255 * 1.3, "1 LSB (8 bit)", fontsize=8)
    ax2.set_ylim(1e-9, 2)
    ax2.set_xlabel("GL_EN pulse width (s)")
    ax2.set_ylabel("residual spread / initial spread")
    ax2.set_title("Residual after one pulse, R_on*C_a = %g ps" % (default_rc * 1e12))
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(a.out, "redistribution_sweep.png")
    fig.savefig(png + ".tmp.png", dpi=110)
    os.replace(png + ".tmp.png", png)

    print("wrote %s and %s (%s)" % (csv_path, png, " ".join(cmd)))
    for r in rows:
        if abs(r["rc_s"] - default_rc) < 1e-18:
            print("%-6s tau_slow = %.4g s, 1-LSB (8 bit) pulse = %.4g s" %
                  (r["name"], r["tau_slow_s"], r["pulse_width_s_lsb_8bit"]))


if __name__ == "__main__":
    main()
