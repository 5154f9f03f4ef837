#!/usr/bin/env python3
"""Collects a cohort's per-subject results into cohort.csv, cohort.md and cohort.svg.

Usage: cohort.py --out DIR SUBJECT...   (run in the workflow's working directory)
Reads subjects/S/simulate/run.json (the axis), subjects/S/rom/rom.json (the ROM region) and, when
present, subjects/S/invivo/invivo.json (issue 12: errors of the model and of the two baselines).
Only results go into the table, never timings or job ids, so two runs of one cohort compare equal.
"""
import argparse
import csv
import io
import json
import math
import os
import sys

INVIVO_MODELS = ["model", "no_coupling", "fixed_axis"]
INVIVO_MEASURES = ["rotation_rmse_deg", "rotation_max_deg", "translation_rmse_mm"]


def fmt(v, digits=6):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, float):
        return ("%." + str(digits) + "g") % v
    return str(v)


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("cohort.py: %s: %s" % (path, e))


def subject_row(s):
    run = load(os.path.join("subjects", s, "simulate", "run.json"))
    rom = load(os.path.join("subjects", s, "rom", "rom.json"))
    axis = run.get("axis", {})
    row = {"subject": s}
    row["axis_inclination_deg"] = axis.get("inclination_deg")
    row["axis_deviation_deg"] = axis.get("deviation_deg")
    row["axis_dispersion_deg"] = axis.get("dispersion_deg")
    d = axis.get("direction")
    row["axis_direction"] = " ".join("%.5f" % x for x in d) if d else ""
    region = rom.get("region", {})
    axes = rom["grid"]["axes"]
    for k, a in enumerate(axes):
        name = "%s_%s" % (a["dof"], a["unit"])
        ext = (region.get("extent") or {}).get(name)
        row["rom%d" % k] = name
        row["rom%d_min" % k] = ext[0] if ext else None
        row["rom%d_max" % k] = ext[1] if ext else None
        row["rom%d_extent" % k] = ext[1] - ext[0] if ext else None
    row["rom_threshold"] = region.get("threshold")
    row["rom_inside_nodes"] = region.get("inside_nodes")
    row["rom_nodes"] = rom["grid"]["nodes"]
    row["rom_feasible_nodes"] = rom["totals"]["feasible_nodes"]
    best = region.get("best")
    row["rom_best_f"] = best.get("f") if best else None
    invivo_path = os.path.join("subjects", s, "invivo", "invivo.json")
    invivo = load(invivo_path) if os.path.exists(invivo_path) else None
    for m in INVIVO_MODELS:
        for q in INVIVO_MEASURES:
            row["invivo_%s_%s" % (m, q)] = (invivo or {}).get(m, {}).get(q) if invivo else None
    return row


def columns():
    c = ["subject", "axis_inclination_deg", "axis_deviation_deg", "axis_dispersion_deg", "axis_direction"]
    for k in range(2):
        c += ["rom%d" % k, "rom%d_min" % k, "rom%d_max" % k, "rom%d_extent" % k]
    c += ["rom_threshold", "rom_inside_nodes", "rom_nodes", "rom_feasible_nodes", "rom_best_f"]
    c += ["invivo_%s_%s" % (m, q) for m in INVIVO_MODELS for q in INVIVO_MEASURES]
    return c


def write_atomic(path, text):
    tmp = os.path.join(os.path.dirname(path) or ".", "." + os.path.basename(path) + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def markdown(rows):
    out = ["# Cohort", "",
           "One row per subject. Axis: the fitted axis of the synthesised path (inclination above the "
           "transverse plane, deviation from anterior towards medial) and its dispersion over the steps. ROM: the "
           "extent of each grid DOF over the feasible region (feasible nodes with f >= threshold x the map's "
           "best f). In-vivo: rotation RMSE (deg) of the model and of the two baselines against the measured "
           "kinematics (empty: no kinematics given).", "",
           "| subject | inclination (deg) | deviation (deg) | dispersion (deg) | ROM axis 0 | ROM axis 1 | region nodes "
           "| in-vivo RMSE model | no coupling | fixed axis |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        rom = []
        for k in range(2):
            if r["rom%d_min" % k] is None:
                rom.append("%s: none" % r["rom%d" % k])
            else:
                rom.append("%s %s..%s" % (r["rom%d" % k], fmt(r["rom%d_min" % k], 4), fmt(r["rom%d_max" % k], 4)))
        out.append("| %s | %s | %s | %s | %s | %s | %s/%s | %s | %s | %s |" % (
            r["subject"], fmt(r["axis_inclination_deg"], 4), fmt(r["axis_deviation_deg"], 4),
            fmt(r["axis_dispersion_deg"], 3), rom[0], rom[1], fmt(r["rom_inside_nodes"]), fmt(r["rom_nodes"]),
            fmt(r["invivo_model_rotation_rmse_deg"], 3), fmt(r["invivo_no_coupling_rotation_rmse_deg"], 3),
            fmt(r["invivo_fixed_axis_rotation_rmse_deg"], 3)))
    return "\n".join(out) + "\n"


def svg(rows):
    """Two panels: the axis (inclination, deviation) per subject, and the ROM extent per grid DOF."""
    w, h, pad = 900, 420, 60
    panel_w = (w - 3 * pad) / 2
    parts = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" '
             'font-size="12">' % (w, h), '<rect width="100%" height="100%" fill="white"/>']
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c"]

    def panel(x0, title, ylabel, series_names, values):
        finite = [v for vs in values for v in vs if v is not None]
        top = max([1.0] + [abs(v) for v in finite]) * 1.15
        y0, y1 = h - pad, pad
        scale = (y0 - y1) / top
        parts.append('<text x="%.1f" y="%d" text-anchor="middle" font-size="14">%s</text>' % (x0 + panel_w / 2, pad - 25, title))
        parts.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="black"/>' % (x0, y0, x0 + panel_w, y0))
        parts.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="black"/>' % (x0, y0, x0, y1))
        parts.append('<text x="%.1f" y="%.1f" text-anchor="middle" transform="rotate(-90 %.1f %.1f)">%s</text>' % (
            x0 - 40, (y0 + y1) / 2, x0 - 40, (y0 + y1) / 2, ylabel))
        for t in range(5):
            v = top * t / 4
            y = y0 - v * scale
            parts.append('<text x="%.1f" y="%.1f" text-anchor="end">%.3g</text>' % (x0 - 5, y + 4, v))
            parts.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#ddd"/>' % (x0, y, x0 + panel_w, y))
        n = max(1, len(rows))
        group = panel_w / n
        bar = group * 0.8 / max(1, len(series_names))
        for i, r in enumerate(rows):
            gx = x0 + i * group + group * 0.1
            for k, v in enumerate(values[i]):
                if v is None:
                    continue
                parts.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s"><title>%s %s: %.4g</title></rect>' % (
                    gx + k * bar, y0 - abs(v) * scale, bar * 0.95, abs(v) * scale, colours[k % 3], r["subject"],
                    series_names[k], v))
            parts.append('<text x="%.1f" y="%d" text-anchor="middle">%s</text>' % (x0 + (i + 0.5) * group, y0 + 18, r["subject"]))
        for k, name in enumerate(series_names):
            parts.append('<rect x="%.1f" y="%d" width="10" height="10" fill="%s"/><text x="%.1f" y="%d">%s</text>' % (
                x0 + 10 + k * 150, h - 20, colours[k % 3], x0 + 24 + k * 150, h - 11, name))

    panel(pad, "axis per subject", "angle (deg)", ["inclination", "deviation (abs)"],
          [[r["axis_inclination_deg"], r["axis_deviation_deg"]] for r in rows])
    names = [rows[0]["rom0"], rows[0]["rom1"]] if rows else ["axis 0", "axis 1"]
    panel(2 * pad + panel_w, "ROM extent (region at f >= %s of best)" % fmt(rows[0]["rom_threshold"] if rows else 0.5),
          "extent (deg or mm)", names, [[r["rom0_extent"], r["rom1_extent"]] for r in rows])
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("subjects", nargs="+")
    args = ap.parse_args()
    rows = [subject_row(s) for s in args.subjects]
    os.makedirs(args.out, exist_ok=True)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    cols = columns()
    writer.writerow(cols)
    for r in rows:
        writer.writerow([fmt(r[c], 10) for c in cols])
    write_atomic(os.path.join(args.out, "cohort.csv"), buf.getvalue())
    write_atomic(os.path.join(args.out, "cohort.md"), markdown(rows))
    write_atomic(os.path.join(args.out, "cohort.svg"), svg(rows))


if __name__ == "__main__":
    main()
