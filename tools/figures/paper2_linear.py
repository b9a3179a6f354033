#!/usr/bin/python3
"""Paper II, Fig. 4.8: linear gravity (g*_max at the bottom wall, zero at the top).

Two panels for one particle friction mu_p:
  (a) psi_b(y) - psi_b^C(y) of every input against the Couette reference of
      the same mu_p (an iteration file's own reference when no --couette input
      is given; bin by bin, errors of the two in quadrature; an iteration
      input's own deviation, paired replica by replica), bands +-1 stderr;
  (b) the restoring force on a big disc F+_res,b(y) = F_b(y) / (m_b |g|_max):
      an Iterative-method input's final force profile with its error band
      (the replicas' spread through the update and the last round's change),
      a Test-force input's F*_b (1 - y/H) (restoring.kind = "test": F*_b from
      its scene, over the bulk), a Harmonic-method input's uniform force (its
      summary's time mean, band +-sd).
y is the bin centre in <d> above the bottom wall line.

Inputs are LABEL=FILE[:SELECTOR] (tools/figures/paper2_data.py): sweep, run or
iteration files. Example (the quick runs of cases/paper2/):

  /usr/bin/python3 tools/figures/paper2_linear.py --friction 0.4 \\
      "gravity flow=results/paper2/linear_gravity_quick.h5" \\
      IM=results/paper2/linear_iterate_quick.h5 \\
      Test=results/paper2/linear_test_quick.h5 \\
      HM=results/paper2/linear_harmonic_quick.h5 \\
      -o docs/figures/paper2/fig4_8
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", metavar="LABEL=FILE[:SELECTOR]",
                    help="labelled results files (sweep, run or iteration); SELECTOR: KEY=VALUE[,...] on scene keys")
    ap.add_argument("--friction", type=float, required=True, help="mu_p of the points to draw (contact.friction)")
    ap.add_argument("--couette", default=None,
                    help="label of a Couette reference input (default: the iteration input's own reference)")
    ap.add_argument("--title", default=None, help="figure title (default: from mu_p and g*_max)")
    ap.add_argument("-o", "--output", required=True, help="output stem: writes STEM.png and STEM.pdf")
    a = ap.parse_args(argv)

    fsel = pd.parse_selector(f"contact.friction={a.friction}")
    groups = []
    for spec in a.inputs:
        es = [e for e in pd.load_input(spec) if pd.matches(e, fsel)]
        if not es:
            sys.exit(f"input '{spec}': no point with mu_p = {a.friction}")
        if len(es) > 1:
            sys.exit(f"input '{spec}': {len(es)} points with mu_p = {a.friction}; select one with :KEY=VALUE")
        groups.append(es[0])
    for e in groups:
        if e.label != a.couette and e.get("gravity.kind") != "linear":
            sys.exit(f"input '{e.label}' ({e.source}) has gravity.kind = {e.get('gravity.kind')!r}, not linear")

    if a.couette is not None:
        ref = [e for e in groups if e.label == a.couette]
        if not ref:
            sys.exit(f"no input labelled '{a.couette}'; labels: {[e.label for e in groups]}")
        yc = ref[0].profiles["y"][0]
        psic, epsic = ref[0].profiles["psi_big"]
    else:
        own = [e for e in groups if e.couette]
        if not own:
            sys.exit("no Couette reference: give one with --couette LABEL, or an iteration file (it holds its own)")
        c = own[0].couette
        yc, psic, epsic = c["y"][0], c["psi_big"][0], np.nan_to_num(c["psi_big"][1])
    runs = [e for e in groups if e.label != a.couette]

    fig, (a_dpsi, a_f) = plt.subplots(1, 2, figsize=(10.0, 4.2))

    def band(axis, y, m, err, **kw):
        line, = axis.plot(y, m, **kw)
        axis.fill_between(y, m - err, m + err, color=line.get_color(), alpha=0.2, lw=0)
        return line

    a_dpsi.axhline(0, color="k", lw=0.8)
    a_f.axhline(0, color="k", lw=0.8)
    g_max = None
    for k, e in enumerate(runs):
        colour = f"C{k}"
        yd, dev, err = pd.deviation_from(e, yc, psic, epsic)
        band(a_dpsi, yd, dev, err, color=colour, lw=1.2, label=e.label)
        y = e.profiles["y"][0]
        g_max = pd.gravity_of(e)

        # (b) the force each kind of run applied
        kind = e.get("restoring.kind", "none")
        margin = float(e.get("sampling.wall_margin", 2.0))
        width = y[1] - y[0] if len(y) > 1 else 1.0
        gap = e.profiles["y"][0][-1] + 0.5 * width
        bulk = (y >= margin) & (y < gap - margin)
        if e.force:
            f = e.force
            lo, hi = f["bulk"]
            band(a_f, f["y"][lo:hi], f["F_reduced"][lo:hi], f["F_reduced_err"][lo:hi], color=colour, lw=1.4,
                 marker="o", ms=3, label=f"{e.label} (final force)")
        elif kind == "test":
            fstar = float(e.get("restoring.reduced_force"))
            a_f.plot(y[bulk], fstar * (1.0 - y[bulk] / gap), color=colour, lw=1.4, ls="--",
                     label=rf"{e.label}: $F^*_b(1 - y/H)$, $F^*_b$ = {fstar:.3g}")
        elif kind == "harmonic":
            m, _ = e.scalar("restoring_force_big_reduced")
            sd, _ = e.scalar("restoring_force_big_reduced_sd")
            if math.isfinite(m):
                sd = sd if math.isfinite(sd) else 0.0
                yb = y[bulk]
                band(a_f, yb, np.full_like(yb, m), np.full_like(yb, sd), color=colour, lw=1.2, ls=":",
                     label=f"{e.label} (uniform, mean $\\pm$ sd)")

    a_dpsi.set_xlabel(r"$y$ above the bottom wall $[\langle d\rangle]$")
    a_dpsi.set_ylabel(r"$\psi_b - \psi_b^C$")
    a_f.set_xlabel(r"$y$ above the bottom wall $[\langle d\rangle]$")
    a_f.set_ylabel(r"$F^\dagger_{\rm res,b} = F_b/(m_b|g|_{\max})$")
    a_dpsi.legend(fontsize=8)
    if len(a_f.lines) > 1:
        a_f.legend(fontsize=8)
    fig.suptitle(a.title or rf"linear gravity, $g^*_{{\max}}$ = {g_max:g}, $\mu_p$ = {a.friction:g}")
    fig.tight_layout()
    pd.save(fig, a.output)


if __name__ == "__main__":
    main()
