#!/usr/bin/python3
"""Orientational arrest of ellipses under oscillatory shear (Paper I): S2,
the mean angle of the major axes to y-hat, phi and Z against the accumulated strain for every point of a
rheo2d ellipse sweep, with their relaxation fits, P(theta) at the first and
last sample, and the relaxation strain of S2 against the friction.

    /usr/bin/python3 tools/plot_arrest.py [results/paper1/arrest.h5] [-o figure.png]

Input: a sweep results file (docs/results-layout.md) such as the one of
cases/paper1/arrest.toml: ellipse points differing in
contact.friction and preparation.kind (random / presheared). Per point, from
/points/pNNNN/ensemble/ (docs/sweep-reference.md):

  timeseries/{strain, s2, mean_abs_angle, phi, z} and their _stderr: the
      replicas' mean on a grid of accumulated strain Gamma (4 gamma_0 per period; the
      samples oscillate within a period, so start and end values here are
      means over the first and the last period);
  fits/{s2, mean_abs_angle, phi, z}: X(Gamma) = X_inf + (X0 - X_inf) exp(-(Gamma - Gamma_0)/Gamma_X)
      for Gamma >= Gamma_0 (attribute fit_from_strain; 0 when absent) (attributes parameters,
      values, errors, converged, message);
  orientation/{bin_edges, first, last}: P(theta) of the folded angle of the
      major axis to y-hat, in 1/deg.

The angle plotted is mean_abs_angle, <|theta'|>: the mean over the flowing
ellipses of the acute angle of the major axis to y-hat (arccos |e . y-hat|,
0 ... 90 degrees; 45 isotropic, 90 along the flow). It needs sweep format 2:
format 1's mean_angle averaged the angles folded into (-90, 90], which cancels
to ~0 for axes near the flow direction (the arrested states), and is refused.

The friction and the preparation are read from each point's resolved scene.

With four or more frictions mu_p > 0 whose S2 relaxed (a friction sweep such
as cases/paper1/friction.toml), Paper I's divergence
Gamma_S2 / Gamma_S2(mu_max) = a mu_p^(-beta) + c is fitted (curve_fit,
weighted by the Gamma_S2 errors) and drawn on log axes.

Printed: per point S2 and <|theta'|> at the first and last sample, the
fitted Gamma_S2 with its error (or why the fit did not converge), and the
checks of PHYSICS.md's expectation: frictional ellipses relax from both
preparations to one state (their last-period means agree within 3 combined
errors: met by the end of the run; their fitted S2_inf, phi_inf agree within the
combined errors, 3 sigma; a fit parameter's error is the larger of its
covariance and bootstrap errors), frictionless ones stay arrested (S2 over
the last period within 3 standard errors of the first; with one replica the
error of a period's mean is the spread of its samples). Whether a relaxation
is seen is the fit's stored verdict (attribute detectable, with the reason in
verdict; values and errors are NaN otherwise, so no number is reported); in
sweep files of format 2, which lack it, none is seen where the fit did not
converge, puts Gamma_S2 beyond the run, or S2 did not change from the first
to the last period. Either way drawn as arrows at the run's length in
the Gamma_S2 panel, and fitted curves are drawn only for relaxations seen
(format 2: converged fits).
"""
import argparse
import math
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
sys.dont_write_bytecode = True  # no __pycache__ in tools/ for the import below
from plot_mu_of_j import (InputError, _text, default_output, load_sweep, read_table,  # noqa: E402
                          scene_value)

SERIES = (("s2", r"$S_2$"), ("mean_abs_angle", r"$\langle|\theta_{e\hat y}|\rangle$ (deg)"),
          ("phi", r"$\phi$"), ("z", r"$Z$"))
# The first sweep format with mean_abs_angle (version 1 has mean_angle, the folded mean).
ANGLE_FORMAT_VERSION = 2
STYLE = {"random": "-", "presheared": "--"}


def relax(fit, G):
    """The fit from its start G_0 on (NaN before: the fit says nothing there)."""
    X_inf, X0, G_X, G0 = fit["X_inf"], fit["X0"], fit["G_X"], fit.get("fit_from_strain", 0.0)
    G = np.asarray(G, dtype=float)
    inside = G >= G0 - 1e-9
    out = np.full(G.shape, np.nan)
    out[inside] = X_inf + (X0 - X_inf) * np.exp(-(G[inside] - G0) / G_X)
    return out


def read_fit(group):
    a = group.attrs
    names = [_text(n) for n in a["parameters"]]
    values = np.asarray(a["values"], dtype=float)
    errors = np.asarray(a["errors"], dtype=float)
    out = {n: v for n, v in zip(names, values)}
    out.update({"d" + n: e for n, e in zip(names, errors)})
    if "bootstrap_errors" in a:
        out.update({"b" + n: e for n, e in zip(names, np.asarray(a["bootstrap_errors"], dtype=float))})
    out["converged"] = bool(int(a["converged"]))
    out["message"] = _text(a["message"]) if "message" in a else ""
    # Files with the detectability verdict: values and errors are NaN unless
    # detectable = 1, so no relaxation number is reported otherwise; the raw
    # optimiser result (fit_values) is for diagnosis and is not needed here.
    # Files without it: every converged fit counts (relaxation_seen judges).
    if "detectable" in a:
        out["detectable"] = bool(int(a["detectable"]))
        out["verdict"] = _text(a["verdict"]) if "verdict" in a else ""
    out["usable"] = out["converged"] and out.get("detectable", True)
    out["fit_from_strain"] = float(a["fit_from_strain"]) if "fit_from_strain" in a else 0.0
    return out


def collect(path, f):
    version = int(f.attrs.get("rheo2d_format_version", 0))
    if version < ANGLE_FORMAT_VERSION:
        raise InputError(f"{path}: sweep format version {version}: its angle series is mean_angle, the mean of "
                         f"the angles folded into (-90, 90] (biased towards 0 for axes near the flow direction); "
                         f"this script plots mean_abs_angle (format {ANGLE_FORMAT_VERSION}): run the sweep again")
    cols = read_table(f, path, required=("phi",), optional=("replicas_ok",))
    points = []
    for i, scene in enumerate(cols["scene"]):
        point = int(cols["point"][i])
        if scene_value(scene, "sizes.shape", "disc") != "ellipse":
            continue
        if "replicas_ok" in cols and cols["replicas_ok"][i] < 1:
            print(f"plot_arrest: point {point}: no completed replica, left out", file=sys.stderr)
            continue
        base = f"points/p{point:04d}/ensemble"
        try:
            g = f[base]
            ts = g["timeseries"]
            row = dict(point=point, mu_p=float(scene_value(scene, "contact.friction", float("nan"))),
                       prep=str(scene_value(scene, "preparation.kind", "random")),
                       amplitude=float(scene_value(scene, "drive.amplitude", float("nan"))),
                       J=float(scene_value(scene, "drive.viscous_number", float("nan"))),
                       G=np.asarray(ts["strain"][()], dtype=float))
            for key, _ in SERIES:
                row[key] = np.asarray(ts[key][()], dtype=float)
                row[key + "_err"] = np.asarray(ts[key + "_stderr"][()], dtype=float)
                row["fit_" + key] = read_fit(g["fits"][key])
            o = g["orientation"]
            row["edges"] = np.asarray(o["bin_edges"][()], dtype=float)
            row["first"] = np.asarray(o["first"][()], dtype=float)
            row["last"] = np.asarray(o["last"][()], dtype=float)
        except KeyError as e:
            raise InputError(f"{path}: point {point} lacks {base}/... ({e}); an ellipse sweep "
                             f"written before the orientation analysis, or not finished?") from None
        points.append(row)
    if not points:
        raise InputError(f"{path}: no ellipse points (sizes.shape = \"ellipse\") with a completed replica")
    return points


def period_means(r, key):
    """The series' mean over its first and over its last period (accumulated
    strain 4 gamma_0 each; the samples oscillate within a period), with
    standard errors from the ensemble stderr of the samples in it."""
    G, x, e = r["G"], r[key], r[key + "_err"]
    period = 4 * r["amplitude"] if r["amplitude"] > 0 else (G[-1] - G[0]) / 10
    out = []
    for window in (G <= G[0] + period, G >= G[-1] - period):
        ok = window & np.isfinite(x)
        if not ok.any():
            out.append((math.nan, math.nan))
            continue
        err = e[ok][np.isfinite(e[ok])]
        # samples within a period are correlated: the period mean is as
        # uncertain as a typical sample, not sqrt(n) better. One replica has
        # no ensemble error: then the samples' own spread over the period.
        spread = float(np.std(x[ok])) if ok.sum() > 1 else math.nan
        out.append((float(np.mean(x[ok])), float(np.median(err)) if err.size else spread))
    return out


def per_period(r, key):
    """Means over consecutive periods (accumulated strain 4 gamma_0 each) at
    the periods' mid strains, with the mean ensemble stderr of their samples."""
    G, x, e = r["G"], r[key], r[key + "_err"]
    period = 4 * r["amplitude"] if r["amplitude"] > 0 else (G[-1] - G[0]) / 50
    k = np.floor((G - G[0]) / period).astype(int)
    mids, means, errs = [], [], []
    for p in np.unique(k):
        m = (k == p) & np.isfinite(x)
        if m.sum() == 0:
            continue
        mids.append(G[0] + (p + 0.5) * period)
        means.append(np.mean(x[m]))
        errs.append(np.nanmean(e[m]) if np.isfinite(e[m]).any() else np.nan)
    return np.array(mids), np.array(means), np.array(errs)


def changed(r, key):
    """Whether the first and last period means differ by more than 3 combined
    standard errors: the change (last - first) and the verdict."""
    (a, da), (b, db) = period_means(r, key)
    sig = math.hypot(da, db) if np.isfinite(da) and np.isfinite(db) else 0.0
    return b - a, abs(b - a) > 3 * sig


def relaxation_seen(r, key="s2"):
    """The fit's stored verdict (attribute detectable) when the file has it;
    else a fitted relaxation strain inside the run, of a series that changed."""
    fit = r["fit_" + key]
    if "detectable" in fit:
        return fit["detectable"]
    return (fit["converged"] and np.isfinite(fit["G_X"]) and fit["G_X"] < r["G"][-1]
            and changed(r, key)[1])


def fit_error(fit, name):
    """The larger of the covariance and the bootstrap error: the samples of a
    series are correlated, so the covariance alone is too small."""
    return max(fit["d" + name], fit.get("b" + name, 0.0))


def checks(points):
    """PHYSICS.md's expectation as printed verdicts."""
    lines = []
    by_mu = {}
    for r in points:
        by_mu.setdefault(r["mu_p"], {})[r["prep"]] = r
    for mu_p, preps in sorted(by_mu.items()):
        if mu_p > 0 and {"random", "presheared"} <= preps.keys():
            a, b = preps["random"], preps["presheared"]
            for key in ("s2", "phi"):
                (_, _), (la, dla) = period_means(a, key)
                (_, _), (lb, dlb) = period_means(b, key)
                sig = math.hypot(dla, dlb)
                lines.append(f"mu_p = {mu_p:g}: {key} over the last period: random {la:.4f} ± {dla:.4f}, presheared "
                             f"{lb:.4f} ± {dlb:.4f}: {'met' if abs(la - lb) <= 3 * sig else 'NOT met'}")
                fa, fb = a["fit_" + key], b["fit_" + key]
                if not (fa["usable"] and fb["usable"]):
                    bad = fa if not fa["usable"] else fb
                    lines.append(f"mu_p = {mu_p:g}: {key}: no relaxation fit ({bad.get('verdict') or bad['message']})")
                    continue
                diff = abs(fa["X_inf"] - fb["X_inf"])
                ea, eb = fit_error(fa, "X_inf"), fit_error(fb, "X_inf")
                sig = math.hypot(ea, eb)
                verdict = "one state" if diff <= 3 * sig else "DIFFERENT states"
                lines.append(f"mu_p = {mu_p:g}: {key}_inf random {fa['X_inf']:.4f} ± {ea:.4f}, "
                             f"presheared {fb['X_inf']:.4f} ± {eb:.4f}: {verdict} "
                             f"(|diff| = {diff / sig if sig > 0 else math.inf:.1f} sigma)")
        if mu_p == 0:
            for prep, r in sorted(preps.items()):
                (s0, ds0), (s1, ds1) = period_means(r, "s2")
                change, moved = changed(r, "s2")
                lines.append(f"mu_p = 0, {prep}: S2 over the first period {s0:.3f} ± {ds0:.3f}, the last "
                             f"{s1:.3f} ± {ds1:.3f}: {'RELAXES' if moved else 'arrested'} "
                             f"(change {change:+.3f})")
    return lines


def fit_divergence(points):
    """Paper I's Gamma_S2(mu_p) / Gamma_S2(mu_max) = a mu_p^(-beta) + c over
    the points with mu_p > 0 whose S2 relaxed in the run (scipy curve_fit,
    weighted by the Gamma_S2 errors). None with fewer than 4 distinct
    frictions (3 parameters and something left to judge them by)."""
    from scipy.optimize import curve_fit

    rows = [(r["mu_p"], r["fit_s2"]["G_X"], fit_error(r["fit_s2"], "G_X"))
            for r in points if r["mu_p"] > 0 and relaxation_seen(r)]
    if len({m for m, _, _ in rows}) < 4:
        return None
    mu, G, dG = (np.array(c, dtype=float) for c in zip(*rows))
    ref = np.mean(G[mu == mu.max()])
    y, dy = G / ref, dG / ref
    model = lambda m, a, beta, c: a * m ** (-beta) + c  # noqa: E731
    weighted = bool(np.all(np.isfinite(dy)) and np.all(dy > 0))
    try:
        values, cov = curve_fit(model, mu, y, p0=(0.1, 1.0, 0.9), sigma=dy if weighted else None,
                                absolute_sigma=weighted, maxfev=20000)
    except RuntimeError as e:
        return {"message": f"no fit: {e}"}
    errors = np.sqrt(np.diag(cov))
    return {"a": values[0], "beta": values[1], "c": values[2], "errors": errors, "ref": ref,
            "mu_max": mu.max(), "model": model, "message": ""}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default="results/paper1/arrest.h5",
                    help="sweep results file (default results/paper1/arrest.h5)")
    ap.add_argument("-o", "--output", default=None, help="figure file (default: the input's name with .png)")
    ap.add_argument("--dpi", type=int, default=130)
    args = ap.parse_args(argv)
    output = args.output or default_output(args.file)
    loaded = load_sweep(args.file, collect, "plot_arrest")
    if loaded is None:
        return 1
    points, (name, commit, reps) = loaded

    frictions = sorted({r["mu_p"] for r in points})
    colour = {m: f"C{k}" for k, m in enumerate(frictions)}

    print(f"{name} ({args.file}, rheo2d {commit}, {reps} replicas per point)")
    print(f"{'point':>5} {'mu_p':>5} {'preparation':>11} {'S2 first':>8} {'S2 last':>8} "
          f"{'<|th|> first':>12} {'<|th|> last':>11} {'Gamma_S2':>18} {'S2_inf':>16}  note")
    for r in sorted(points, key=lambda r: (r["mu_p"], r["prep"])):
        (s0, _), (s1, _) = period_means(r, "s2")
        (a0, _), (a1, _) = period_means(r, "mean_abs_angle")
        fit = r["fit_s2"]
        gs = f"{fit['G_X']:8.3g} ± {fit_error(fit, 'G_X'):7.2g}" if fit["usable"] else f"{'—':>18}"
        si = f"{fit['X_inf']:7.4f} ± {fit_error(fit, 'X_inf'):6.4f}" if fit["usable"] else f"{'—':>16}"
        if relaxation_seen(r):
            note = ""
        elif "detectable" in fit:
            note = fit["verdict"]
        elif not fit["converged"]:
            note = f"no relaxation within the run: {fit['message']}"
        elif not changed(r, "s2")[1]:
            note = "no relaxation within the run (S2 unchanged from the first to the last period)"
        else:
            note = f"relaxing, but Gamma_S2 is beyond the run's accumulated strain {r['G'][-1]:.3g}"
        print(f"{r['point']:5d} {r['mu_p']:5.2f} {r['prep']:>11} {s0:8.3f} {s1:8.3f} {a0:12.1f} {a1:11.1f} "
              f"{gs} {si}  {note}")
    for line in checks(points):
        print(line)

    fig = Figure(figsize=(13, 7.5))
    axes = fig.subplots(2, 3)
    for ax, (key, label) in zip([axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]], SERIES):
        for r in points:
            c, ls = colour[r["mu_p"]], STYLE.get(r["prep"], ":")
            G, y, e = r["G"], r[key], r[key + "_err"]
            ax.plot(G, y, "-", color=c, lw=0.4, alpha=0.25)  # every sample: the oscillation within periods
            Gp, yp, ep = per_period(r, key)
            ax.plot(Gp, yp, ls, color=c, lw=1.4, label=rf"$\mu_p = {r['mu_p']:g}$, {r['prep']}")
            if np.isfinite(ep).any():
                ax.fill_between(Gp, yp - ep, yp + ep, color=c, alpha=0.2, lw=0)
            fit = r["fit_" + key]
            if fit["usable"]:
                ax.plot(G, relax(fit, G), ":", color="k", lw=0.8)
        ax.set_xlabel(r"accumulated strain $\Gamma$")
        ax.set_ylabel(label)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[0, 0].set_title("lines: period means (band: ensemble stderr); faint: samples; dotted: fits",
                         fontsize=7, loc="right")

    ax = axes[0, 2]
    for r in points:
        mid = 0.5 * (r["edges"][1:] + r["edges"][:-1])
        c, ls = colour[r["mu_p"]], STYLE.get(r["prep"], ":")
        ax.plot(mid, r["first"], ls, color=c, lw=0.8, alpha=0.5)
        ax.plot(mid, r["last"], ls, color=c, lw=1.6)
    ax.axhline(1 / 180, color="grey", lw=0.6)
    ax.set_xlabel(r"$\theta$ to $\hat y$ (deg)")
    ax.set_ylabel(r"$P(\theta)$ (1/deg)")
    ax.set_title("thin: first sample, thick: last", fontsize=8, loc="right")

    ax = axes[1, 2]
    top = max(r["G"][-1] for r in points)
    for r in points:
        fit = r["fit_s2"]
        marker = "o" if r["prep"] == "random" else "s"
        if relaxation_seen(r):
            ax.errorbar(r["mu_p"], fit["G_X"], yerr=fit_error(fit, "G_X"), fmt=marker, color=colour[r["mu_p"]],
                        mfc="none" if r["prep"] == "presheared" else None)
        else:  # no relaxation seen: Gamma_S2 beyond the run
            ax.annotate("", xy=(r["mu_p"], 2 * top), xytext=(r["mu_p"], top),
                        arrowprops=dict(arrowstyle="->", color=colour[r["mu_p"]]))
            ax.plot(r["mu_p"], top, marker, color=colour[r["mu_p"]], mfc="none")
    div = fit_divergence(points)
    if div is not None and not div["message"]:
        m = np.geomspace(min(r["mu_p"] for r in points if r["mu_p"] > 0), div["mu_max"], 100)
        ax.plot(m, div["ref"] * div["model"](m, div["a"], div["beta"], div["c"]), "k:", lw=0.8)
        ax.set_xscale("log")
        a, beta, c = div["a"], div["beta"], div["c"]
        da, dbeta, dc = div["errors"]
        print(f"Gamma_S2 / Gamma_S2(mu_p = {div['mu_max']:g}) = a mu_p^-beta + c: a = {a:.3g} ± {da:.2g}, "
              f"beta = {beta:.3g} ± {dbeta:.2g}, c = {c:.3g} ± {dc:.2g}")
    elif div is not None:
        print(f"Gamma_S2(mu_p): {div['message']}")
    else:
        print("Gamma_S2(mu_p): fewer than 4 frictions > 0 with a relaxation inside the run: no divergence fit "
              "(cases/paper1/friction.toml is the sweep for it)")
    ax.set_yscale("log")
    lo = min([r["fit_s2"]["G_X"] for r in points if relaxation_seen(r)] + [top]) / 3
    ax.set_ylim(lo, 3 * top)
    ax.set_xlabel(r"$\mu_p$")
    ax.set_ylabel(r"$\Gamma_{S_2}$")
    ax.set_title("o random, □ presheared; arrow: not relaxed in the run", fontsize=8, loc="right")
    ax.axhline(top, color="grey", lw=0.6, ls=":")

    drives = ", ".join(sorted({f"J' = {r['J']:g}, gamma_0 = {r['amplitude']:g}" for r in points}))
    fig.suptitle(f"{name}: orientational arrest, {drives} (rheo2d {commit}, {reps} replicas per point)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(output, dpi=args.dpi)
    print(f"wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
