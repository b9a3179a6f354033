#!/usr/bin/python3
"""mu(J), phi(J) and eta/eta_f(phi) of a rheo2d steady-shear suspension sweep
(overdamped dynamics, imposed viscous number), with power-law fits per
friction and the published 2D values as shaded reference bands.

    /usr/bin/python3 tools/plot_mu_of_j.py [results/mu_of_j.h5] [-o figure.png]

Input: a sweep results file (docs/results-layout.md) such as the one of
cases/validation/mu_of_j.toml. Every point with a steady drive under viscous-
number control is used (oscillatory points of a mixed sweep are skipped);
points are grouped by contact.friction. Friction, J and the drive are read from
each point's resolved scene (/points/pNNNN/scene_toml), so they need not be
swept keys. From /summary: mu, phi and their ensemble standard errors
(mu_stderr, phi_stderr; NaN with a single replica: then no error bars and
unweighted fits).

J on the x axis is the imposed viscous number eta_f gamma_dot / P (the
drive.viscous_number of the scene, P the imposed pressure); mu = <tau>/<p> is
the bulk value. The viscosity is eta/eta_f = mu / J. At steady state the bulk
pressure equals the imposed one (P = 1 in reduced units) and the wall pressure;
the script warns about points where they differ by more than 10 %, which in
overdamped dynamics means the packing was still dilating (the drag on the
dilating particles carries part of the pressure) and the window started too
early.

Fits, per friction, by scipy.optimize.curve_fit (weighted by the standard
errors when every point has one, 1-sigma errors from the covariance):

    mu  = mu_c  + a J^n
    phi = phi_c - b J^m

With fewer than 4 points the exponent is fixed (default 0.5, the value of
Boyer, Guazzelli & Pouliquen, PRL 107, 188301 (2011)); --exponent fixes it
anyway.

Reference bands, "published 2D (approx.)":
  mu_p = 0.4: mu_c ~ 0.27-0.30, phi_c ~ 0.80
      (Trulsson, Andreotti & Claudin, PRL 109, 118305 (2012));
  mu_p = 0:   mu_c ~ 0.10, phi_c ~ 0.84
      (DeGiuli et al., PRE 91, 062206 (2015); Trulsson, DeGiuli & Wyart,
      PRE 95, 012605 (2017)).
"""
import argparse
import math
import os
import sys
import tomllib
import warnings

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

SWEEP_FORMAT = "rheo2d-sweep"
SWEEP_FORMAT_VERSION = 4  # newest layout these scripts understand

# Published 2D values (approximate; see the module docstring): friction ->
# (mu_c band, phi_c band, short citation).
PUBLISHED_2D = {
    0.4: ((0.27, 0.30), (0.795, 0.805), "Trulsson et al. 2012"),
    0.0: ((0.09, 0.11), (0.835, 0.845), "DeGiuli et al. 2015; Trulsson et al. 2017"),
}
DEFAULT_EXPONENT = 0.5


class InputError(Exception):
    """The input is missing, not a rheo2d sweep file, damaged, or lacks what
    the figure needs: a message for the user, not a traceback."""


def _text(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == ():
        return _text(value[()])
    return str(value)


# --------------------------------------------------------------------------
# Reading (also used by plot_oscillatory.py)

def open_sweep(path):
    """Opens a rheo2d sweep results file for reading; raises InputError."""
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    if os.path.isdir(path):
        raise InputError(f"{path} is a directory, not a results file")
    if not h5py.is_hdf5(path):
        raise InputError(f"{path} is not an HDF5 file (expected a rheo2d sweep results file)")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise InputError(f"{path}: cannot open: {e}") from None
    fmt = f.attrs.get("rheo2d_format")
    if fmt is None:
        f.close()
        raise InputError(f"{path} is an HDF5 file but not a rheo2d results file "
                         f"(no 'rheo2d_format' attribute)")
    if _text(fmt) != SWEEP_FORMAT:
        f.close()
        raise InputError(f"{path} is a rheo2d '{_text(fmt)}' file, not a sweep results file "
                         f"('{SWEEP_FORMAT}'); run a sweep (rheo2d sweep FILE.toml -o out.h5)")
    version = int(f.attrs.get("rheo2d_format_version", 0))
    if version > SWEEP_FORMAT_VERSION:
        f.close()
        raise InputError(f"{path} has sweep format version {version}; this script reads up to "
                         f"{SWEEP_FORMAT_VERSION}")
    if "summary" not in f or not isinstance(f["summary"], h5py.Group):
        f.close()
        raise InputError(f"{path}: no /summary table (an incomplete sweep file?)")
    return f


def read_table(f, path, required, optional=()):
    """The /summary columns as numpy arrays, plus each point's resolved scene
    ("scene" -> list of dicts). Raises InputError naming the missing
    columns."""
    table = f["summary"]
    have = [c for c in table.keys() if not c.endswith("_stderr")]
    missing = [c for c in required if c not in table]
    if missing:
        raise InputError(f"{path}: /summary lacks the column(s) {', '.join(missing)} needed here "
                         f"(it has: {', '.join(have)}, and their _stderr)")
    try:
        cols = {c: np.asarray(table[c][()], dtype=float) for c in list(required) + list(optional)
                if c in table}
        point = np.asarray(table["point"][()], dtype=int) if "point" in table else None
        n = len(next(iter(cols.values()))) if cols else 0
        if point is None:
            point = np.arange(n)
        scenes = []
        for p in point:
            key = f"points/p{int(p):04d}/scene_toml"
            if key not in f:
                raise InputError(f"{path}: no {key} for summary row of point {int(p)}")
            try:
                scenes.append(tomllib.loads(_text(f[key][()])))
            except tomllib.TOMLDecodeError as e:
                raise InputError(f"{path}: {key} is not valid TOML: {e}") from None
    except (KeyError, OSError, ValueError, TypeError) as e:
        raise InputError(f"{path}: damaged or incomplete sweep file: {e}") from None
    cols["point"] = point.astype(float)
    cols["scene"] = scenes
    return cols


def load_sweep(path, collect, prog):
    """Opens the sweep results file, reads it with collect(path, f) and the
    sweep's label: (rows, (name, commit, replicas)), or None after printing
    the InputError as `prog: error: ...` (the scripts then exit with 1)."""
    try:
        f = open_sweep(path)
        with f:
            return collect(path, f), sweep_label(f)
    except InputError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return None


def scene_value(scene, dotted, default=None):
    node = scene
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return default
        node = node[part]
    return node


def sweep_label(f):
    prov = f["provenance"].attrs if "provenance" in f else {}
    name = _text(prov.get("name", "sweep"))
    commit = _text(prov.get("git_commit", "?"))
    reps = prov.get("replicas", "?")
    return name, commit, reps


def default_output(path):
    return os.path.splitext(path)[0] + ".png"


def plain_log_labels(ax, axis="y"):
    """On a log axis spanning less than a decade, label ticks as plain
    numbers (matplotlib would write 6x10^0)."""
    from matplotlib.ticker import FormatStrFormatter
    lo, hi = ax.get_ylim() if axis == "y" else ax.get_xlim()
    if lo > 0 and hi / lo < 10:
        target = ax.yaxis if axis == "y" else ax.xaxis
        target.set_major_formatter(FormatStrFormatter("%g"))
        target.set_minor_formatter(FormatStrFormatter("%g"))


# --------------------------------------------------------------------------
# Fitting

def fit_power_law(J, y, err, sign, exponent=None):
    """y = y_c + sign * A J^n by curve_fit. Returns a dict with values,
    errors (1 sigma), names, whether n was fixed, dof, or None when there are
    too few points. sign = +1 for mu, -1 for phi."""
    from scipy.optimize import curve_fit

    ok = np.isfinite(J) & np.isfinite(y)
    J, y, err = J[ok], y[ok], err[ok]
    npts = len(J)
    fixed = exponent is not None or npts < 4
    n_fixed = DEFAULT_EXPONENT if exponent is None else exponent
    nparams = 2 if fixed else 3
    if npts < nparams + (0 if fixed else 1) or npts < 3:
        return None  # 2 points determine a 2-parameter curve: nothing left to judge it by
    weighted = bool(np.all(np.isfinite(err)) and np.all(err > 0))
    sigma = err if weighted else None
    y_c0 = y[np.argmin(J)]
    if fixed:
        def model(j, yc, a):
            return yc + sign * a * j ** n_fixed
        p0 = [y_c0, max(abs(y.max() - y.min()), 1e-3) / max(J.max() ** n_fixed, 1e-12)]
        bounds = ([-np.inf, 0.0], [np.inf, np.inf])
    else:
        def model(j, yc, a, n):
            return yc + sign * a * j ** n
        p0 = [y_c0, max(abs(y.max() - y.min()), 1e-3) / max(J.max() ** 0.5, 1e-12), 0.5]
        bounds = ([-np.inf, 0.0, 0.02], [np.inf, np.inf, 3.0])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "covariance could not be estimated": errors come out inf
            popt, pcov = curve_fit(model, J, y, p0=p0, sigma=sigma, absolute_sigma=weighted,
                                   bounds=bounds, maxfev=20000)
    except (RuntimeError, ValueError) as e:
        return {"failed": str(e)}
    perr = np.sqrt(np.abs(np.diag(pcov))) if np.all(np.isfinite(pcov)) else np.full(len(popt), np.inf)
    resid = (y - model(J, *popt)) / (sigma if weighted else 1.0)
    values = list(popt) + ([n_fixed] if fixed else [])
    errors = list(perr) + ([0.0] if fixed else [])
    return {"values": values, "errors": errors, "fixed": fixed, "weighted": weighted,
            "dof": npts - nparams, "chi2": float(np.sum(resid ** 2)),
            "model": (lambda j, v=values: v[0] + sign * v[1] * np.asarray(j) ** v[2])}


def _pm(value, error, digits=3):
    if not np.isfinite(error):
        return f"{value:.{digits}f} ± ?"
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def describe_fit(fit, names):
    if fit is None:
        return "too few points to fit"
    if "failed" in fit:
        return f"fit failed: {fit['failed']}"
    yc, a, n = names
    v, e = fit["values"], fit["errors"]
    expo = f"{n} = {v[2]:.2f} (fixed)" if fit["fixed"] else f"{n} = {_pm(v[2], e[2], 2)}"
    return f"{yc} = {_pm(v[0], e[0])}, {a} = {_pm(v[1], e[1])}, {expo}"


# --------------------------------------------------------------------------

def fit_from_strain(f, point, name):
    """Where the point's relaxation fit starts (0 for files before [relaxation])."""
    key = f"points/p{point:04d}/ensemble/fits/{name}"
    return float(f[key].attrs.get("fit_from_strain", 0.0)) if key in f else 0.0


def relaxation_strain(f, point, name):
    """The relaxation strain of the exponential fit of the ensemble series
    (/points/pNNNN/ensemble/fits/<name>), NaN if absent or not converged."""
    key = f"points/p{point:04d}/ensemble/fits/{name}"
    if key not in f:
        return float("nan")
    attrs = f[key].attrs
    try:
        names = [_text(n) for n in attrs["parameters"]]
        values = np.asarray(attrs["values"], dtype=float)
        if not int(attrs.get("converged", 0)):
            return float("nan")
        idx = names.index("G_X") if "G_X" in names else len(values) - 1
        return float(values[idx])
    except (KeyError, ValueError, IndexError):
        return float("nan")


def steady_state_flags(r):
    """Why a point may not be in steady state (PHYSICS.md section 5: bulk and
    wall stresses must agree at steady state; imposed pressure = 1)."""
    flags = []
    if np.isfinite(r["pressure"]) and abs(r["pressure"] - 1.0) > 0.1:
        flags.append(f"bulk pressure {r['pressure']:.2f} != imposed 1")
    if np.isfinite(r["wall_pressure"]) and abs(r["wall_pressure"] - 1.0) > 0.1:
        flags.append(f"wall pressure {r['wall_pressure']:.2f} != imposed 1")
    # Three relaxation strains after the fit's start: within e^-3 of steady.
    settled = r.get("phi_fit_from", 0.0) + 3 * r["gamma_phi"]
    if np.isfinite(r["gamma_phi"]) and np.isfinite(r["start"]) and settled > r["start"]:
        flags.append(f"phi relaxes over strain {r['gamma_phi']:.2g}: not settled by start_strain")
    return flags


def _friction_style(mu_p, index):
    colour = {0.0: "C0", 0.4: "C3"}.get(round(mu_p, 6), f"C{(index + 4) % 10}")
    return colour


def _published(mu_p):
    for key, val in PUBLISHED_2D.items():
        if math.isclose(mu_p, key, abs_tol=1e-9):
            return val
    return None


def collect(path, f):
    cols = read_table(f, path, required=("mu", "phi"),
                      optional=("mu_stderr", "phi_stderr", "replicas_ok", "pressure", "wall_pressure",
                                "viscous_number"))
    rows = []
    skipped = 0
    for i, scene in enumerate(cols["scene"]):
        kind = scene_value(scene, "drive.kind", "steady")
        control = scene_value(scene, "drive.control", "inertial_number")
        if kind != "steady" or control != "viscous_number":
            skipped += 1
            continue
        if "replicas_ok" in cols and cols["replicas_ok"][i] < 1:
            print(f"plot_mu_of_j: point {int(cols['point'][i])}: no completed replica, left out",
                  file=sys.stderr)
            continue
        J = scene_value(scene, "drive.viscous_number")
        mu_p = scene_value(scene, "contact.friction")
        if J is None or mu_p is None:
            raise InputError(f"{path}: point {int(cols['point'][i])}'s scene lacks drive.viscous_number "
                             f"or contact.friction")
        get = lambda c: float(cols[c][i]) if c in cols else float("nan")  # noqa: E731
        rows.append(dict(point=int(cols["point"][i]), mu_p=float(mu_p), J=float(J),
                         mu=get("mu"), dmu=get("mu_stderr"), phi=get("phi"), dphi=get("phi_stderr"),
                         pressure=get("pressure"), wall_pressure=get("wall_pressure"),
                         J_bulk=get("viscous_number"),
                         start=get("sampling_start_strain"),
                         gamma_phi=relaxation_strain(f, int(cols["point"][i]), "phi"),
                         phi_fit_from=fit_from_strain(f, int(cols["point"][i]), "phi")))
    if not rows:
        raise InputError(f"{path}: no steady-shear point under viscous-number control "
                         f"(drive.kind = \"steady\", drive.control = \"viscous_number\"); "
                         f"{skipped} other point(s) skipped. Is this a suspension (overdamped) sweep?")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default="results/mu_of_j.h5", help="sweep results file "
                    "(default results/mu_of_j.h5)")
    ap.add_argument("-o", "--output", default=None, help="figure file (default: the input's name with .png)")
    ap.add_argument("--exponent", type=float, default=None,
                    help="fix the exponents n and m of the fits at this value (default: fitted, "
                    f"or {DEFAULT_EXPONENT} with fewer than 4 points)")
    ap.add_argument("--exclude-unsteady", action="store_true",
                    help="leave the points flagged as possibly not steady out of the fits")
    ap.add_argument("--dpi", type=int, default=130)
    args = ap.parse_args(argv)
    output = args.output or default_output(args.file)
    loaded = load_sweep(args.file, collect, "plot_mu_of_j")
    if loaded is None:
        return 1
    rows, (name, commit, reps) = loaded

    frictions = sorted({r["mu_p"] for r in rows})
    fig = Figure(figsize=(15, 6.4), layout="constrained")
    ax_mu, ax_phi, ax_eta = fig.subplots(1, 3)
    print(f"{name} ({args.file}, rheo2d {commit}, {reps} replicas per point)")
    print(f"{'mu_p':>5} {'J':>8} {'mu':>16} {'phi':>18} {'eta/eta_f':>10} {'P_bulk':>7} {'P_wall':>7} "
          f"{'G_phi':>6} {'start':>5}")
    n_flagged = 0
    band_handles = []
    jmin = min(r["J"] for r in rows)
    jmax = max(r["J"] for r in rows)
    jline = np.logspace(np.log10(jmin) - 0.3, np.log10(jmax) + 0.1, 200)
    for k, mu_p in enumerate(frictions):
        sel = sorted((r for r in rows if r["mu_p"] == mu_p), key=lambda r: r["J"])
        a = {key: np.array([r[key] for r in sel]) for key in sel[0]}
        c = _friction_style(mu_p, k)
        eta = a["mu"] / a["J"]
        deta = a["dmu"] / a["J"]
        unsteady = np.zeros(len(sel), dtype=bool)
        for i, (r, e) in enumerate(zip(sel, eta)):
            flags = steady_state_flags(r)
            unsteady[i] = bool(flags)
            flag = ("  <- not steady? " + "; ".join(flags)) if flags else ""
            print(f"{mu_p:5.2f} {r['J']:8.4g} {r['mu']:8.4f} ± {r['dmu']:6.4f} {r['phi']:9.5f} ± "
                  f"{r['dphi']:6.5f} {e:10.4g} {r['pressure']:7.3f} {r['wall_pressure']:7.3f} "
                  f"{r['gamma_phi']:6.2f} {r['start']:5.3g}{flag}")
        n_flagged += int(unsteady.sum())
        use = ~unsteady if args.exclude_unsteady else np.ones(len(sel), dtype=bool)
        fit_mu = fit_power_law(a["J"][use], a["mu"][use], a["dmu"][use], +1, args.exponent)
        fit_phi = fit_power_law(a["J"][use], a["phi"][use], a["dphi"][use], -1, args.exponent)
        d_mu = describe_fit(fit_mu, ("mu_c", "a", "n"))
        d_phi = describe_fit(fit_phi, ("phi_c", "b", "m"))
        print(f"  mu_p = {mu_p:g}: mu  = mu_c + a J^n:   {d_mu}")
        print(f"  mu_p = {mu_p:g}: phi = phi_c - b J^m:  {d_phi}")
        for fit, label in ((fit_mu, "mu"), (fit_phi, "phi")):
            if fit and "values" in fit:
                w = "weighted by the ensemble stderr" if fit["weighted"] else "unweighted (no stderr)"
                print(f"      ({label}: {w}, chi2 = {fit['chi2']:.3g}, dof = {fit['dof']})")

        lbl = rf"$\mu_p = {mu_p:g}$"
        for ax, x, y, dx, dy in ((ax_mu, a["J"], a["mu"], None, a["dmu"]),
                                 (ax_phi, a["J"], a["phi"], None, a["dphi"]),
                                 (ax_eta, a["phi"], eta, a["dphi"], deta)):
            ax.errorbar(x, y, xerr=None if dx is None else np.nan_to_num(dx), yerr=np.nan_to_num(dy),
                        fmt="none", ecolor=c, capsize=3)
            if (~unsteady).any():
                ax.plot(x[~unsteady], y[~unsteady], "o", color=c, label=lbl)
            if unsteady.any():
                ax.plot(x[unsteady], y[unsteady], "o", mfc="white", mec=c,
                        label=lbl + " not steady?" + (" (not fitted)" if args.exclude_unsteady else ""))
        if fit_mu and "values" in fit_mu:
            ax_mu.plot(jline, fit_mu["model"](jline), "-", color=c, lw=1.2,
                       label=f"{lbl} fit: " + d_mu.replace("mu_c", r"$\mu_c$"))
        if fit_phi and "values" in fit_phi:
            ax_phi.plot(jline, fit_phi["model"](jline), "-", color=c, lw=1.2,
                        label=f"{lbl} fit: " + d_phi.replace("phi_c", r"$\phi_c$"))
        if fit_mu and fit_phi and "values" in fit_mu and "values" in fit_phi:
            ax_eta.plot(fit_phi["model"](jline), fit_mu["model"](jline) / jline, "-", color=c, lw=1.2,
                        label=rf"$\mu_p = {mu_p:g}$ fits: $\mu(J)/J$ against $\phi(J)$")
        pub = _published(mu_p)
        if pub is not None:
            (m0, m1), (p0, p1), cite = pub
            kw = dict(color=c, alpha=0.15, lw=0, zorder=0)
            ax_mu.axhspan(m0, m1, **kw)
            ax_phi.axhspan(p0, p1, **kw)
            ax_eta.axvspan(p0, p1, **kw)
            mu_txt = f"{m0:.2f}–{m1:.2f}" if m1 - m0 > 0.025 else f"{0.5 * (m0 + m1):.2f}"
            band_handles.append(Patch(color=c, alpha=0.3, lw=0,
                                      label=rf"published 2D (approx.), $\mu_p = {mu_p:g}$: "
                                      rf"$\mu_c \approx$ {mu_txt}, $\phi_c \approx {0.5 * (p0 + p1):.2f}$"
                                      f"\n({cite})"))

    if n_flagged:
        print(f"plot_mu_of_j: warning: {n_flagged} point(s) may not be in steady state (see above); "
              f"they are drawn with open symbols", file=sys.stderr)
    ax_mu.set_xscale("log")
    ax_phi.set_xscale("log")
    ax_eta.set_yscale("log")
    ax_mu.set_xlabel(r"viscous number $J = \eta_f\dot\gamma/P$")
    ax_phi.set_xlabel(r"viscous number $J = \eta_f\dot\gamma/P$")
    ax_mu.set_ylabel(r"$\mu = \langle\tau\rangle/\langle p\rangle$ (bulk)")
    ax_phi.set_ylabel(r"packing fraction $\phi$ (bulk)")
    ax_eta.set_xlabel(r"packing fraction $\phi$")
    ax_eta.set_ylabel(r"$\eta/\eta_f = \mu/J$")
    ax_mu.set_title(r"(a) friction law $\mu(J)$", loc="left")
    ax_phi.set_title(r"(b) dilatancy law $\phi(J)$", loc="left")
    ax_eta.set_title(r"(c) viscosity (shaded: published $\phi_c$)", loc="left")
    for ax in (ax_mu, ax_phi, ax_eta):
        h, _ = ax.get_legend_handles_labels()
        ax.legend(handles=h + (band_handles if ax is not ax_eta else []), fontsize="x-small",
                  loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    plain_log_labels(ax_eta)
    fig.suptitle(f"{name} - rheo2d {commit}, {reps} replicas per point; error bars: ensemble stderr",
                 fontsize="medium")
    try:
        fig.savefig(output, dpi=args.dpi)
    except OSError as e:
        print(f"plot_mu_of_j: error: cannot write {output}: {e}", file=sys.stderr)
        return 1
    print(f"wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
