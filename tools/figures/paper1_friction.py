#!/usr/bin/python3
"""Paper I, Fig. 4.2: divergence of the orientational relaxation strain as the friction vanishes.

    /usr/bin/python3 tools/figures/paper1_friction.py results/paper1/friction_quick.h5 [-o docs/figures/paper1/fig4_2]

Input: the results file of cases/paper1/friction.toml (or friction_quick.toml),
whose [[fit]] table "gamma_s2_vs_friction" the sweep fitted into
/fits/gamma_s2_vs_friction (docs/results-layout.md): per group of points (one
per J', drive.viscous_number, read from the group's label) the relaxation
strain of S2 of each point (quantity fits.s2.G_X) against mu_p
(contact.friction), normalised by its value at the largest used mu_p
(normalise = "largest_axis_value": datasets y, y_stderr; attribute reference:
the value at the largest *used* mu_p, which the legend names),
and the fit y = a mu_p^(-beta) + c (attributes values, errors, converged,
message).

Drawn, on log-log axes: per group, Gamma_S2 / Gamma_S2(mu_max) +- y_stderr of
the used points; the fitted curve where the group's fit converged; the
points excluded because their relaxation was not detectable within the run
("... exceeds the strain the fit spans") as upward arrows from the lower bound
fitted strain / reference (the point's ensemble/fits/s2 attributes
fit_to_strain - fit_from_strain); open symbols. The groups' markers are dodged by a few
per cent in mu_p so they do not hide each other. Points excluded for another reason (an error above the
value, no amplitude, no convergence) are only listed in the print-out. A
group without a reference (no used point) is drawn un-normalised, in units
of Gamma, and labelled so. The title says "quick" for a sweep named *_quick
and says so when no group has a usable fit.

Printed: per group the fit a, beta, c +- errors (chi2/dof, the reference) or
the fit's failure message, the used points and the excluded points with
their reasons.

Writes OUT.png and OUT.pdf (default docs/figures/paper1/fig4_2).
"""
import argparse
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import paper1_data as pd  # noqa: E402

PROG = "paper1_friction"
FIT = "gamma_s2_vs_friction"
MARKERS = "osD^v<>P*X"
BEYOND = re.compile(r"exceeds the (?:strain the fit spans,|simulated strain)\s+([-+0-9.eE]+)")


def beyond_run(reason):
    """Whether an exclusion is a relaxation beyond the run (a lower bound)."""
    return "no detectable relaxation" in reason and BEYOND.search(reason) is not None


def fitted_strain(f, point, series, reason):
    """The strain the point's fit spans: its fit's attributes, else the number in the reason."""
    key = f"points/p{point:04d}/ensemble/fits/{series}"
    if key in f:
        v = pd.relaxation_fit(f[key])["fitted_strain"]
        if np.isfinite(v):
            return v
    m = BEYOND.search(reason)
    return float(m.group(1)) if m else math.nan


def group_label(grp):
    J = grp["by"].get("drive.viscous_number")
    if isinstance(J, float):
        return rf"$J'={J:g}$"
    return grp["label"] or grp["name"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", help="results of cases/paper1/friction[_quick].toml")
    ap.add_argument("-o", "--output", default=pd.default_stem("fig4_2"),
                    help="output basename: writes OUT.png and OUT.pdf (default docs/figures/paper1/fig4_2)")
    ap.add_argument("--fit", default=FIT, help=f"the /fits group to draw (default {FIT})")
    args = ap.parse_args(argv)

    with pd.open_sweep(args.file) as f:
        name = pd.sweep_name(f)
        commit = pd.sweep_commit(f)
        fit = pd.cross_fit(f, args.file, args.fit)
        attrs = fit["attrs"]
        quantity = str(attrs.get("quantity", ""))
        series = quantity.split(".")[1] if quantity.startswith("fits.") else "s2"
        for grp in fit["groups"]:
            grp["strain"] = [fitted_strain(f, int(p), series, r) if beyond_run(r) else math.nan
                             for p, r in zip(grp["point"], grp["excluded"])]
    normalised = str(attrs.get("normalise", "none")) == "largest_axis_value"
    params = attrs["parameters"]

    print(f"{name} ({args.file}, rheo2d {commit})")
    print(f"/fits/{args.fit}: {quantity} against {attrs.get('axis', '?')}, model {attrs.get('model', '?')}, "
          f"normalise {attrs.get('normalise', '?')}, group_by {attrs.get('group_by', '?')}")

    fig = Figure(figsize=(5.6, 4.4), layout="constrained")
    ax = fig.subplots()
    usable = 0
    ys = []
    for k, grp in enumerate(fit["groups"]):
        c, m = f"C{k}", MARKERS[k % len(MARKERS)]
        ref, dref = grp["reference"], grp["reference_stderr"]
        has_ref = normalised and np.isfinite(ref) and ref > 0
        scale = ref if has_ref else 1.0
        ref_mu = float(grp["x"][grp["used"]].max()) if grp["used"].any() else math.nan
        label = group_label(grp) + (rf" (ref. $\mu_p={ref_mu:g}$)" if has_ref else
                                    r" (no reference: $\Gamma_{S_2}$ itself)" if normalised else "")
        where = f" at mu_p = {ref_mu:g}, the largest used" if has_ref else ""
        print(f"group {grp['name']}: {grp['label']}")
        if grp["ok"]:
            usable += 1
            vals = ", ".join(f"{n} = {pd.pm(v, e)}" for n, v, e in zip(params, grp["values"], grp["errors"]))
            dof = grp["dof"]
            print(f"  fit: {vals}; chi2/dof = {grp['chi2']:.3g}/{dof} ({'weighted' if grp['weighted'] else 'unweighted'})"
                  + (f"; reference Gamma_S2 = {pd.pm(ref, dref)}{where}" if normalised else ""))
        else:
            print(f"  no fit: {grp['message']}"
                  + (f"; reference Gamma_S2 = {pd.pm(ref, dref)}{where}" if normalised else ""))
        used = grp["used"] & np.isfinite(grp["y"])
        x, y, dy = grp["x"][used], grp["y"][used], grp["y_stderr"][used]
        dodge = 1.0 + 0.04 * (k - (len(fit["groups"]) - 1) / 2)  # markers of the groups side by side
        if not has_ref and normalised:  # nothing to normalise by: the values themselves
            y, dy = grp["value"][used], grp["value_stderr"][used]
        for p, xi, v, dv, yi, dyi in zip(grp["point"][used], x, grp["value"][used], grp["value_stderr"][used], y, dy):
            print(f"  used     p{p:04d} mu_p = {xi:<5g} Gamma_S2 = {pd.pm(v, dv)}"
                  + (f"  normalised {pd.pm(yi, dyi)}" if has_ref else ""))
        if x.size:
            ax.errorbar(x * dodge, y, yerr=np.nan_to_num(dy), fmt=m, color=c, ms=5, capsize=2, label=label)
            ys += list(y[y > 0])
            label = None
        if grp["ok"] and x.size:
            a, beta, cc = (pd.group_param(grp, attrs, n)[0] for n in ("a", "beta", "c"))
            lo = min(grp["x"][grp["x"] > 0].min(), x.min())
            xx = np.geomspace(lo, grp["x"].max(), 100)
            yy = pd.power_law(xx, a, beta, cc)
            ok = yy > 0
            ax.plot(xx[ok], yy[ok], "-", color=c, lw=1,
                    label=group_label(grp) + rf" fit: $\beta = {pd.pm(beta, pd.group_param(grp, attrs, 'beta')[1])}$".replace("±", r"\pm"))
        for p, xi, reason, G in zip(grp["point"], grp["x"], grp["excluded"], grp["strain"]):
            if not reason:
                continue
            if np.isfinite(G) and xi > 0:
                lb = G / scale
                print(f"  excluded p{p:04d} mu_p = {xi:<5g} lower bound {lb:.3g} (fitted strain {G:.3g}"
                      + (f" / reference {ref:.3g}" if has_ref else "") + f"): {reason}")
                ax.plot(xi * dodge, lb, m, color=c, mfc="none", ms=5, label=label)
                ax.annotate("", xy=(xi * dodge, lb * 2.2), xytext=(xi * dodge, lb),
                            arrowprops=dict(arrowstyle="->", color=c, lw=1))
                ys += [lb, lb * 2.2]
                label = None
            else:
                print(f"  excluded p{p:04d} mu_p = {xi:<5g} (not drawn): {reason}")
    if ys:
        ax.set_ylim(min(ys) / 2, max(ys) * 2)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"particle friction $\mu_p$")
    ax.set_ylabel(r"$\Gamma_{S_2}/\Gamma_{S_2}(\mu_{\max})$, $\mu_{\max}$: largest used $\mu_p$" if normalised
                  else r"$\Gamma_{S_2}$", fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="best")
    else:
        ax.text(0.5, 0.5, "nothing to draw: no used point and no lower bound", transform=ax.transAxes,
                ha="center", fontsize=8)
    pd.plain_log_ticks(ax)
    status = "" if usable else "\nno group has a usable fit (see the print-out): points and lower bounds only"
    ax.set_title(f"Fig. 4.2{pd.quick_tag(name)}: relaxation strain of $S_2$ against $\\mu_p$\n"
                 f"fit $a\\mu_p^{{-\\beta}}+c$; arrows: beyond the run ({name}){status}", fontsize=8)
    pd.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(pd.run(PROG, main))
