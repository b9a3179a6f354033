"""Bulk separation y_b - y_s of the species' centres against strain, from a run
of cases/paper2/segregation_probe.toml (a Harmonic-method force with a tiny
K_r that only reports it): restoring_force_big = -K_r P (y_b - y_s) N/N_b,
N/N_b = 1 - F_b/F_s (N_b F_b + N_s F_s = 0). P = 1 in reduced units.

    /usr/bin/python3 tools/figures/paper2_separation.py RUN.h5 [RUN.h5 ...]

prints the mean and standard deviation over time of y_b - y_s and the mean gap
in strain windows.
"""
import sys
import tomllib

import h5py
import numpy as np

EDGES = [0, 2, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 125, 150, 175, 200, 225, 250, 300, 400, 500]

for path in sys.argv[1:]:
    with h5py.File(path, "r") as f:
        scene = tomllib.loads(f["provenance/scene_toml"][()].decode())
        kr = scene["restoring"]["stiffness"]
        t = f["timeseries"]
        strain, fb, fs, gap = (t[k][()] for k in ("strain", "restoring_force_big", "restoring_force_small", "gap"))
    sep = -fb / (kr * (1.0 - fb / fs))
    print(f"{path}: mu_p = {scene['contact']['friction']}, g* = {scene['gravity']['g_star']}, K_r = {kr}")
    print("  strain window   y_b - y_s [<d>]   sd     gap [<d>]")
    for a, b in zip(EDGES[:-1], EDGES[1:]):
        m = (strain >= a) & (strain < b)
        if m.any():
            print(f"  {a:5d} - {b:<5d}   {sep[m].mean():+7.2f}        {sep[m].std():5.2f}   {gap[m].mean():6.1f}")
