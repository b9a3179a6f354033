#!/usr/bin/python3
"""Oscillatory-shear viscosity of a rheo2d suspension sweep: |eta*|/eta_f
against phi and against Z per strain amplitude, with the steady-shear
eta/eta_f(phi) of the same sweep, and eta', eta'' against the amplitude.

    /usr/bin/python3 tools/plot_oscillatory.py [results/oscillatory_eta.h5] [-o figure.png]

Input: a sweep results file (docs/results-layout.md) such as the one of
cases/validation/oscillatory_eta.toml, holding oscillatory points
(drive.kind = "oscillatory") and, for the reference curve, steady points
(drive.kind = "steady"); both under viscous-number control. The drive, the
amplitude, J' and the friction are read from each point's resolved scene
(/points/pNNNN/scene_toml). From /summary (with their *_stderr, the ensemble
standard errors, NaN with one replica):

  oscillatory points: abs_eta_star, eta_prime, eta_double_prime (per-period
      integrals, PHYSICS.md section 5, in units of eta_f), phi, z, and if
      present periods and J_prime;
  steady points:      viscosity (= tau / (eta_f gamma_dot) = eta/eta_f), phi, z.

Points are labelled by the imposed J' (drive.viscous_number). The measured
J_prime of /summary, which uses the instantaneous wall pressure, is printed
next to it: at small amplitude it can be far from the imposed value (the wall
pressure swings within a period).

--z z_nonrattler plots against the coordination number of non-rattlers
instead of z.
"""
import argparse
import math
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib import colormaps  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
sys.dont_write_bytecode = True  # no __pycache__ in tools/ for the import below
from plot_mu_of_j import (InputError, default_output, load_sweep, plain_log_labels,  # noqa: E402
                          read_table, scene_value)

OSC_COLUMNS = ("abs_eta_star", "eta_prime", "eta_double_prime")
MARKERS = "osD^vP*X"


def collect(path, f, zcol):
    required = ("phi", zcol)
    optional = tuple(c for name in OSC_COLUMNS + ("viscosity", "J_prime", "periods", "phi", zcol)
                     for c in (name, name + "_stderr")) + ("replicas_ok",)
    cols = read_table(f, path, required=required, optional=optional)
    kinds = [scene_value(sc, "drive.kind", "steady") for sc in cols["scene"]]
    if "oscillatory" not in kinds:
        raise InputError(f"{path}: no point has drive.kind = \"oscillatory\" (the sweep's points are "
                         f"{', '.join(sorted(set(kinds)))}); is this an oscillatory-shear sweep?")
    missing = [c for c in OSC_COLUMNS if c not in cols]
    if missing:
        raise InputError(f"{path}: /summary lacks the column(s) {', '.join(missing)} needed for the "
                         f"oscillatory points (a results file from before the oscillatory analysis?)")
    osc, steady = [], []
    other = 0
    for i, scene in enumerate(cols["scene"]):
        point = int(cols["point"][i])
        kind = scene_value(scene, "drive.kind", "steady")
        control = scene_value(scene, "drive.control", "inertial_number")
        if control != "viscous_number":
            other += 1
            continue
        if "replicas_ok" in cols and cols["replicas_ok"][i] < 1:
            print(f"plot_oscillatory: point {point}: no completed replica, left out", file=sys.stderr)
            continue
        get = lambda c: float(cols[c][i]) if c in cols else float("nan")  # noqa: E731
        row = dict(point=point, mu_p=float(scene_value(scene, "contact.friction", float("nan"))),
                   J=float(scene_value(scene, "drive.viscous_number", float("nan"))),
                   phi=get("phi"), dphi=get("phi_stderr"), z=get(zcol), dz=get(zcol + "_stderr"))
        if kind == "oscillatory":
            row.update(amplitude=float(scene_value(scene, "drive.amplitude", float("nan"))),
                       periods=get("periods"), J_meas=get("J_prime"), dJ_meas=get("J_prime_stderr"))
            for c in OSC_COLUMNS:
                row[c] = get(c)
                row["d" + c] = get(c + "_stderr")
            if not np.isfinite(row["abs_eta_star"]):
                print(f"plot_oscillatory: point {point} (amplitude {row['amplitude']:g}, J' = {row['J']:g}): "
                      f"no analysed period (abs_eta_star is NaN): the drive's periods start at multiples of "
                      f"4 x amplitude, so start_strain .. total_strain must contain one; left out",
                      file=sys.stderr)
                continue
            osc.append(row)
        elif kind == "steady":
            row.update(eta=get("viscosity"), deta=get("viscosity_stderr"))
            steady.append(row)
        else:
            other += 1
    if not osc:
        raise InputError(f"{path}: no oscillatory point with an analysed period and a completed replica")
    if steady and "viscosity" not in cols:
        raise InputError(f"{path}: /summary lacks the column 'viscosity' needed for the steady points")
    if not steady:
        print("plot_oscillatory: warning: no steady points in the sweep: no steady-shear reference curve",
              file=sys.stderr)
    return osc, steady


def _err(a):
    return np.nan_to_num(np.asarray(a, dtype=float))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default="results/oscillatory_eta.h5",
                    help="sweep results file (default results/oscillatory_eta.h5)")
    ap.add_argument("-o", "--output", default=None, help="figure file (default: the input's name with .png)")
    ap.add_argument("--z", dest="zcol", default="z", choices=("z", "z_nonrattler"),
                    help="coordination column on the Z axis (default z)")
    ap.add_argument("--dpi", type=int, default=130)
    args = ap.parse_args(argv)
    output = args.output or default_output(args.file)
    loaded = load_sweep(args.file, lambda path, f: collect(path, f, args.zcol), "plot_oscillatory")
    if loaded is None:
        return 1
    (osc, steady), (name, commit, reps) = loaded

    frictions = sorted({r["mu_p"] for r in osc + steady}, key=lambda m: (math.isnan(m), m))
    many_mu = len(frictions) > 1
    groups = sorted({(r["mu_p"], r["J"]) for r in osc})
    marker = {g: MARKERS[k % len(MARKERS)] for k, g in enumerate(groups)}
    amps = np.array(sorted({r["amplitude"] for r in osc}))
    norm = LogNorm(vmin=amps.min() / 1.5, vmax=amps.max() * 1.5) if amps.min() > 0 else None
    cmap = colormaps["viridis"]

    def colour(a):
        return cmap(norm(a)) if norm is not None else "C0"

    def glabel(g):
        mu_p, J = g
        return (rf"$\mu_p = {mu_p:g}$, " if many_mu else "") + rf"$J' = {J:g}$"

    print(f"{name} ({args.file}, rheo2d {commit}, {reps} replicas per point)")
    print("oscillatory points (J' imposed; J'_meas = /summary J_prime, with the wall pressure):")
    print(f"{'mu_p':>5} {'J_imp':>7} {'gamma0':>6} {'per.':>4} {'|eta*|':>17} {'eta_prime':>17} "
          f"{'eta_dprime':>17} {'phi':>16} {args.zcol:>14} {'J_meas':>8}")
    for r in sorted(osc, key=lambda r: (r["mu_p"], r["J"], r["amplitude"])):
        print(f"{r['mu_p']:5.2f} {r['J']:7.4g} {r['amplitude']:6.3g} {r['periods']:4.0f} "
              f"{r['abs_eta_star']:8.4g} ± {r['dabs_eta_star']:6.3g} {r['eta_prime']:8.4g} ± {r['deta_prime']:6.3g} "
              f"{r['eta_double_prime']:8.4g} ± {r['deta_double_prime']:6.3g} {r['phi']:7.4f} ± {r['dphi']:6.4f} "
              f"{r['z']:6.3f} ± {r['dz']:5.3f} {r['J_meas']:8.4g}"
              + ("   <- measured J' off the imposed one by > 20 %"
                 if np.isfinite(r["J_meas"]) and abs(r["J_meas"] / r["J"] - 1) > 0.2 else ""))
    if steady:
        print("steady points:")
        print(f"{'mu_p':>5} {'J':>7} {'eta/eta_f':>18} {'phi':>16} {args.zcol:>14}")
        for r in sorted(steady, key=lambda r: (r["mu_p"], r["J"])):
            print(f"{r['mu_p']:5.2f} {r['J']:7.4g} {r['eta']:9.4g} ± {r['deta']:6.3g} "
                  f"{r['phi']:7.4f} ± {r['dphi']:6.4f} {r['z']:6.3f} ± {r['dz']:5.3f}")

    fig = Figure(figsize=(12.5, 9.5), layout="constrained")
    (ax_phi, ax_z), (ax_amp, ax_pa) = fig.subplots(2, 2)

    # Steady-shear reference curves, one per friction.
    for k, mu_p in enumerate(frictions):
        s = sorted((r for r in steady if r["mu_p"] == mu_p or (math.isnan(mu_p) and math.isnan(r["mu_p"]))),
                   key=lambda r: r["phi"])
        if not s:
            continue
        a = {key: np.array([r[key] for r in s]) for key in s[0]}
        lbl = "steady shear" + (rf", $\mu_p = {mu_p:g}$" if many_mu else "") + r": $\eta/\eta_f$"
        style = dict(color="k" if k == 0 else f"C{k}", ls="-", lw=1.2, marker="x", ms=6, capsize=2)
        ax_phi.errorbar(a["phi"], a["eta"], xerr=_err(a["dphi"]), yerr=_err(a["deta"]), label=lbl, **style)
        order = np.argsort(a["z"])
        ax_z.errorbar(a["z"][order], a["eta"][order], xerr=_err(a["dz"][order]), yerr=_err(a["deta"][order]),
                      label=lbl, **style)
        for x, y, J in zip(a["phi"], a["eta"], a["J"]):
            ax_phi.annotate(f"J={J:g}", (x, y), textcoords="offset points", xytext=(4, 3), fontsize="x-small",
                            color="0.3")

    # Oscillatory points: colour = amplitude, marker = (friction, J').
    for g in groups:
        s = sorted((r for r in osc if (r["mu_p"], r["J"]) == g), key=lambda r: r["amplitude"])
        a = {key: np.array([r[key] for r in s]) for key in s[0]}
        m = marker[g]
        for r in s:
            c = colour(r["amplitude"])
            kw = dict(fmt=m, color=c, mec="k", mew=0.5, ms=7, capsize=2, ecolor=c)
            ax_phi.errorbar(r["phi"], r["abs_eta_star"], xerr=_err(r["dphi"]), yerr=_err(r["dabs_eta_star"]), **kw)
            ax_z.errorbar(r["z"], r["abs_eta_star"], xerr=_err(r["dz"]), yerr=_err(r["dabs_eta_star"]), **kw)
        # thin line joining the amplitudes of one J', to guide the eye
        ax_phi.plot(a["phi"], a["abs_eta_star"], "-", color="0.6", lw=0.7, zorder=0)
        ax_z.plot(a["z"], a["abs_eta_star"], "-", color="0.6", lw=0.7, zorder=0)
        c = f"C{groups.index(g)}"
        ax_amp.errorbar(a["amplitude"], a["eta_prime"], yerr=_err(a["deta_prime"]), fmt=m + "-", color=c,
                        capsize=2, label=glabel(g) + r": $\eta'$")
        ax_amp.errorbar(a["amplitude"], a["eta_double_prime"], yerr=_err(a["deta_double_prime"]), fmt=m + "--",
                        color=c, mfc="white", capsize=2, label=glabel(g) + r": $\eta''$")
        ax_amp.plot(a["amplitude"], a["abs_eta_star"], ":", color=c, lw=1, label=glabel(g) + r": $|\eta^*|$")
        ax_pa.errorbar(a["amplitude"], a["phi"], yerr=_err(a["dphi"]), fmt=m + "-", color=c, capsize=2,
                       label=glabel(g))

    # Legends: amplitude colours and J' markers for (a), (b).
    handles = [Line2D([], [], ls="", marker="o", color=colour(a_), mec="k", mew=0.5, label=rf"$\gamma_0 = {a_:g}$")
               for a_ in amps]
    handles += [Line2D([], [], ls="", marker=marker[g], color="0.5", mec="k", mew=0.5, label=glabel(g))
                for g in groups]
    for ax in (ax_phi, ax_z):
        h, _ = ax.get_legend_handles_labels()
        ax.legend(handles=h + handles, fontsize="x-small", loc="best", framealpha=0.85)
        ax.set_yscale("log")
        ax.set_ylabel(r"$|\eta^*|/\eta_f$ (oscillatory), $\eta/\eta_f$ (steady)")
    ax_phi.set_xlabel(r"packing fraction $\phi$ (bulk)")
    zname = "Z (bulk)" if args.zcol == "z" else r"$Z$ of non-rattlers (bulk)"
    ax_z.set_xlabel(f"coordination number {zname}")
    ax_phi.set_title(r"(a) $|\eta^*|/\eta_f$ against $\phi$", loc="left")
    ax_z.set_title(r"(b) $|\eta^*|/\eta_f$ against $Z$", loc="left")
    ax_amp.set_xscale("log")
    ax_amp.axhline(0, color="0.7", lw=0.8)
    ax_amp.set_xlabel(r"strain amplitude $\gamma_0$")
    ax_amp.set_ylabel(r"$\eta'/\eta_f$ (solid), $\eta''/\eta_f$ (dashed), $|\eta^*|/\eta_f$ (dotted)")
    ax_amp.set_title(r"(c) in-phase and out-of-phase viscosities", loc="left")
    ax_amp.legend(fontsize="x-small", ncol=1 if len(groups) < 3 else 2, framealpha=0.85)
    ax_pa.set_xscale("log")
    ax_pa.set_xlabel(r"strain amplitude $\gamma_0$")
    ax_pa.set_ylabel(r"packing fraction $\phi$ (bulk)")
    ax_pa.set_title(r"(d) packing fraction against amplitude", loc="left")
    if steady:
        for k, mu_p in enumerate(frictions):
            s = [r for r in steady if r["mu_p"] == mu_p]
            for r in s:
                ax_pa.axhline(r["phi"], color="k" if k == 0 else f"C{k}", lw=0.6, ls=":", zorder=0)
                ax_pa.annotate(f"steady J={r['J']:g}", (1, r["phi"]), xycoords=("axes fraction", "data"),
                               xytext=(-3, 2), textcoords="offset points", ha="right", fontsize="x-small",
                               color="0.35")
    ax_pa.legend(fontsize="x-small", framealpha=0.85)
    plain_log_labels(ax_phi)
    plain_log_labels(ax_z)
    fig.suptitle(f"{name} - rheo2d {commit}, {reps} replicas per point; error bars: ensemble stderr; "
                 f"J' = imposed", fontsize="medium")
    try:
        fig.savefig(output, dpi=args.dpi)
    except OSError as e:
        print(f"plot_oscillatory: error: cannot write {output}: {e}", file=sys.stderr)
        return 1
    print(f"wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
