"""Labelled inputs of the Paper II figure scripts (paper2_profiles.py, paper2_stress.py).

An input is given on the command line as

    LABEL=FILE[:SELECTOR]

LABEL names the curve set in the legend ("Couette", "gravity flow", "HM", ...),
FILE is a results file, SELECTOR an optional comma-separated list of
KEY=VALUE conditions on the resolved scene of each point
("contact.friction=0.4,gravity.g_star=0.0348"; numbers compare to a relative
1e-9, strings exactly). Without a selector every point of the file is kept.

Each file is read by the loader of its `rheo2d_format` root attribute (LOADERS
below): "rheo2d-sweep" (per point the ensemble profiles with their `_stderr`
and the ensemble summary, docs/results-layout.md, "Results file of a sweep")
"rheo2d-run" (one replica: its steady-state profiles, standard errors
taken as zero, and its summary) and "rheo2d-iterate" (the Iterative method:
per point the last round's ensemble profiles, and the final force profile in
`force`; docs/results-layout.md, "Results file of an iteration"). Another layout is one more function
returning Entry objects, registered in LOADERS under its format name.
"""
import math
import os
import sys
import tomllib
from dataclasses import dataclass, field

import h5py
import numpy as np


@dataclass
class Entry:
    """One curve: a sweep point (or a run) of a labelled input."""
    label: str
    source: str                     # "file.h5 p0003"
    params: dict                    # resolved scene, flattened: {"contact.friction": 0.4, ...}
    profiles: dict = field(default_factory=dict)   # field -> (mean, stderr) arrays over bins
    summary: dict = field(default_factory=dict)    # name -> (mean, error)
    replicas: int = 1
    # rheo2d-iterate: the final force profile, {"y", "F", "F_err", "F_reduced",
    # "F_reduced_err", "bulk": (first, last)}, the point's Couette profiles and
    # the last round's psi_b - psi_b^C as the iteration paired it (replica by
    # replica), {"y", "mean", "err"}.
    force: dict = field(default_factory=dict)
    couette: dict = field(default_factory=dict)
    deviation: dict = field(default_factory=dict)

    def get(self, key, default=None):
        return self.params.get(key, default)

    def profile(self, name):
        """(y, mean, stderr) over the bins where the field is finite."""
        y = self.profiles["y"][0]
        m, e = self.profiles[name]
        ok = np.isfinite(m)
        return y[ok], m[ok], np.nan_to_num(e[ok])

    def scalar(self, name):
        return self.summary.get(name, (math.nan, math.nan))


def flatten(table, prefix=""):
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(flatten(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


def _text(x):
    return x.decode() if isinstance(x, bytes) else str(x)


def _summary(names, mean, err):
    return {_text(n): (float(m), float(e)) for n, m, e in zip(names, mean, err)}


def load_sweep(label, path, f):
    entries = []
    for name in sorted(f["points"]):
        g = f["points"][name]
        params = flatten(tomllib.loads(_text(g["scene_toml"][()])))
        e = g["ensemble"]
        prof = {}
        for k in e["profiles"]:
            if k.endswith("_stderr"):
                continue
            m = e["profiles"][k][()]
            s = e["profiles"][k + "_stderr"][()] if k + "_stderr" in e["profiles"] else np.zeros_like(m)
            prof[k] = (m, s)
        s = e["summary"]
        entries.append(Entry(label, f"{path} {name}", params, prof,
                             _summary(s["names"][()], s["mean"][()], s["stderr"][()]),
                             int(g.attrs.get("replicas_ok", 1))))
    return entries


def load_run(label, path, f):
    params = flatten(tomllib.loads(_text(f["provenance/scene_toml"][()])))
    prof = {k: (f["profiles"][k][()], np.zeros_like(f["profiles"][k][()]))
            for k in f["profiles"] if f["profiles"][k].ndim == 1}
    s = f["summary"]
    return [Entry(label, path, params, prof,
                  _summary(s["names"][()], s["mean"][()], s["stderr"][()]), 1)]


def _profiles_of(group):
    return {k: (group[k][()], group[k + "_stderr"][()] if k + "_stderr" in group else np.zeros_like(group[k][()]))
            for k in group if not k.endswith("_stderr")}


def load_iterate(label, path, f):
    """One entry per point: its last round (the force it converged to) with
    the final force profile; a point without a finished round is skipped and
    an unconverged one reported (stderr). The summary's
    restoring_force_big_reduced is the bulk mean of F_b / (m_b g0) with the
    mean of its errors, and its _sd the spread over the bulk bins (the HM's is
    a spread over time), so an IM point sits with the HM's in F*-vs-g*."""
    entries = []
    for name in sorted(f["points"]):
        g = f["points"][name]
        status = _text(g.attrs.get("status", ""))
        if not len(g["rounds"]):
            print(f"{path} {name}: skipped, no round finished ({status})", file=sys.stderr)
            continue
        if not int(g.attrs.get("converged", 0)):
            print(f"{path} {name}: {status}", file=sys.stderr)
        params = flatten(tomllib.loads(_text(g["scene_toml"][()])))
        last = sorted(g["rounds"])[-1]
        fin = g["final"]
        lo, hi = int(fin.attrs["bulk_first"]), int(fin.attrs["bulk_last"])
        force = {"y": fin["y"][()], "F": fin["force_big"][()], "F_err": fin["force_big_error"][()],
                 "F_reduced": fin["force_big_reduced"][()], "F_reduced_err": fin["force_big_reduced_error"][()],
                 "bulk": (lo, hi)}
        bulk = force["F_reduced"][lo:hi]
        summary = {"restoring_force_big_reduced": (float(np.mean(bulk)), float(np.mean(force["F_reduced_err"][lo:hi]))),
                   "restoring_force_big_reduced_sd": (float(np.std(bulk)), 0.0)}
        r = g["rounds"][last]
        deviation = {"y": r["profiles/y"][()], "mean": r["deviation"][()], "err": r["deviation_error"][()]}
        entries.append(Entry(label, f"{path} {name} {last}", params, _profiles_of(r["profiles"]),
                             summary, int(r.attrs["replicas"]), force, _profiles_of(g["couette/profiles"]),
                             deviation))
    return entries


LOADERS = {"rheo2d-sweep": load_sweep, "rheo2d-run": load_run, "rheo2d-iterate": load_iterate}


def _same(a, b):
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        try:
            b = float(b)
        except ValueError:
            return False
        return math.isclose(float(a), b, rel_tol=1e-9, abs_tol=1e-12)
    return _text(a) == _text(b).strip('"')


def parse_selector(text):
    conds = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        if "=" not in part:
            sys.exit(f"selector '{part}': expected KEY=VALUE")
        k, v = part.split("=", 1)
        conds.append((k.strip(), v.strip()))
    return conds


def matches(entry, conds):
    return all(k in entry.params and _same(entry.params[k], v) for k, v in conds)


def load_input(spec):
    """LABEL=FILE[:SELECTOR] -> list of Entry (exits with a message if nothing matches)."""
    if "=" not in spec:
        sys.exit(f"input '{spec}': expected LABEL=FILE[:SELECTOR]")
    label, rest = spec.split("=", 1)
    path, sel = rest, ""
    if not os.path.exists(path) and ":" in rest:
        path, sel = rest.rsplit(":", 1) if rest.count(":") == 1 else rest.split(":", 1)
    if not os.path.exists(path):
        sys.exit(f"input '{label}': no file '{path}'")
    with h5py.File(path, "r") as f:
        fmt = _text(f.attrs.get("rheo2d_format", ""))
        if fmt not in LOADERS:
            sys.exit(f"{path}: format '{fmt}' has no loader (known: {', '.join(LOADERS)})")
        entries = LOADERS[fmt](label, path, f)
    conds = parse_selector(sel)
    kept = [e for e in entries if matches(e, conds)]
    if not kept:
        sys.exit(f"input '{label}': no point of {path} matches '{sel}'")
    return kept


def deviation_from(entry, y_ref, psi_ref, err_ref):
    """(y, psi_b - psi_b^C, error) of an entry against a reference profile.

    An iteration entry gives its own, paired replica by replica. Otherwise the
    two are compared bin by bin when they have the same bins (the bins are
    fractions of each run's own gap, so the wall layers line up), and
    interpolated by height only when the grids differ."""
    if entry.deviation:
        d = entry.deviation
        return d["y"], d["mean"], np.nan_to_num(d["err"])
    y = entry.profiles["y"][0]
    psi, err = entry.profiles["psi_big"]
    if len(y_ref) == len(y):
        ref, ref_err = np.asarray(psi_ref), np.asarray(err_ref)
    else:
        ref = np.interp(y, y_ref, psi_ref, left=np.nan, right=np.nan)
        ref_err = np.interp(y, y_ref, err_ref, left=np.nan, right=np.nan)
    ok = np.isfinite(ref) & np.isfinite(psi)
    return y[ok], (psi - ref)[ok], np.hypot(np.nan_to_num(err), np.nan_to_num(ref_err))[ok]


def gravity_of(entry):
    """g* of the point, 0 without gravity."""
    return 0.0 if entry.get("gravity.kind", "none") == "none" else float(entry.get("gravity.g_star", 0.0))


def save(fig, stem):
    """stem.png (small, for docs) and stem.pdf."""
    d = os.path.dirname(stem)
    if d:
        os.makedirs(d, exist_ok=True)
    fig.savefig(stem + ".png", dpi=90)
    fig.savefig(stem + ".pdf")
    print(f"wrote {stem}.png, {stem}.pdf")
