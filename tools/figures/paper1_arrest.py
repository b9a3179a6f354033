#!/usr/bin/python3
"""Paper I, Fig. 4.1: orientational arrest of ellipses under oscillatory shear.

    /usr/bin/python3 tools/figures/paper1_arrest.py results/paper1/arrest_quick.h5 [-o docs/figures/paper1/fig4_1]

Input: the results file of cases/paper1/arrest.toml (or arrest_quick.toml): a
sweep of ellipse points over contact.friction (0, 0.4) x preparation.kind
(random, presheared), each read from the point's resolved scene. Per point,
from /points/pNNNN/ensemble/ (docs/results-layout.md):

  timeseries/{strain, mean_abs_angle, s2, phi, z} and their _stderr: the
      replicas' mean on a grid of accumulated strain Gamma;
  fits/{mean_abs_angle, s2, phi, z}: X(Gamma) = X_inf + (X0 - X_inf) exp(-(Gamma - Gamma_0)/Gamma_X)
      from Gamma_0 = fit_from_strain on, with the verdict: detectable = 1 ("relaxes") or 0 ("no detectable
      relaxation: <reason>", values NaN).

Drawn: four panels against Gamma, <|theta|> (the acute angle of the major axis
to y-hat, deg), S2, phi and Z; one curve per (friction: colour) x
(preparation: solid random, dashed presheared). Lines are the means over
consecutive drive periods (4 gamma_0 of accumulated strain; the samples
oscillate within a period: --samples draws them too, faint), the band +-1
ensemble stderr; dotted, the
fitted relaxation where it is detectable. Each legend gives Gamma_X +- its
error (the larger of covariance and bootstrap) or "no detectable relaxation".
The title says "quick" for a sweep named *_quick.

Printed: per point and series, the first and last period mean and the fit's
verdict (with Gamma_X when it relaxes).

Writes OUT.png and OUT.pdf (default docs/figures/paper1/fig4_1).
"""
import argparse
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import paper1_data as pd  # noqa: E402
from plot_arrest import per_period, period_means  # noqa: E402  (tools/, on the path via paper1_data)

PROG = "paper1_arrest"
SERIES = (("mean_abs_angle", r"$\langle|\theta|\rangle$ (deg)", "<|theta|>"), ("s2", r"$S_2$", "S2"),
          ("phi", r"$\phi$", "phi"), ("z", r"$Z$", "Z"))
STYLE = {"random": "-", "presheared": "--"}
COLOUR = {0.0: "C0", 0.4: "C3"}


def as_row(p, key):
    """The point's series in the form plot_arrest's per_period/period_means take."""
    ts = p.timeseries
    return {"G": ts["strain"], key: ts[key], key + "_err": ts.get(key + "_stderr", np.full_like(ts[key], np.nan)),
            "amplitude": p.amplitude}


def verdict_text(fit):
    if fit["detectable"]:
        return rf"$\Gamma_X$ = {pd.pm(fit['G_X'], fit['dG_X'])}"
    return "no detectable relaxation"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", help="results of cases/paper1/arrest[_quick].toml")
    ap.add_argument("-o", "--output", default=pd.default_stem("fig4_1"),
                    help="output basename: writes OUT.png and OUT.pdf (default docs/figures/paper1/fig4_1)")
    ap.add_argument("--samples", action="store_true",
                    help="also draw every sample (faint; the oscillation within periods; a larger PNG)")
    args = ap.parse_args(argv)

    with pd.open_sweep(args.file) as f:
        name = pd.sweep_name(f)
        commit = pd.sweep_commit(f)
        points = pd.read_points(f, args.file, timeseries=True, fits=True, series=[s for s, _, _ in SERIES])
    points = [p for p in points if p.get("sizes.shape") == "ellipse"] or points
    for p in points:
        missing = [k for k, _, _ in SERIES if k not in p.timeseries] + (["strain"] if "strain" not in p.timeseries
                                                                         else [])
        if missing:
            raise pd.InputError(f"{args.file}: /points/{p.name}/ensemble/timeseries lacks {', '.join(missing)}")
    points.sort(key=lambda p: (p.friction, p.prep != "random"))

    reps = sorted({p.replicas_ok for p in points})
    drives = sorted({(p.J, p.amplitude) for p in points})
    print(f"{name} ({args.file}, rheo2d {commit}; replicas per point: {', '.join(map(str, reps))})")
    print("first/last: means over the first and the last drive period; Gamma_X: error = max(covariance, bootstrap)")
    print(f"{'point':>5} {'mu_p':>4} {'prep':>10} {'series':>9} {'first':>8} {'last':>8}  verdict")
    for p in points:
        for key, _, short in SERIES:
            (a, _), (b, _) = period_means(as_row(p, key), key)
            fit = p.fits[key]
            v = (f"relaxes, Gamma_X = {pd.pm(fit['G_X'], fit['dG_X'])}, X_inf = {pd.pm(fit['X_inf'], fit['dX_inf'], '{:.4g}')}"
                 if fit["detectable"] else fit["verdict"])
            print(f"{p.index:5d} {p.friction:4.2g} {p.prep:>10} {short:>9} {a:8.4g} {b:8.4g}  {v}")

    fig = Figure(figsize=(8.6, 6.4), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for k, (ax, (key, label, _)) in enumerate(zip(axes, SERIES)):
        for p in points:
            c = COLOUR.get(p.friction, f"C{2 + sorted({q.friction for q in points}).index(p.friction)}")
            ls = STYLE.get(p.prep, ":")
            r = as_row(p, key)
            ok = np.isfinite(r[key])
            if args.samples:
                ax.plot(r["G"][ok], r[key][ok], "-", color=c, lw=0.3, alpha=0.25, rasterized=True)
            Gp, yp, ep = per_period(r, key)
            fit = p.fits[key]
            ax.plot(Gp, yp, ls, color=c, lw=1.3,
                    label=rf"$\mu_p={p.friction:g}$, {p.prep}: {verdict_text(fit)}")
            if np.isfinite(ep).any():
                ax.fill_between(Gp, yp - np.nan_to_num(ep), yp + np.nan_to_num(ep), color=c, alpha=0.2, lw=0)
            if fit["detectable"]:
                G = r["G"][np.isfinite(r["G"])]
                ax.plot(G, pd.relax_curve(fit, G), ":", color="k", lw=1.0)
        ax.set_ylabel(label)
        ax.set_title(f"({'abcd'[k]})", loc="left", fontsize=9)
        ax.legend(fontsize=5.5, loc="best", framealpha=0.8, handlelength=2.2)
        ax.tick_params(labelsize=8)
    for ax in axes[2:]:
        ax.set_xlabel(r"accumulated strain $\Gamma$")
    drive = "; ".join(f"$J'={J:g}$, $\\gamma_0={a:g}$" for J, a in drives)
    fig.suptitle(f"Fig. 4.1{pd.quick_tag(name)}: orientational arrest, {drive} ({name}, {'/'.join(map(str, reps))} "
                 f"replicas)\nlines: period means (band: stderr){', faint: samples' if args.samples else ''}, "
                 f"dotted: detectable relaxation fits",
                 fontsize=8.5)
    pd.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(pd.run(PROG, main))
