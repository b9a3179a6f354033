"""Reading of rheo2d sweep results files for the Paper I figure scripts
(paper1_arrest.py, paper1_friction.py, paper1_viscosity.py).

Everything here reads results only (docs/results-layout.md, "Results file of a
sweep"):

  open_sweep(path)      the file, checked to be a "rheo2d-sweep" (root
                        attribute rheo2d_format) of a version these scripts
                        read (tools/plot_mu_of_j.py's open_sweep);
  read_points(f, path)  one Point per /points/pNNNN: its resolved scene
                        (/points/pNNNN/scene_toml, parsed with tomllib and
                        flattened to "contact.friction" etc.: the friction,
                        preparation and drive come from here, not from the
                        point's attributes), its ensemble summary
                        (ensemble/summary/{names, mean, stderr, count}), and on
                        request its ensemble time series and relaxation fits;
  relaxation_fit(g)     an ensemble/fits/<series> group as a dict: X_inf, X0,
                        G_X with their errors (the larger of the covariance and
                        the bootstrap error), detectable, verdict;
  cross_fit(f, path, n) a /fits/<n> group (a sweep file's [[fit]] table) with
                        its per-group subgroups gNNN;
  save(fig, stem)       STEM.png (small, for docs) and STEM.pdf.

Errors in the input raise InputError; the scripts print it as one line,
"PROG: error: ...", and exit with 2 (run()).
"""
import math
import os
import re
import sys
import tomllib
from dataclasses import dataclass, field

import h5py
import numpy as np

_TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, _TOOLS)
sys.dont_write_bytecode = True  # no __pycache__ in tools/ for the import below
from plot_mu_of_j import InputError, _text, open_sweep  # noqa: E402,F401  (re-exported)
from paper2_data import flatten  # noqa: E402  (a resolved scene as dotted keys)

REPO = os.path.dirname(_TOOLS)
FIGURE_DIR = os.path.join(REPO, "docs", "figures", "paper1")
DPI = 110
RELAXATION_PARAMETERS = ("X_inf", "X0", "G_X")


def default_stem(name):
    """docs/figures/paper1/NAME of the repository (no extension)."""
    return os.path.join(FIGURE_DIR, name)


def run(prog, main, argv=None):
    """main(argv) with an InputError printed as one line and exit code 2."""
    try:
        return main(argv)
    except InputError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2


# --------------------------------------------------------------------------
# The file

def sweep_name(f):
    prov = f["provenance"].attrs if "provenance" in f else {}
    return _text(prov.get("name", "sweep"))


def sweep_commit(f):
    prov = f["provenance"].attrs if "provenance" in f else {}
    return _text(prov.get("git_commit", "?"))


def is_quick(name):
    return name.endswith("_quick")


def quick_tag(*names):
    """" [quick]" when any of the sweeps' names ends with _quick, else ""."""
    return " [quick]" if any(is_quick(n) for n in names) else ""


# --------------------------------------------------------------------------
# Points

@dataclass
class Point:
    index: int
    name: str                      # "p0003"
    scene: dict                    # resolved scene, flattened
    summary: dict                  # name -> (mean, stderr, count)
    timeseries: dict = field(default_factory=dict)   # name -> array (strain, s2, s2_stderr, ...)
    fits: dict = field(default_factory=dict)         # series -> relaxation_fit dict
    replicas_ok: int = 0

    def get(self, key, default=None):
        return self.scene.get(key, default)

    def num(self, key, default=math.nan):
        v = self.scene.get(key, default)
        try:
            return float(v)
        except (TypeError, ValueError):
            return default

    @property
    def friction(self):
        return self.num("contact.friction")

    @property
    def prep(self):
        return str(self.get("preparation.kind", "random"))

    @property
    def amplitude(self):
        return self.num("drive.amplitude")

    @property
    def J(self):
        """The imposed viscous number of the drive (J' of an oscillatory one)."""
        return self.num("drive.viscous_number")

    @property
    def drive(self):
        return str(self.get("drive.kind", "steady"))

    def value(self, name):
        """(mean, stderr) of an ensemble summary quantity; NaN if absent."""
        m, e, _ = self.summary.get(name, (math.nan, math.nan, 0))
        return m, e


def relaxation_fit(g):
    """An ensemble/fits/<series> group: {"X_inf", "X0", "G_X"} and their errors
    "dX_inf", ... (the larger of covariance and bootstrap), "detectable"
    (bool; from the attribute, or for files without it (format 2): converged with
    finite values), "verdict", "converged", "message", "fit_from_strain" (0 for
    files before it), "fitted_strain" (the strain the fit spans) and "raw": the optimiser's fit_values (diagnosis only; None if absent)."""
    a = g.attrs
    names = [_text(n) for n in a["parameters"]]
    values = np.asarray(a["values"], dtype=float)
    errors = np.asarray(a["errors"], dtype=float)
    boot = np.asarray(a["bootstrap_errors"], dtype=float) if "bootstrap_errors" in a else np.full_like(errors, np.nan)
    converged = bool(int(a["converged"])) if "converged" in a else False
    out = {"converged": converged, "message": _text(a["message"]) if "message" in a else ""}
    for n, v, e, b in zip(names, values, errors, boot):
        out[n] = float(v)
        out["d" + n] = float(np.nanmax([e, b])) if np.isfinite([e, b]).any() else math.nan
    if "detectable" in a:
        out["detectable"] = bool(int(a["detectable"]))
        out["verdict"] = _text(a["verdict"]) if "verdict" in a else ("relaxes" if out["detectable"] else
                                                                     "no detectable relaxation")
    else:
        out["detectable"] = converged and all(np.isfinite(out.get(n, math.nan)) for n in RELAXATION_PARAMETERS)
        out["verdict"] = "relaxes" if out["detectable"] else f"no relaxation fit: {out['message']}"
    out["fit_from_strain"] = float(a["fit_from_strain"]) if "fit_from_strain" in a else 0.0
    if "fit_to_strain" in a:
        out["fitted_strain"] = float(a["fit_to_strain"]) - out["fit_from_strain"]
    else:  # format 3: the fit spanned the run
        out["fitted_strain"] = float(a["simulated_strain"]) if "simulated_strain" in a else math.nan
    out["raw"] = (dict(zip(names, np.asarray(a["fit_values"], dtype=float))) if "fit_values" in a else None)
    return out


def relax_curve(fit, G):
    """X(G) = X_inf + (X0 - X_inf) exp(-(G - G_0) / G_X) of a fit's reported
    values, G_0 its fit_from_strain (NaN before G_0: the fit says nothing there)."""
    G = np.asarray(G, dtype=float)
    g0 = fit.get("fit_from_strain", 0.0)
    inside = G >= g0 - 1e-9  # as the store's window
    out = np.full(G.shape, np.nan)
    out[inside] = fit["X_inf"] + (fit["X0"] - fit["X_inf"]) * np.exp(-(G[inside] - g0) / fit["G_X"])
    return out


def read_points(f, path, timeseries=False, fits=False, series=()):
    """Every /points/pNNNN with a completed replica, as Points (sorted by
    index). timeseries: also ensemble/timeseries (every dataset); fits: also
    ensemble/fits/<s> for s in `series` (required)."""
    if "points" not in f or not isinstance(f["points"], h5py.Group):
        raise InputError(f"{path}: no /points group (an incomplete sweep file?)")
    out = []
    for name in sorted(f["points"]):
        g = f["points"][name]
        where = f"{path}: /points/{name}"
        if "scene_toml" not in g:
            raise InputError(f"{where} has no scene_toml")
        try:
            scene = flatten(tomllib.loads(_text(g["scene_toml"][()])))
        except tomllib.TOMLDecodeError as e:
            raise InputError(f"{where}/scene_toml is not valid TOML: {e}") from None
        ok = int(g.attrs.get("replicas_ok", 1))
        if ok < 1:
            print(f"{os.path.basename(path)} {name}: no completed replica, left out", file=sys.stderr)
            continue
        if "ensemble/summary" not in g:
            raise InputError(f"{where} has no ensemble/summary")
        s = g["ensemble/summary"]
        try:
            names = [_text(n) for n in s["names"][()]]
            mean = np.asarray(s["mean"][()], dtype=float)
            err = np.asarray(s["stderr"][()], dtype=float)
            count = np.asarray(s["count"][()], dtype=float) if "count" in s else np.full(len(names), ok)
        except KeyError as e:
            raise InputError(f"{where}/ensemble/summary lacks {e}") from None
        summary = {n: (float(m), float(e), int(c)) for n, m, e, c in zip(names, mean, err, count)}
        p = Point(int(g.attrs.get("index", int(name[1:]))), name, scene, summary, replicas_ok=ok)
        if timeseries:
            if "ensemble/timeseries" not in g:
                raise InputError(f"{where} has no ensemble/timeseries")
            ts = g["ensemble/timeseries"]
            p.timeseries = {k: np.asarray(ts[k][()], dtype=float) for k in ts
                            if isinstance(ts[k], h5py.Dataset) and ts[k].ndim == 1}
        if fits:
            for k in series:
                key = f"ensemble/fits/{k}"
                if key not in g:
                    raise InputError(f"{where} has no {key} (not an ellipse sweep, or a file without the "
                                     f"relaxation fits?)")
                p.fits[k] = relaxation_fit(g[key])
        out.append(p)
    if not out:
        raise InputError(f"{path}: no point with a completed replica")
    return sorted(out, key=lambda p: p.index)


# --------------------------------------------------------------------------
# Cross-point fits (/fits/<name>, a sweep file's [[fit]] tables)

def parse_group_label(label):
    """'drive.viscous_number = 0.1, preparation.kind = presheared' ->
    {'drive.viscous_number': 0.1, 'preparation.kind': 'presheared'}
    (numbers as floats; '(one group)' and the like -> {})."""
    out = {}
    for part in re.split(r",\s*(?=[A-Za-z_][\w.]*\s*=)", label):
        if "=" not in part:
            continue
        k, v = (s.strip() for s in part.split("=", 1))
        v = v.strip('"')
        try:
            out[k] = float(v)
        except ValueError:
            out[k] = v
    return out


def cross_fit(f, path, name):
    """/fits/<name>: {"attrs": {quantity, axis, model, normalise, parameters,
    group_by}, "groups": [ {label, by (parsed label), values, errors, chi2,
    dof, converged, weighted, message, reference, reference_stderr, point, x,
    value, value_stderr, y, y_stderr, used, excluded}, ... ]}."""
    key = f"fits/{name}"
    if "fits" not in f:
        raise InputError(f"{path}: no /fits group (the sweep file has no [[fit]] tables, or the file is of "
                         f"format 2); expected /fits/{name}")
    if key not in f:
        raise InputError(f"{path}: no /{key} (it has /fits/{{{', '.join(sorted(f['fits']))}}})")
    g = f[key]
    attrs = {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in g.attrs.items()}
    attrs["parameters"] = [_text(p) for p in g.attrs.get("parameters", [])]
    groups = []
    for sub in sorted(k for k in g if isinstance(g[k], h5py.Group)):
        s = g[sub]
        a = s.attrs
        grp = {"name": sub, "label": _text(a.get("group", "")),
               "values": np.asarray(a.get("values", []), dtype=float),
               "errors": np.asarray(a.get("errors", []), dtype=float),
               "chi2": float(a.get("chi2", math.nan)), "dof": int(a.get("dof", -1)),
               "converged": bool(int(a.get("converged", 0))), "weighted": bool(int(a.get("weighted", 0))),
               "message": _text(a.get("message", "")),
               "reference": float(a.get("reference", math.nan)),
               "reference_stderr": float(a.get("reference_stderr", math.nan))}
        grp["by"] = parse_group_label(grp["label"])
        try:
            for d in ("x", "value", "value_stderr", "y", "y_stderr"):
                grp[d] = np.asarray(s[d][()], dtype=float)
            grp["point"] = np.asarray(s["point"][()], dtype=int)
            grp["used"] = np.asarray(s["used"][()], dtype=int).astype(bool)
            grp["excluded"] = [_text(e) for e in s["excluded"][()]]
        except KeyError as e:
            raise InputError(f"{path}: /{key}/{sub} lacks the dataset {e}") from None
        grp["ok"] = (grp["converged"] and len(grp["values"]) == len(attrs["parameters"])
                     and bool(np.all(np.isfinite(grp["values"]))))
        groups.append(grp)
    if not groups:
        raise InputError(f"{path}: /{key} has no group gNNN")
    return {"name": name, "attrs": attrs, "groups": groups}


def power_law(x, a, beta, c):
    """The cross-point model y = a x^(-beta) + c."""
    return a * np.asarray(x, dtype=float) ** (-beta) + c


def group_param(grp, attrs, name):
    """(value, error) of a parameter of a cross-point fit group."""
    k = attrs["parameters"].index(name)
    return float(grp["values"][k]), float(grp["errors"][k])


def friction_group(fit, mu_p):
    """The group of a cross-point fit whose label has contact.friction = mu_p."""
    for grp in fit["groups"]:
        v = grp["by"].get("contact.friction")
        if isinstance(v, float) and math.isclose(v, mu_p, rel_tol=1e-9, abs_tol=1e-12):
            return grp
    return None


# --------------------------------------------------------------------------
# Output

def pm(v, e, fmt="{:.3g}"):
    """'v ± e' (no '± nan' when the error is missing)."""
    if not np.isfinite(v):
        return "nan"
    s = fmt.format(v)
    return s + (" ± " + "{:.2g}".format(e) if np.isfinite(e) else "")


def plain_log_ticks(ax):
    """Log axes labelled with plain numbers (0.1, 1, 10), minor ticks at 2 and
    5 too (axes of a decade or two have few major ticks)."""
    from matplotlib.ticker import FuncFormatter

    def major(v, _):
        return f"{v:g}"

    def minor(v, _):
        if v <= 0:
            return ""
        lead = v / 10 ** math.floor(math.log10(v) + 1e-9)
        return f"{v:g}" if round(lead, 6) in (2.0, 5.0) else ""

    for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
        if scale == "log":
            axis.set_major_formatter(FuncFormatter(major))
            axis.set_minor_formatter(FuncFormatter(minor))
    ax.tick_params(which="minor", labelsize=7)


def save(fig, stem, dpi=DPI):
    """STEM.png (for docs) and STEM.pdf; prints both with the PNG's size."""
    d = os.path.dirname(stem)
    if d:
        os.makedirs(d, exist_ok=True)
    try:
        fig.savefig(stem + ".png", dpi=dpi)
        fig.savefig(stem + ".pdf")
    except OSError as e:
        raise InputError(f"cannot write {stem}.png/.pdf: {e}") from None
    print(f"wrote {stem}.png ({os.path.getsize(stem + '.png') / 1024:.0f} kB), {stem}.pdf")
