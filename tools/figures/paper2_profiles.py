#!/usr/bin/python3
"""Paper II, Figs. 4.5 (mu_p = 0) and 4.6 (mu_p = 0.4): segregation profiles and the restoring force.

Four panels for one particle friction mu_p:
  (a) phi_tot(y), (b) psi_b(y), (c) psi_b(y) - psi_b^C(y), the departure from
  the Couette reference of the same mu_p (bin by bin: the bins are fractions
  of each run's own gap, so the wall layers line up; interpolated only when
  the grids differ; the two ensemble standard errors added in quadrature; an
  iteration input's own deviation, paired replica by replica), and (d) the reduced
  restoring force on a big disc F*_res,b = F_b / (m_b |g|) against g* (linear
  gravity: F+_res,b = F_b / (m_b |g|_max) against g*_max): the
  time mean over the sampling window with its standard deviation
  (`restoring_force_big_reduced` and `_sd` of the summary, averaged over the
  replicas), for every input that has a restoring force.
y is the bin centre in <d> above the bottom wall line; bands are +-1 stderr.

Inputs are LABEL=FILE[:SELECTOR] (tools/figures/paper2_data.py): one of them is
the Couette reference (--couette names its label); every other one is drawn
for each of its g* (colour) in its own line style. Example (the quick sweeps
of cases/paper2/):

  /usr/bin/python3 tools/figures/paper2_profiles.py --friction 0 \\
      Couette=results/paper2/couette_quick.h5 \\
      "gravity flow=results/paper2/gravity_quick.h5" \\
      HM=results/paper2/harmonic_quick.h5 \\
      -o docs/figures/paper2/fig4_5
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", metavar="LABEL=FILE[:SELECTOR]",
                    help="labelled results files (sweep or run); SELECTOR: KEY=VALUE[,KEY=VALUE...] on scene keys")
    ap.add_argument("--friction", type=float, required=True, help="mu_p of the points to draw (contact.friction)")
    ap.add_argument("--couette", default="Couette", help="label of the Couette reference input (default: Couette)")
    ap.add_argument("--g-star", type=float, nargs="*", default=None,
                    help="draw the profiles of these g* only (default: every g* found); panel (d) shows all")
    ap.add_argument("--title", default=None, help="figure title (default: from mu_p)")
    ap.add_argument("-o", "--output", required=True, help="output stem: writes STEM.png and STEM.pdf")
    a = ap.parse_args(argv)

    fsel = f"contact.friction={a.friction}"
    groups = []   # (label, [entries])
    for spec in a.inputs:
        es = [e for e in pd.load_input(spec) if pd.matches(e, pd.parse_selector(fsel))]
        if not es:
            sys.exit(f"input '{spec}': no point with mu_p = {a.friction}")
        groups.append((es[0].label, es))
    ref = [es for lab, es in groups if lab == a.couette]
    if not ref:
        sys.exit(f"no input labelled '{a.couette}' (the Couette reference); labels: {[g[0] for g in groups]}")
    couette = ref[0][0]
    others = [(lab, es) for lab, es in groups if lab != a.couette]

    gs_all = sorted({pd.gravity_of(e) for _, es in others for e in es})
    gs_draw = gs_all if a.g_star is None else [g for g in gs_all if any(math.isclose(g, x, rel_tol=1e-6) for x in a.g_star)]
    cmap = plt.get_cmap("viridis")
    colour = {g: cmap(0.15 + 0.7 * k / max(1, len(gs_all) - 1)) for k, g in enumerate(gs_all)}

    fig, ax = plt.subplots(2, 2, figsize=(9.0, 7.2))
    (a_phi, a_psi), (a_dpsi, a_f) = ax

    def band(axis, y, m, e, **kw):
        line, = axis.plot(y, m, **kw)
        axis.fill_between(y, m - e, m + e, color=line.get_color(), alpha=0.2, lw=0)

    yc, phic, ephic = couette.profile("phi")
    _, psic, epsic = couette.profile("psi_big")
    band(a_phi, yc, phic, ephic, color="k", lw=1.2, label=f"{a.couette}")
    band(a_psi, yc, psic, epsic, color="k", lw=1.2, label=f"{a.couette}")
    a_dpsi.axhline(0, color="k", lw=0.8)

    for k, (lab, es) in enumerate(others):
        ls = STYLES[k % len(STYLES)]
        for e in sorted(es, key=pd.gravity_of):
            g = pd.gravity_of(e)
            if g not in gs_draw:
                continue
            kind = e.get("gravity.kind", "none")
            name = f"{lab}, g*{'max' if kind == 'linear' else ''} = {g:g}"
            y, phi, ephi = e.profile("phi")
            _, psi, epsi = e.profile("psi_big")
            band(a_phi, y, phi, ephi, color=colour[g], ls=ls, lw=1.2, label=name)
            band(a_psi, y, psi, epsi, color=colour[g], ls=ls, lw=1.2, label=name)
            yc_all = couette.profiles["y"][0]
            psic_all, epsic_all = couette.profiles["psi_big"]
            yd, dev, err = pd.deviation_from(e, yc_all, psic_all, epsic_all)
            band(a_dpsi, yd, dev, err, color=colour[g], ls=ls, lw=1.2, label=name)

    # (d): F*_res,b against g*, mean +- sd over the window
    drew = False
    for k, (lab, es) in enumerate(others):
        pts = []
        for e in es:
            m, _ = e.scalar("restoring_force_big_reduced")
            sd, _ = e.scalar("restoring_force_big_reduced_sd")
            if math.isfinite(m):
                pts.append((pd.gravity_of(e), m, sd if math.isfinite(sd) else 0.0))
        if not pts:
            continue
        pts.sort()
        g, m, sd = map(np.array, zip(*pts))
        line, = a_f.plot(g, m, marker="os^v"[k % 4], ls=STYLES[k % len(STYLES)], label=lab)
        a_f.fill_between(g, m - sd, m + sd, color=line.get_color(), alpha=0.2, lw=0)
        drew = True
    no_force = [lab for lab, es in groups if not any(math.isfinite(e.scalar("restoring_force_big_reduced")[0]) for e in es)]
    if no_force:
        a_f.axhline(0, color="0.5", lw=0.8, label=", ".join(no_force) + ": no force")
    if not drew:
        a_f.text(0.5, 0.5, "no input with a restoring force", transform=a_f.transAxes, ha="center")
    a_f.set_xlim(left=0)

    # the wall bins (half-filled by the walls' rows) would squash the bulk: the
    # phi axis spans the bins one <d> or more from each wall line
    inner = [v for _, es in groups for e in es
             for y, v in zip(*e.profile("phi")[:2]) if 1.0 <= y <= e.profiles["y"][0][-1] - 0.5]
    if inner:
        a_phi.set_ylim(min(inner) - 0.03, max(inner) + 0.02)
    a_phi.set_ylabel(r"$\phi_{\rm tot}$")
    a_psi.set_ylabel(r"$\psi_b$")
    a_dpsi.set_ylabel(r"$\psi_b - \psi_b^C$")
    for axis in (a_phi, a_psi, a_dpsi):
        axis.set_xlabel(r"$y$ above the bottom wall $[\langle d\rangle]$")
    a_f.set_xlabel(r"$g^*$")
    kinds = {e.get("gravity.kind") for _, es in others for e in es}
    if kinds == {"linear"}:   # F+ = F_b/(m_b |g|_max), |g| at the bottom wall
        a_f.set_ylabel(r"$F^\dagger_{\rm res,b} = F_b/(m_b|g|_{\max})$ (mean $\pm$ sd)")
        a_f.set_xlabel(r"$g^*_{\max}$")
    else:
        a_f.set_ylabel(r"$F^*_{\rm res,b} = F_b/(m_b|g|)$ (mean $\pm$ sd)")
    a_phi.legend(fontsize=6.5, loc="lower center")
    a_f.legend(fontsize=7)
    for axis, t in zip((a_phi, a_psi, a_dpsi, a_f), "abcd"):
        axis.set_title(f"({t})", loc="left", fontsize=9)
    fig.suptitle(a.title or rf"Paper II profiles, $\mu_p = {a.friction:g}$", fontsize=11)
    fig.tight_layout()
    pd.save(fig, a.output)


if __name__ == "__main__":
    main()
