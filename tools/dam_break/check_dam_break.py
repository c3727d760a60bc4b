#!/usr/bin/python3
"""Smoke test of sph-dam-break: a coarse run to T = 1, then its plot.

Usage: check_dam_break.py SPH_DAM_BREAK PLOT_SCRIPT OUT_PNG
Checks: rows are printed, values are finite, Z starts at 1 and never decreases, H starts at 1
and never increases (both by a tolerance of a fraction of a spacing) and has fallen by T = 1.
"""
import math
import os
import subprocess
import sys

TOL = 1e-3


def main():
    tool, plot, png = sys.argv[1:4]
    run = subprocess.run([tool, "--resolution", "16", "--t-max", "1.0", "--out-dt", "0.1",
                          "--threads", "2"], capture_output=True, text=True, timeout=90)
    sys.stdout.write(run.stdout)
    sys.stderr.write(run.stderr)
    if run.returncode != 0:
        sys.exit(f"sph-dam-break exited with {run.returncode}")
    rows = [tuple(float(v) for v in l.split()) for l in run.stdout.splitlines()
            if l.strip() and not l.startswith("#")]
    assert len(rows) >= 10, f"expected at least 10 rows, got {len(rows)}"
    assert all(len(r) == 3 and all(math.isfinite(v) for v in r) for r in rows), "bad row"
    t, z, h = zip(*rows)
    assert abs(z[0] - 1) < TOL and abs(h[0] - 1) < TOL, f"initial Z, H = {z[0]}, {h[0]}"
    assert all(b >= a - TOL for a, b in zip(z, z[1:])), f"Z decreases: {z}"
    assert all(b <= a + TOL for a, b in zip(h, h[1:])), f"H increases: {h}"
    assert z[-1] > 1.2 and h[-1] < 0.95, f"the column did not collapse: Z {z[-1]}, H {h[-1]}"
    if os.path.exists(png):
        os.remove(png)
    subprocess.run([sys.executable, plot, "-o", png], input=run.stdout, text=True, check=True,
                   timeout=60)
    assert os.path.getsize(png) > 1000, f"{png} is empty"
    print("dam_break_smoke: ok")


if __name__ == "__main__":
    main()
