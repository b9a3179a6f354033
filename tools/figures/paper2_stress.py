#!/usr/bin/python3
"""Paper II, Fig. 4.7: friction mu(y) and granular temperature Theta_yy(y) with and without a restoring force.

One row per particle friction mu_p (--friction, default 0 and 0.4), two panels:
mu(y) = tau/P and Theta_yy(y) = T_yy/P(y) at one gravity (--g-star, default
0.0348) for every input, each with an inset of the ratio X_chi/X_gf of each
restoring-force run chi (every input but the reference and the Couette run)
over the gravity flow without it (--reference); the ratio's error combines the
two relative standard errors in quadrature. The Couette input (--couette) has
no gravity and is drawn whatever --g-star says. y is the bin centre in <d>
above the bottom wall line; bands are +-1 ensemble stderr.

Inputs are LABEL=FILE[:SELECTOR] (tools/figures/paper2_data.py). Example (the
quick sweeps of cases/paper2/):

  /usr/bin/python3 tools/figures/paper2_stress.py \\
      Couette=results/paper2/couette_quick.h5 \\
      "gravity flow=results/paper2/gravity_quick.h5" \\
      HM=results/paper2/harmonic_quick.h5 \\
      -o docs/figures/paper2/fig4_7
"""
import argparse
import math
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, __import__("os").path.dirname(__file__))
import paper2_data as pd  # noqa: E402

STYLES = ["-", "--", ":", "-."]
COLOURS = ["k", "C0", "C3", "C2", "C1", "C4"]
FIELDS = [("mu", r"$\mu(y)$", r"$\mu_\chi/\mu_{\rm gf}$"),
          ("theta_yy", r"$\Theta_{yy}(y)$", r"$\Theta_{yy,\chi}/\Theta_{yy,\rm gf}$")]


def pick(entries, mu_p, g_star, couette):
    for e in entries:
        if not math.isclose(float(e.get("contact.friction")), mu_p, rel_tol=1e-9, abs_tol=1e-12):
            continue
        if couette or math.isclose(pd.gravity_of(e), g_star, rel_tol=1e-6):
            return e
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", metavar="LABEL=FILE[:SELECTOR]",
                    help="labelled results files (sweep or run); SELECTOR: KEY=VALUE[,KEY=VALUE...] on scene keys")
    ap.add_argument("--friction", type=float, nargs="+", default=[0.0, 0.4], help="mu_p of the rows (default: 0 0.4)")
    ap.add_argument("--g-star", type=float, default=0.0348, help="gravity of the points to draw (default: 0.0348)")
    ap.add_argument("--couette", default="Couette", help="label of the Couette input (default: Couette)")
    ap.add_argument("--reference", default="gravity flow",
                    help="label of the gravity flow the insets divide by (default: 'gravity flow')")
    ap.add_argument("--title", default=None, help="figure title")
    ap.add_argument("-o", "--output", required=True, help="output stem: writes STEM.png and STEM.pdf")
    a = ap.parse_args(argv)

    groups = [(es[0].label, es) for es in (pd.load_input(s) for s in a.inputs)]
    labels = [lab for lab, _ in groups]
    if a.reference not in labels:
        sys.exit(f"no input labelled '{a.reference}' (the reference of the insets); labels: {labels}")

    rows = len(a.friction)
    fig, ax = plt.subplots(rows, 2, figsize=(9.0, 3.6 * rows), squeeze=False)
    for r, mu_p in enumerate(a.friction):
        chosen = []
        for k, (lab, es) in enumerate(groups):
            e = pick(es, mu_p, a.g_star, lab == a.couette)
            if e is None:
                print(f"note: '{lab}' has no point at mu_p = {mu_p:g}, g* = {a.g_star:g}", file=sys.stderr)
                continue
            chosen.append((k, lab, e))
        ref = next((e for _, lab, e in chosen if lab == a.reference), None)
        for c, (name, ylabel, rlabel) in enumerate(FIELDS):
            axis = ax[r][c]
            inset = axis.inset_axes([0.57, 0.58, 0.4, 0.38]) if ref is not None else None
            for k, lab, e in chosen:
                y, m, s = e.profile(name)
                line, = axis.plot(y, m, color=COLOURS[k % len(COLOURS)], ls=STYLES[k % len(STYLES)], lw=1.2, label=lab)
                axis.fill_between(y, m - s, m + s, color=line.get_color(), alpha=0.2, lw=0)
                if inset is not None and lab not in (a.reference, a.couette):
                    yr, mr, sr = ref.profile(name)
                    mi = np.interp(yr, y, m, left=np.nan, right=np.nan)
                    si = np.interp(yr, y, s, left=np.nan, right=np.nan)
                    with np.errstate(divide="ignore", invalid="ignore"):
                        q = mi / mr
                        dq = np.abs(q) * np.hypot(si / mi, sr / mr)
                    ok = np.isfinite(q) & np.isfinite(dq)
                    inset.plot(yr[ok], q[ok], color=line.get_color(), ls=line.get_linestyle(), lw=1)
                    inset.fill_between(yr[ok], (q - dq)[ok], (q + dq)[ok], color=line.get_color(), alpha=0.2, lw=0)
            if inset is not None:
                inset.axhline(1, color="0.5", lw=0.7)
                inset.set_ylabel(rlabel, fontsize=7)
                inset.tick_params(labelsize=6)
            axis.set_xlabel(r"$y$ above the bottom wall $[\langle d\rangle]$")
            axis.set_ylabel(ylabel)
            axis.set_title(rf"$\mu_p = {mu_p:g}$, $g^* = {a.g_star:g}$", loc="left", fontsize=9)
            if c == 0:
                axis.legend(fontsize=7, loc="lower left")
    fig.suptitle(a.title or "Paper II: friction and granular temperature", fontsize=11)
    fig.tight_layout()
    pd.save(fig, a.output)


if __name__ == "__main__":
    main()
