#!/usr/bin/python3
"""Plot the T Z H rows of sph-dam-break: surge front Z and column height H against T.

Usage: sph-dam-break ... | plot_dam_break.py [-o out.png] [rows.txt]
Lines starting with '#' are comments; the solver line of the header becomes the title.
The reference line is Ritter's ideal (frictionless shallow-water) front, Z = 1 + 2T.
"""
import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(stream):
    rows, title = [], None
    for line in stream:
        line = line.strip()
        if not line:
            continue
        if line.startswith("#"):
            if line.startswith("# solver") and title is None:
                title = line[1:].strip()
            continue
        t, z, h = (float(v) for v in line.split()[:3])
        rows.append((t, z, h))
    return rows, title


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rows", nargs="?", help="file of T Z H rows (default: stdin)")
    ap.add_argument("-o", "--out", default="dam_break.png", help="PNG to write")
    args = ap.parse_args()
    if args.rows:
        with open(args.rows) as f:
            rows, title = read_rows(f)
    else:
        rows, title = read_rows(sys.stdin)
    if not rows:
        sys.exit("plot_dam_break.py: no T Z H rows in the input")
    if not all(math.isfinite(v) for r in rows for v in r):
        sys.exit("plot_dam_break.py: non-finite values in the input")
    t = [r[0] for r in rows]
    z = [r[1] for r in rows]
    h = [r[2] for r in rows]

    fig, (ax_z, ax_h) = plt.subplots(1, 2, figsize=(10, 4.2))
    ax_z.plot(t, z, "o-", ms=3, label="SPH front")
    ax_z.plot([0, t[-1]], [1, 1 + 2 * t[-1]], "k--", lw=1, label="Ritter (ideal, frictionless)")
    ax_z.set_xlabel(r"$T = t\sqrt{2g/a}$")
    ax_z.set_ylabel(r"$Z = x_{front}/a$")
    ax_z.grid(alpha=0.3)
    ax_z.legend()
    ax_h.plot(t, h, "o-", ms=3, color="tab:orange", label="SPH column")
    ax_h.set_xlabel(r"$T = t\sqrt{2g/a}$")
    ax_h.set_ylabel(r"$H = h_{column}/(2a)$")
    ax_h.set_ylim(0, 1.05)
    ax_h.grid(alpha=0.3)
    ax_h.legend()
    fig.suptitle(title or "dam break")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
