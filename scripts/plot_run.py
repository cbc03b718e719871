#!/usr/bin/python3
"""Plots of one `sehdr run` output directory, and an index page linking them.

    /usr/bin/python3 scripts/plot_run.py OUT_DIR

Writes OUT_DIR/plots/{frames,convergence,probes}.png, OUT_DIR/index.md and OUT_DIR/index.html:
  frames.png      first frame (global adaptation) beside the converged frame,
                  each with its histogram annotated with sat_pixels and corr
                  (as in the paper's Fig. 5)
  convergence.png T_adj, sat_pixels and corr against frame number
  probes.png      Va, Vpx and buffer output of the dark, mid and bright probes
                  over one frame, global vs tuned (as in the paper's Figs. 2-3)
Needs Debian's numpy and matplotlib (/usr/bin/python3, not a bare python3).
"""
import csv
import html
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_frames(out):
    with open(os.path.join(out, "frames.csv")) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["frame"] = int(r["frame"])
        for k in ("t_adj_s", "corr", "mean_code", "next_t_adj_s"):
            r[k] = float(r[k])
        r["sat_pixels"] = int(r["sat_pixels"])
    return rows


def converged_index(rows):
    """First frame held at the lock (the loop's answer), else the last frame."""
    for i, r in enumerate(rows):
        if r["tuner_event"] == "lock_hold":
            return i
    return len(rows) - 1


PROBE_COLOURS = {"dark": "tab:blue", "mid": "tab:purple", "bright": "tab:red"}  # none near the grey GL_EN marks


def adc_bits(summary):
    try:
        return int(summary["config"]["adc"]["bits"])
    except (KeyError, TypeError, ValueError):
        return 8


def read_codes(out, frame, bits):
    """ADC codes of a frame: the 16-bit raw PNG when bits > 8, else the 8-bit PNG."""
    raw = os.path.join(out, "frame_%04d_raw.png" % frame)
    path = raw if bits > 8 and os.path.exists(raw) else os.path.join(out, "frame_%04d.png" % frame)
    if not os.path.exists(path):
        return None, None
    img = plt.imread(path)  # floats in [0, 1] (16-bit PNG: code / 65535)
    scale = 65535 if path == raw else 255
    codes = np.round(img * scale).astype(int)
    top = (1 << bits) - 1 if path == raw else 255
    return codes, top


def read_vcd_windows(path, frames, t_max_ps):
    """The probe signals over the integration windows of the given frames, in one streaming pass.

    A frame's window starts at its RST falling edge (the k-th after t = 0 for frame k) and lasts
    T_max. Returns (names of every signal in the header, {frame: (t0, t1, {name: (held, pts)})})
    where held is the value before t0 (None if none) and pts the changes within [t0, t1] in file
    order. Memory is bounded by the windows, not by the run's length; reading stops after the
    last window.
    """
    ids, scope, names = {}, [], set()
    last, out, open_w = {}, {}, []
    wanted = set(frames)
    n_starts = -1  # RST falling edges after t = 0 seen so far, minus one
    t = 0  # values before the first timestamp (the initial dump) count at t = 0
    block = []  # (name, value) changes at time t, in file order

    def flush():
        nonlocal n_starts
        if t > 0 and any(n == "RST" and v == 0 for n, v in block):
            n_starts += 1
            if n_starts in wanted:
                out[n_starts] = (t, t + t_max_ps, {}, dict(last))
                open_w.append(out[n_starts])
        for w in open_w:
            if w[0] <= t <= w[1]:
                for n, v in block:
                    w[2].setdefault(n, []).append((t, v))
        for n, v in block:
            last[n] = v

    done = False
    with open(path) as f:
        defs = True
        for line in f:
            w = line.split()
            if not w:
                continue
            if defs:
                if w[0] == "$scope":
                    scope.append(w[2])
                elif w[0] == "$upscope":
                    scope.pop()
                elif w[0] == "$var":
                    ids[w[3]] = ".".join(scope[1:] + [w[4]])
                    names.add(ids[w[3]])
                elif w[0] == "$enddefinitions":
                    defs = False
                continue
            c = line[0]
            if c == "#":
                flush()
                block = []
                t = int(line[1:])
                open_w = [x for x in open_w if t <= x[1]]
                if not open_w and wanted and all(k in out for k in wanted):
                    done = True
                    break
            elif c in "rb":
                val, ident = w[0][1:], w[1]
                if ident in ids:
                    block.append((ids[ident], float(val) if c == "r" else int(val, 2)))
            elif c in "01" and len(w) == 1:
                ident = line[1:].strip()
                if ident in ids:
                    block.append((ids[ident], int(c)))
        if not done:
            flush()
    return names, {k: (t0, t1, {n: (held.get(n), pts.get(n, [])) for n in names})
                   for k, (t0, t1, pts, held) in out.items()}


def window(win, name):
    """A signal's changes within its frame window [t0, t1], held from before t0 and to t1."""
    t0, t1, sig = win
    held, pts = sig.get(name, (None, []))
    pts = list(pts)
    if held is not None and not (pts and pts[0][0] == t0):
        pts.insert(0, (t0, held))
    if pts:
        pts.append((t1, pts[-1][1]))
    return pts


def plot_frames(out, rows, i_conv, plots, bits):
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5), gridspec_kw={"height_ratios": [3, 2]})
    for col, i in enumerate([0, i_conv]):
        r = rows[i]
        codes, top = read_codes(out, r["frame"], bits)
        title = "frame %d: %s, T_adj = %.1f ms" % (
            r["frame"], "global adaptation" if r["t_adj_s"] == 0 else "tuned", r["t_adj_s"] * 1e3)
        top = top if top is not None else (1 << bits) - 1
        if codes is not None:
            ax[0][col].imshow(codes, cmap="gray", vmin=0, vmax=top, interpolation="nearest")
            # One bin per code; log counts, so the code-0 and top-code spikes hide nothing.
            ax[1][col].hist(codes.ravel(), bins=top + 1, range=(-0.5, top + 0.5), color="k", log=True)
        ax[0][col].set_title(title)
        ax[0][col].axis("off")
        ax[1][col].set_xlim(-0.5, top + 0.5)
        ax[1][col].set_xlabel("ADC code (0 .. %d, %d-bit)" % (top, bits if top == (1 << bits) - 1 else 8))
        ax[1][col].set_ylabel("pixels (log)")
        ax[1][col].text(0.98, 0.95, "sat_pixels = %d\ncorr = %.4f" % (r["sat_pixels"], r["corr"]),
                        transform=ax[1][col].transAxes, ha="right", va="top",
                        bbox=dict(facecolor="white", alpha=0.8))
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "frames.png"), dpi=110)
    plt.close(fig)


def plot_convergence(rows, plots):
    f = [r["frame"] for r in rows]
    fig, ax = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    ax[0].step(f, [r["t_adj_s"] * 1e3 for r in rows], where="mid", color="C0")
    ax[0].set_ylabel("T_adj captured (ms)")
    ax[1].plot(f, [r["sat_pixels"] for r in rows], "o-", color="C3", ms=3)
    ax[1].set_ylabel("sat_pixels")
    ax[2].plot(f, [r["corr"] for r in rows], "o-", color="C2", ms=3)
    ax[2].set_ylabel("corr")
    ax[2].set_xlabel("frame")
    for r in rows:
        if r["tuner_event"] in ("stop", "restart"):
            for a in ax:
                a.axvline(r["frame"], color="0.6", ls="--", lw=0.8)
            ax[0].annotate(r["tuner_event"], (r["frame"], r["t_adj_s"] * 1e3), textcoords="offset points",
                           xytext=(3, 6), fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle("closed loop: T_adj, saturated pixels and correlation per frame")
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "convergence.png"), dpi=110)
    plt.close(fig)


def summary_t_max(out):
    try:
        with open(os.path.join(out, "summary.json")) as f:
            return float(json.load(f)["config"]["sequencer"]["t_max"])
    except (OSError, KeyError, ValueError):
        return 0.1


def summary_key(out, section, key, default):
    try:
        with open(os.path.join(out, "summary.json")) as f:
            return float(json.load(f)["config"][section][key])
    except (OSError, KeyError, ValueError, TypeError):
        return default


def plot_probes(out, rows, i_conv, vcd_name, plots):
    t_max = summary_t_max(out)
    frames = [rows[i]["frame"] for i in (0, i_conv)]
    names, wins = read_vcd_windows(os.path.join(out, vcd_name), frames, int(t_max * 1e12))
    probes = sorted({k.split(".")[2] for k in names if k.startswith("chip.probe.")},
                    key=lambda n: {"dark": 0, "mid": 1, "bright": 2}.get(n, 3))
    if not wins or not probes:
        return False
    v_mid = summary_key(out, "pixel", "v_mid", None)
    v_rst = summary_key(out, "pixel", "v_reset", 1.5)
    fig, ax = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for col, i in enumerate([0, i_conv]):
        r = rows[i]
        if r["frame"] not in wins:
            continue
        win = wins[r["frame"]]
        t0, t1 = win[0], win[1]
        for k, p in enumerate(probes):
            for row, name in enumerate(("va", "vpx")):
                pts = window(win, "chip.probe.%s.%s" % (p, name))
                if pts:
                    ax[row][col].plot([(t - t0) * 1e-9 for t, _ in pts], [v for _, v in pts],
                                      color=PROBE_COLOURS.get(p, "C%d" % (k + 4)), label=p)
        mv = window(win, "chip.mean_va")
        if mv:
            ax[0][col].step([(t - t0) * 1e-9 for t, _ in mv], [v for _, v in mv], "k--", lw=0.8,
                            where="post", label="mean Va (held between pulses)")
        if v_mid is not None:
            ax[0][col].axhline(v_mid, color="0.3", ls=":", lw=1.0, label="Vmid (buffer threshold)")
        gl = window(win, "GL_EN")
        first = True
        for (ta, va), (tb, _) in zip(gl, gl[1:] + [(t1, 0)]):
            if va:
                for a in (ax[0][col], ax[1][col]):
                    a.axvspan((ta - t0) * 1e-9, (tb - t0) * 1e-9, color="0.6", alpha=0.25, lw=0)
                    # A pulse of a few µs is thinner than a pixel: mark its rising edge too.
                    a.axvline((ta - t0) * 1e-9, ymin=0, ymax=0.06, color="0.25", lw=0.8,
                              label="GL_EN pulse" if first and a is ax[0][col] else None)
                first = False
        for a in (ax[0][col], ax[1][col]):
            a.set_ylim(-0.03 * v_rst, 1.03 * v_rst)
        ax[0][col].set_title("frame %d, T_adj = %.1f ms%s" % (
            r["frame"], r["t_adj_s"] * 1e3, " (global)" if r["t_adj_s"] == 0 else ""))
        ax[0][col].set_ylabel("Va (V)")
        ax[1][col].set_ylabel("Vpx (V)")
        ax[1][col].set_xlabel("time from integration start (ms)")
        ax[0][col].legend(fontsize=8, loc="upper right")
        for a in (ax[0][col], ax[1][col]):
            a.grid(alpha=0.3)
    fig.suptitle("probed pixels over one frame; grey: GL_EN high (ticks: pulse edges); dotted: Vmid")
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "probes.png"), dpi=110)
    plt.close(fig)
    return True


def main():
    out = sys.argv[1]
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    rows = read_frames(out)
    summary = {}
    if os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    i_conv = converged_index(rows)
    plot_frames(out, rows, i_conv, plots, adc_bits(summary))
    plot_convergence(rows, plots)
    vcd = summary.get("config", {}).get("output", {}).get("vcd", "")
    vcd_name = os.path.basename(vcd) if vcd else ""
    have_probes = bool(vcd_name) and os.path.exists(os.path.join(out, vcd_name)) and \
        plot_probes(out, rows, i_conv, vcd_name, plots)
    conv = rows[i_conv]
    lines = [
        "# sehdr run",
        "",
        "%d frames. First frame: T_adj = %.1f ms, sat_pixels = %d, corr = %.4f. "
        "Converged (frame %d): T_adj = %.1f ms, sat_pixels = %d, corr = %.4f." % (
            len(rows), rows[0]["t_adj_s"] * 1e3, rows[0]["sat_pixels"], rows[0]["corr"], conv["frame"],
            conv["t_adj_s"] * 1e3, conv["sat_pixels"], conv["corr"]),
        "",
        "- [first frame vs converged frame, with histograms](plots/frames.png)",
        "- [T_adj, sat_pixels and corr per frame](plots/convergence.png)",
    ]
    if have_probes:
        lines.append("- [probe waveforms over one frame, global vs tuned](plots/probes.png)")
        lines.append("- waveforms: `gtkwave -a waveforms/sehdr_default.gtkw %s`" % vcd_name)
    lines += ["- [per-frame table](frames.csv), [run summary](summary.json)", "",
              "![frames](plots/frames.png)", "", "![convergence](plots/convergence.png)", ""]
    if have_probes:
        lines += ["![probes](plots/probes.png)", ""]
    with open(os.path.join(out, "index.md"), "w") as f:
        f.write("\n".join(lines))
    write_html(out, rows, i_conv, summary, have_probes, vcd_name)


def esc(x):
    return html.escape(str(x))


def write_html(out, rows, i_conv, summary, have_probes, vcd_name):
    """index.html: the same pictures as index.md, the key figures and the per-frame table."""
    conv = rows[i_conv]
    cfg = summary.get("config", {})
    timing = summary.get("timing", {})
    scene = summary.get("scene", {})
    key = [
        ("frames", len(rows)),
        ("scene", scene.get("describe", "")),
        ("array", "%s x %s" % (cfg.get("array", {}).get("width", "?"), cfg.get("array", {}).get("height", "?"))),
        ("ADC", "%s bit" % cfg.get("adc", {}).get("bits", "?")),
        ("tuner policy", cfg.get("tuner", {}).get("policy", "")),
        ("first frame", "T_adj = %.1f ms, sat_pixels = %d, corr = %.4f" % (
            rows[0]["t_adj_s"] * 1e3, rows[0]["sat_pixels"], rows[0]["corr"])),
        ("converged (frame %d)" % conv["frame"], "T_adj = %.1f ms, sat_pixels = %d, corr = %.4f" % (
            conv["t_adj_s"] * 1e3, conv["sat_pixels"], conv["corr"])),
        ("final tuner state", "%s (%s)" % (summary.get("final_tuner_state", {}).get("phase", ""),
                                           summary.get("final_tuner_state", {}).get("event", ""))),
        ("simulated time", "%.3f s" % summary.get("simulated_time_s", 0)),
        ("wall time", "%.2f s (%.0f frames per wall-second)" % (timing.get("wall_s", 0),
                                                               timing.get("frames_per_wall_s", 0))),
    ]
    if summary.get("probes"):
        key.append(("probes", ", ".join("%s (%d, %d)" % (p["name"], p["x"], p["y"]) for p in summary["probes"])))
    h = ["<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
         "<title>sehdr run</title>",
         "<style>",
         "body{font-family:sans-serif;margin:0;background:#fff;color:#111}",
         "header{background:#1f3a5f;color:#fff;padding:14px 24px}",
         "main{padding:12px 24px;max-width:1300px}",
         "table{border-collapse:collapse;margin:8px 0 18px 0;font-size:13px}",
         "td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}",
         "th{background:#e8edf3}",
         "figure{margin:12px 0 24px 0}figure img{max-width:100%;border:1px solid #ccc}",
         "figcaption{font-size:13px;color:#333}",
         "tr.event td{background:#fff3d6}",
         "</style></head><body>",
         "<header><h1 style='margin:0;font-size:22px'>sehdr run</h1></header>", "<main>",
         "<h2>Key figures</h2>", "<table id='key'>"]
    for k, v in key:
        h.append("<tr><th>%s</th><td>%s</td></tr>" % (esc(k), esc(v)))
    h.append("</table>")
    figs = [("plots/frames.png", "First frame (global adaptation) beside the converged frame, "
             "histograms on a log axis with sat_pixels and corr (the paper's Fig. 5)"),
            ("plots/convergence.png", "T_adj, sat_pixels and corr per frame, with the stop and restart events")]
    if have_probes:
        figs.append(("plots/probes.png", "Va and Vpx of the dark, mid and bright probes over one frame, "
                     "global vs tuned (the paper's Figs. 2 and 3)"))
    for src, cap in figs:
        h.append("<figure><img src='%s' alt='%s'><figcaption>%s</figcaption></figure>" % (
            esc(src), esc(os.path.basename(src)), esc(cap)))
    if have_probes:
        h.append("<p>Waveforms: <code>gtkwave -a waveforms/sehdr_default.gtkw %s</code></p>" % esc(vcd_name))
    h.append("<h2>Frames</h2>")
    h.append("<p><a href='frames.csv'>frames.csv</a> &middot; <a href='summary.json'>summary.json</a></p>")
    h.append("<table id='frames'><tr><th>frame</th><th>T_adj (ms)</th><th>sat_pixels</th><th>corr</th>"
             "<th>mean code</th><th>phase</th><th>event</th></tr>")
    for r in rows:
        cls = " class='event'" if r["tuner_event"] in ("stop", "restart") else ""
        h.append("<tr%s><td>%d</td><td>%.1f</td><td>%d</td><td>%.4f</td><td>%.1f</td><td>%s</td><td>%s</td></tr>" % (
            cls, r["frame"], r["t_adj_s"] * 1e3, r["sat_pixels"], r["corr"], r["mean_code"],
            esc(r["tuner_phase"]), esc(r["tuner_event"])))
    h += ["</table>", "</main></body></html>", ""]
    with open(os.path.join(out, "index.html"), "w") as f:
        f.write("\n".join(h))


if __name__ == "__main__":
    main()
