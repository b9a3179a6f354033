#!/usr/bin/python3
"""Paper I, Fig. 4.3 a-d: oscillatory-shear viscosity |eta*|/eta_f against phi and against Z_|gamma_dot|, with the steady-shear viscosity and jamming points.

    /usr/bin/python3 tools/figures/paper1_viscosity.py results/paper1/viscosity_oscillatory_quick.h5 \\
        results/paper1/viscosity_steady_quick.h5 [-o docs/figures/paper1/fig4_3]

Inputs (docs/results-layout.md), each point's friction, preparation, drive
kind, amplitude gamma_0 and imposed viscous number read from its resolved
scene (/points/pNNNN/scene_toml), its values from
/points/pNNNN/ensemble/summary (mean, stderr):

  OSCILLATORY.h5: results of cases/paper1/viscosity_oscillatory[_quick].toml:
      per point abs_eta_star (|eta*|/eta_f), phi, z_rate_weighted
      (Z_|gamma_dot|, the coordination weighted by |gamma_dot| over a period),
      J_prime_imposed (J' with the imposed pressure) and J_prime (with the
      wall pressure);
  STEADY.h5: results of cases/paper1/viscosity_steady[_quick].toml: per point
      viscosity (eta/eta_f), phi, z; and its [[fit]]s /fits/phi_c and
      /fits/z_c: y = a J^(-beta) + c per friction (group label
      "contact.friction = ..."), c the J -> 0 limit phi_c^SS, Z_c^SS.

Drawn (log y): (a) mu_p = 0.4: |eta*|/eta_f against phi, (b) against
Z_|gamma_dot|; (c), (d) the same for mu_p = 0 (--frictions). Open symbols:
presheared, filled: random; colour: gamma_0; marker: J'. Black line: the
steady-shear eta/eta_f against phi (resp. against Z) of the same friction,
its points joined in the order of J;
dashed vertical lines and grey bands: phi_c^SS +- error and Z_c^SS +- error
where the group's fit converged with beta < 0 and c lies near the data (else
a note in the panel) (with beta >= 0 the model
diverges as J -> 0 and c is no jamming point: not drawn, said in the
print-out and the panel title). Error bars: ensemble stderr (none with one
replica). Insets of (c), (d): phi and Z_|gamma_dot| of the frictionless
oscillatory points against J'_imposed (symbols as in the panel) and against
the measured J' (wall pressure; small grey crosses), with the steady phi(J),
Z(J) (black line) and phi_c^SS, Z_c^SS (dashed). The title says "quick" when a
sweep's name ends with _quick.

Printed: a table of the oscillatory points (mu_p, preparation, gamma_0, J'
imposed, J' measured, phi, Z_|gamma_dot|, |eta*|/eta_f), of the steady points,
and the phi_c, Z_c fits per friction (or their failure messages).

Writes OUT.png and OUT.pdf (default docs/figures/paper1/fig4_3).
"""
import argparse
import math
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib import colormaps  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True
import paper1_data as pd  # noqa: E402

PROG = "paper1_viscosity"
MARKERS = "osD^vP*X<>"
OSC = ("abs_eta_star", "phi", "z_rate_weighted")
STEADY = ("viscosity", "phi", "z")
INSETS = {"upper left": [0.09, 0.56, 0.36, 0.38], "lower right": [0.6, 0.1, 0.36, 0.38],
          "upper right": [0.6, 0.56, 0.36, 0.38], "lower left": [0.09, 0.1, 0.36, 0.38]}
J_OFF = 0.2  # flag a measured J' off the imposed one by more than this fraction


def read_oscillatory(path):
    with pd.open_sweep(path) as f:
        name = pd.sweep_name(f)
        points = pd.read_points(f, path)
    osc = [p for p in points if p.drive == "oscillatory"]
    if not osc:
        raise pd.InputError(f"{path}: no point has drive.kind = \"oscillatory\" (is this the oscillatory sweep? "
                            f"the steady one goes second)")
    missing = sorted({n for p in osc for n in OSC if n not in p.summary})
    if missing:
        raise pd.InputError(f"{path}: ensemble summaries lack {', '.join(missing)} (a file without Z_|gamma_dot|?)")
    kept = []
    for p in osc:
        if not np.isfinite(p.value("abs_eta_star")[0]):
            print(f"{PROG}: {os.path.basename(path)} {p.name}: abs_eta_star is NaN (no analysed period), left out",
                  file=sys.stderr)
            continue
        kept.append(p)
    if not kept:
        raise pd.InputError(f"{path}: no oscillatory point with an analysed period")
    return name, kept


def read_steady(path):
    with pd.open_sweep(path) as f:
        name = pd.sweep_name(f)
        points = pd.read_points(f, path)
        # The jamming points are optional: without the [[fit]]s the curves are
        # drawn without their phi_c, Z_c markers.
        fits = {}
        for n in ("phi_c", "z_c"):
            try:
                fits[n] = pd.cross_fit(f, path, n)
            except pd.InputError as e:
                print(f"note: {e}; drawn without it")
    steady = [p for p in points if p.drive == "steady"]
    if not steady:
        raise pd.InputError(f"{path}: no point has drive.kind = \"steady\" (is this the steady sweep? it goes "
                            f"second)")
    missing = sorted({n for p in steady for n in STEADY if n not in p.summary})
    if missing:
        raise pd.InputError(f"{path}: ensemble summaries lack {', '.join(missing)}")
    return name, steady, fits


def same(a, b):
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def jamming_point(fits, which, mu_p):
    """(c, dc) of /fits/<which> for the friction, or None (with the reason)."""
    if which not in fits:
        return None, f"no /fits/{which}"
    grp = pd.friction_group(fits[which], mu_p)
    if grp is None:
        return None, f"no group with contact.friction = {mu_p:g}"
    if not grp["ok"]:
        return None, grp["message"]
    beta, dbeta = pd.group_param(grp, fits[which]["attrs"], "beta")
    if not beta < 0:
        return None, (f"beta = {pd.pm(beta, dbeta)} >= 0: a J^(-beta) + c diverges as J -> 0, so c is its "
                      f"J -> infinity limit, not a jamming point")
    return pd.group_param(grp, fits[which]["attrs"], "c"), ""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("oscillatory", help="results of cases/paper1/viscosity_oscillatory[_quick].toml")
    ap.add_argument("steady", help="results of cases/paper1/viscosity_steady[_quick].toml")
    ap.add_argument("-o", "--output", default=pd.default_stem("fig4_3"),
                    help="output basename: writes OUT.png and OUT.pdf (default docs/figures/paper1/fig4_3)")
    ap.add_argument("--frictions", type=float, nargs=2, default=(0.4, 0.0), metavar=("MU_TOP", "MU_BOTTOM"),
                    help="mu_p of the top (a, b) and bottom (c, d, with insets) rows (default 0.4 0)")
    ap.add_argument("--inset", choices=sorted(INSETS), default="upper left",
                    help="where the insets of (c), (d) go (default upper left)")
    args = ap.parse_args(argv)

    oname, osc = read_oscillatory(args.oscillatory)
    sname, steady, fits = read_steady(args.steady)

    # ---- print-out
    print(f"oscillatory: {oname} ({args.oscillatory}); steady: {sname} ({args.steady})")
    print("oscillatory points (J'_imp: imposed pressure, J'_meas: wall pressure; values: mean ± ensemble stderr):")
    print(f"{'point':>5} {'mu_p':>4} {'prep':>10} {'gamma0':>6} {'J_imp':>7} {'J_meas':>8} {'phi':>16} "
          f"{'Z_|gd|':>15} {'|eta*|/eta_f':>18}")
    flagged = []
    for p in sorted(osc, key=lambda p: (-p.friction, p.prep, p.J, p.amplitude)):
        Ji, _ = p.value("J_prime_imposed")
        Jm, dJm = p.value("J_prime")
        phi, dphi = p.value("phi")
        z, dz = p.value("z_rate_weighted")
        eta, deta = p.value("abs_eta_star")
        off = np.isfinite(Jm) and np.isfinite(Ji) and Ji > 0 and abs(Jm / Ji - 1) > J_OFF
        if off:
            flagged.append((p, Ji, Jm))
        print(f"{p.index:5d} {p.friction:4.2g} {p.prep:>10} {p.amplitude:6.3g} {Ji:7.4g} {Jm:8.4g} "
              f"{pd.pm(phi, dphi, '{:.4f}'):>16} {pd.pm(z, dz, '{:.3f}'):>15} {pd.pm(eta, deta, '{:.4g}'):>18}"
              + ("  <- J' measured off the imposed by more than 20 %" if off else ""))
        if np.isfinite(Ji) and not same(Ji, p.J):
            print(f"      (scene drive.viscous_number = {p.J:g} differs from the summary's J_prime_imposed {Ji:g})")
    print("steady points:")
    print(f"{'point':>5} {'mu_p':>4} {'J':>7} {'phi':>16} {'Z':>15} {'eta/eta_f':>18}")
    for p in sorted(steady, key=lambda p: (-p.friction, p.J)):
        print(f"{p.index:5d} {p.friction:4.2g} {p.J:7.4g} {pd.pm(*p.value('phi'), '{:.4f}'):>16} "
              f"{pd.pm(*p.value('z'), '{:.3f}'):>15} {pd.pm(*p.value('viscosity'), '{:.4g}'):>18}")
    for which, sym in (("phi_c", "phi"), ("z_c", "Z")):
        if which not in fits:
            continue
        fit = fits[which]
        params = fit["attrs"]["parameters"]
        print(f"/fits/{which}: {fit['attrs'].get('quantity', '?')} = a J^(-beta) + c against "
              f"{fit['attrs'].get('axis', '?')}; c = {sym}_c^SS (J -> 0)")
        for grp in fit["groups"]:
            if grp["ok"]:
                vals = ", ".join(f"{n} = {pd.pm(v, e, '{:.4g}')}" for n, v, e in zip(params, grp["values"],
                                                                                       grp["errors"]))
                print(f"  {grp['label']}: {vals} (chi2/dof {grp['chi2']:.3g}/{grp['dof']}, "
                      f"{'weighted' if grp['weighted'] else 'unweighted'})")
                mu_p = grp["by"].get("contact.friction")
                if isinstance(mu_p, float):
                    val, why = jamming_point(fits, which, mu_p)
                    print(f"    -> {sym}_c^SS = {pd.pm(*val, '{:.4g}')}" if val is not None
                          else f"    -> no {sym}_c^SS drawn: {why}")
            else:
                print(f"  {grp['label']}: no fit: {grp['message']}")
            for p, r in zip(grp["point"], grp["excluded"]):
                if r:
                    print(f"    point {p} excluded: {r}")

    # ---- figure
    amps = sorted({p.amplitude for p in osc})
    Js = sorted({p.J for p in osc}, reverse=True)
    cmap = colormaps["viridis"]
    colour = {a: cmap(0.85 * k / max(1, len(amps) - 1)) for k, a in enumerate(amps)}
    marker = {J: MARKERS[k % len(MARKERS)] for k, J in enumerate(Js)}

    def style(p):
        c = colour[p.amplitude]
        return dict(marker=marker[p.J], color=c, mec=c, mfc="none" if p.prep == "presheared" else c, ms=5.5,
                    ls="", mew=1.0)

    fig = Figure(figsize=(8.4, 8.0), layout="constrained")
    axd = fig.subplot_mosaic([["a", "b"], ["c", "d"], ["L", "L"]],
                             gridspec_kw={"height_ratios": [1, 1, 0.16]})
    rows = [(args.frictions[0], axd["a"], axd["b"], "ab"), (args.frictions[1], axd["c"], axd["d"], "cd")]
    for mu_p, ax_phi, ax_z, letters in rows:
        pts = [p for p in osc if same(p.friction, mu_p)]
        st = sorted((p for p in steady if same(p.friction, mu_p)), key=lambda p: p.value("phi")[0])
        jam = {w: jamming_point(fits, w, mu_p) for w in ("phi_c", "z_c")}
        for ax, xname, sx, which, xlab in ((ax_phi, "phi", "phi", "phi_c", r"packing fraction $\phi$"),
                                          (ax_z, "z_rate_weighted", "z", "z_c",
                                           r"coordination $Z_{|\dot\gamma|}$ (steady: $Z$)")):
            k = 0 if ax is ax_phi else 1
            for p in pts:
                x, dx = p.value(xname)
                y, dy = p.value("abs_eta_star")
                ax.errorbar(x, y, xerr=dx if np.isfinite(dx) else None, yerr=dy if np.isfinite(dy) else None,
                            capsize=1.5, elinewidth=0.6, **style(p))
            if st:
                order = sorted(st, key=lambda p: p.J)  # a curve parametrised by J (phi(J) need not be monotonic)
                ax.plot([p.value(sx)[0] for p in order], [p.value("viscosity")[0] for p in order], "k-", lw=1.2,
                        marker=".", ms=4)
            val, why = jam[which]
            if val is not None and np.isfinite(val[0]):
                c, dc = val
                lo, hi = ax.get_xlim()  # the data's range
                span = hi - lo
                if lo - 0.5 * span <= c <= hi + 0.5 * span:
                    ax.axvline(c, color="k", ls="--", lw=0.9)
                    if np.isfinite(dc):
                        ax.axvspan(c - dc, c + dc, color="0.6", alpha=0.25, lw=0)
                    pad = 0.03 * span
                    ax.set_xlim(min(lo, c - pad), max(hi, c + pad))  # a wide error band is clipped
                else:  # far off the data: a line there would squash them
                    ax.text(0.98 if c > hi else 0.02, 0.03, f"{'phi' if k == 0 else 'Z'}_c^SS = "
                            f"{pd.pm(c, dc, '{:.4g}')} off the axes " + ("->" if c > hi else "<-"),
                            transform=ax.transAxes, ha="right" if c > hi else "left", fontsize=6.5)
            ax.set_yscale("log")
            pd.plain_log_ticks(ax)
            ax.set_xlabel(xlab, fontsize=8)
            ax.tick_params(labelsize=7)
            sym = r"$\phi_c^{SS}$" if k == 0 else r"$Z_c^{SS}$"
            jc = (f"; {sym} = " + pd.pm(*val, "{:.4g}").replace("±", r"$\pm$")
                  if val is not None else f"; no {sym} (see print-out)")
            ax.set_title(rf"({letters[k]}) $\mu_p = {mu_p:g}$" + jc + ("" if pts else ": no oscillatory point"),
                         loc="left", fontsize=8)
            if not pts:
                ax.text(0.5, 0.5, f"no oscillatory point with mu_p = {mu_p:g}", transform=ax.transAxes,
                        ha="center", fontsize=8)
        ax_phi.set_ylabel(r"$|\eta^*|/\eta_f$, steady $\eta/\eta_f$", fontsize=8)
        if letters == "cd":
            for ax, xname, sx, which in ((ax_phi, "phi", "phi", "phi_c"), (ax_z, "z_rate_weighted", "z", "z_c")):
                ins = ax.inset_axes(INSETS[args.inset])
                for p in pts:
                    y = p.value(xname)[0]
                    ins.plot(p.value("J_prime_imposed")[0], y, **{**style(p), "ms": 3.5})
                    ins.plot(p.value("J_prime")[0], y, "x", color="0.5", ms=3, mew=0.7)
                if st:
                    order = sorted(st, key=lambda p: p.J)
                    ins.plot([p.J for p in order], [p.value(sx)[0] for p in order], "k-", lw=1, marker=".", ms=3)
                val, _ = jam[which]
                lo, hi = ins.get_ylim()
                if val is not None and np.isfinite(val[0]) and lo - (hi - lo) <= val[0] <= hi + (hi - lo):
                    ins.axhline(val[0], color="k", ls="--", lw=0.7)
                ins.set_xscale("log")
                ins.set_xlabel(r"$J'$ (steady: $J$)", fontsize=6, labelpad=1)
                ins.set_title(r"$\phi$ against $J'$" if sx == "phi" else r"$Z_{|\dot\gamma|}$ (steady: $Z$) against $J'$",
                              fontsize=6, pad=2)
                ins.tick_params(labelsize=5, pad=1)
                pd.plain_log_ticks(ins)
                ins.tick_params(which="minor", labelsize=5)

    handles = [Line2D([], [], ls="", marker="o", color=colour[a], label=rf"$\gamma_0 = {a:g}$") for a in amps]
    handles += [Line2D([], [], ls="", marker=marker[J], color="0.4", label=rf"$J' = {J:g}$") for J in Js]
    handles += [Line2D([], [], ls="", marker="o", color="0.4", label="random"),
                Line2D([], [], ls="", marker="o", color="0.4", mfc="none", label="presheared"),
                Line2D([], [], color="k", marker=".", label=r"steady $\eta/\eta_f$ ($\phi$ or $Z$; inset: of $J$)"),
                Line2D([], [], color="k", ls="--", label=r"$\phi_c^{SS}$, $Z_c^{SS}$ (J$\to$0 fit)"),
                Patch(color="0.6", alpha=0.25, label="its error"),
                Line2D([], [], ls="", marker="x", color="0.5", label=r"inset: at measured $J'$ (wall $P$)")]
    axd["L"].axis("off")
    axd["L"].legend(handles=handles, ncol=5, fontsize=6.5, loc="center", frameon=False)
    fig.suptitle(f"Fig. 4.3{pd.quick_tag(oname, sname)}: oscillatory $|\\eta^*|/\\eta_f$ against $\\phi$ and "
                 f"$Z_{{|\\dot\\gamma|}}$ ({oname}, {sname})", fontsize=8.5)
    pd.save(fig, args.output)
    if flagged:
        print(f"note: {len(flagged)} point(s) with the measured J' (wall pressure) off the imposed one by more than "
              f"{J_OFF:.0%}")
    return 0


if __name__ == "__main__":
    sys.exit(pd.run(PROG, main))
