#!/usr/bin/python3
"""One figure of one rheo2d run: friction and packing fraction against strain,
and a picture of the final particles.

    plot_run.py results.h5 -o figure.png [--color species|speed]

Uses Debian's python3-h5py, numpy and matplotlib (Agg). The functions are
meant for reuse by other scripts:

    from plot_run import load_run, plot_friction, plot_packing, plot_particles
"""
import argparse
import os
import sys
import tomllib
from dataclasses import dataclass, field

import h5py
import numpy as np
import matplotlib
from matplotlib import patheffects
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch

RUN_FORMAT = "rheo2d-run"
RUN_FORMAT_VERSION = 2  # newest layout this script understands (docs/results-layout.md)

SPECIES_COLOURS = {0: "#3b75af", 1: "#ef8636"}  # small / mono, big
WALL_COLOUR = "#9a9a9a"


class NotARunFile(Exception):
    """The file is missing, not HDF5, not a rheo2d run, or damaged."""


@dataclass
class Run:
    path: str
    provenance: dict = field(default_factory=dict)
    scene: dict = field(default_factory=dict)       # parsed scene TOML ({} if unparsable)
    timeseries: dict = field(default_factory=dict)  # column -> 1D array
    units: dict = field(default_factory=dict)       # column -> unit string
    profiles: dict = field(default_factory=dict)    # field -> 1D array, plus n_samples, bin_width, mean_gap
    summary: dict = field(default_factory=dict)     # name -> (mean, standard error)
    state: dict = field(default_factory=dict)       # final particles (arrays) and box
    # Ellipse runs ({} for discs): "edges" (37,) deg, "pdf" (samples, 36) and
    # "steady" (36,) in 1/deg: the distribution of the folded major-axis angles to y-hat.
    orientation: dict = field(default_factory=dict)


def _text(value):
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def load_run(path):
    """Reads a rheo2d single-run results file; raises NotARunFile with a
    message for the user if it is not one."""
    if not os.path.exists(path):
        raise NotARunFile(f"{path}: no such file")
    if os.path.isdir(path):
        raise NotARunFile(f"{path} is a directory, not a results file")
    if not h5py.is_hdf5(path):
        raise NotARunFile(f"{path} is not an HDF5 file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:  # truncated or unreadable
        raise NotARunFile(f"{path}: cannot open: {e}") from None
    with f:
        fmt = f.attrs.get("rheo2d_format")
        if fmt is None:
            raise NotARunFile(f"{path} is an HDF5 file but not a rheo2d results file")
        if _text(fmt) != RUN_FORMAT:
            raise NotARunFile(f"{path} is a rheo2d '{_text(fmt)}' file, not a single-run results file")
        version = int(f.attrs.get("rheo2d_format_version", 0))
        if version > RUN_FORMAT_VERSION:
            raise NotARunFile(f"{path} has format version {version}; this script reads up to "
                              f"{RUN_FORMAT_VERSION}")
        try:
            return _read(f, path)
        except (KeyError, OSError, ValueError) as e:
            raise NotARunFile(f"{path}: damaged or incomplete rheo2d file: {e}") from None


def _read(f, path):
    run = Run(path=path)
    prov = f["provenance"]
    run.provenance = {k: (_text(v) if isinstance(v, (bytes, str)) else v.item() if hasattr(v, "item") else v)
                      for k, v in prov.attrs.items()}
    run.provenance["scene_toml"] = _text(prov["scene_toml"][()])
    try:
        run.scene = tomllib.loads(run.provenance["scene_toml"])
    except tomllib.TOMLDecodeError:
        run.scene = {}

    ts = f["timeseries"]
    for name in [_text(c) for c in ts.attrs["columns"]]:
        run.timeseries[name] = ts[name][()]
        if "unit" in ts[name].attrs:
            run.units[name] = _text(ts[name].attrs["unit"])

    if "orientation_pdf" in ts:
        pdf = ts["orientation_pdf"]
        run.orientation = {"edges": pdf.attrs["bin_edges"][()], "pdf": pdf[()]}
        if "orientation_pdf" in f["profiles"]:
            run.orientation["steady"] = f["profiles/orientation_pdf"][()]

    pr = f["profiles"]
    run.profiles = {name: pr[name][()] for name in pr if name != "orientation_pdf"}
    run.profiles.update({k: v.item() for k, v in pr.attrs.items()})

    sm = f["summary"]
    names = [_text(n) for n in sm["names"][()]]
    run.summary = dict(zip(names, zip(sm["mean"][()].tolist(), sm["stderr"][()].tolist())))

    part = f["particles/all"]
    box = part["box"]
    st = {"box_x": float(box["edges"][0]), "y_bottom": float(box.attrs["y_bottom"]),
          "y_top": float(box.attrs["y_top"]), "strain": float(part.attrs["strain"]),
          "time": float(part["position/time"][0]), "step": int(part["position/step"][0])}
    pos = part["position/value"][0]
    vel = part["velocity/value"][0]
    st.update(x=pos[:, 0], y=pos[:, 1], vx=vel[:, 0], vy=vel[:, 1])
    for name in ("radius", "species", "id", "group", "theta", "omega"):
        st[name] = part[f"{name}/value"][0]
    # Ellipse runs store the semi-minor axes (radius is then the semi-major one).
    st["minor_radius"] = part["minor_radius/value"][0] if "minor_radius" in part else st["radius"]
    run.state = st
    return run


def sampling_start_strain(run):
    """Strain at which the steady-state averages start, or None if the file
    does not say."""
    if "sampling_start_strain" in run.summary:
        return run.summary["sampling_start_strain"][0]
    value = run.scene.get("sampling", {}).get("start_strain")
    # "auto": the run chose its start; without the summary's entry it had none.
    return float(value) if isinstance(value, (int, float)) else None


def _mark_sampling(ax, run):
    start = sampling_start_strain(run)
    if start is None:
        return
    end = run.timeseries["strain"].max() if len(run.timeseries["strain"]) else start
    ax.axvspan(start, max(start, end), color="0.93", zorder=0, lw=0)
    ax.axvline(start, color="0.45", ls="--", lw=0.9, zorder=1)


def _summary_band(ax, run, name, colour, label=None):
    """Steady-state mean +- standard error over the sampling window."""
    if name not in run.summary:
        return
    mean, err = run.summary[name]
    start = sampling_start_strain(run)
    strain = run.timeseries["strain"]
    x0 = start if start is not None else (strain.min() if len(strain) else 0.0)
    x1 = strain.max() if len(strain) else x0
    # A white halo keeps the mean readable on top of the noisy series.
    ax.plot([x0, x1], [mean, mean], color=colour, lw=1.8, zorder=4,
            path_effects=[patheffects.Stroke(linewidth=3.6, foreground="white"), patheffects.Normal()],
            label=label)
    if err > 0:
        ax.fill_between([x0, x1], mean - err, mean + err, color=colour, alpha=0.3, lw=0, zorder=3)


def plot_friction(ax, run):
    """(a) Bulk and wall friction coefficients against strain."""
    ts = run.timeseries
    _mark_sampling(ax, run)
    ax.plot(ts["strain"], ts["mu"], lw=0.8, color="C0", label=r"bulk $\mu = \tau/p$")
    ax.plot(ts["strain"], ts["wall_mu"], lw=0.8, color="C3", alpha=0.7, label=r"wall $\mu_w$")
    _summary_band(ax, run, "mu", "C0", "steady mean")
    _summary_band(ax, run, "wall_mu", "C3")
    ax.set_ylabel(r"friction coefficient $\mu$")
    ax.legend(loc="upper right", fontsize="small", frameon=True, framealpha=0.85, edgecolor="none")


def plot_packing(ax, run):
    """(b) Bulk packing fraction against strain."""
    ts = run.timeseries
    _mark_sampling(ax, run)
    ax.plot(ts["strain"], ts["phi"], lw=0.9, color="C2", label=r"bulk $\phi$")
    _summary_band(ax, run, "phi", "C2", "steady mean")
    ax.legend(loc="upper right", fontsize="small", frameon=True, framealpha=0.85, edgecolor="none")
    start = sampling_start_strain(run)
    if start is not None:
        ax.annotate("sampling", xy=(start, 0.02), xycoords=("data", "axes fraction"), xytext=(4, 0),
                    textcoords="offset points", fontsize="small", color="0.35")
    ax.set_xlabel(r"shear strain $\gamma$")
    ax.set_ylabel(r"packing fraction $\phi$")


def plot_orientation(ax, run):
    """(d, ellipses) P(theta) of the major axes' folded angle to y-hat: the
    first and the last sample, and the steady-state mean."""
    o = run.orientation
    edges = o["edges"]
    strain = run.timeseries["strain"]
    if len(o["pdf"]):
        ax.stairs(o["pdf"][0], edges, color="0.55", lw=1.0, label=f"first sample (strain {strain[0]:.3g})")
        ax.stairs(o["pdf"][-1], edges, color="C1", lw=1.0, label=f"last sample (strain {strain[-1]:.3g})")
    if "steady" in o:
        ax.stairs(o["steady"], edges, color="C0", lw=1.8, label="steady mean")
    ax.axhline(1 / 180, color="0.3", ls=":", lw=0.9, label="isotropic")
    ax.set_xlim(-90, 90)
    ax.set_xticks(np.arange(-90, 91, 45))
    ax.set_xlabel(r"angle of the major axis to $\hat{y}$, $\theta_e\cdot\hat{y}$ [deg]")
    ax.set_ylabel(r"$P(\theta)$ [1/deg]")
    ax.legend(loc="upper center", fontsize="small", frameon=True, framealpha=0.85, edgecolor="none")


def mean_flow(run):
    """x-velocity of the mean flow at each particle's height: the steady
    profile if there is one, otherwise the final state binned by height."""
    st, pr = run.state, run.profiles
    gap = st["y_top"] - st["y_bottom"]
    if pr.get("n_samples", 0) > 0 and len(pr.get("y", [])) > 1 and gap > 0:
        # Profiles live in a frame that follows the breathing gap.
        y_hat = (st["y"] - st["y_bottom"]) / gap * pr["mean_gap"]
        return np.interp(y_hat, pr["y"], pr["vx"])
    flowing = st["group"] == 0
    if flowing.sum() < 2:
        return np.zeros_like(st["vx"])
    edges = np.linspace(st["y_bottom"], st["y_top"], max(2, int(gap) + 1))
    which = np.clip(np.digitize(st["y"][flowing], edges) - 1, 0, len(edges) - 2)
    sums = np.bincount(which, st["vx"][flowing], len(edges) - 1)
    counts = np.bincount(which, None, len(edges) - 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    ok = counts > 0
    return np.interp(st["y"], centres[ok], sums[ok] / counts[ok])


def plot_particles(ax, run, color="species"):
    """(c) The final particles at true size and orientation (discs, or ellipses
    with major axis at theta; data units, equal aspect),
    periodic images drawn across the x boundary. color: "species" or "speed"
    (|v - mean flow|). Returns the collection (for a colour bar)."""
    st = run.state
    lx = st["box_x"]
    x = np.mod(st["x"], lx) if lx > 0 else st["x"]
    y, r, group = st["y"], st["radius"], st["group"]
    wall = group != 0
    if color == "speed":
        speed = np.hypot(st["vx"] - mean_flow(run), st["vy"])
        values = np.where(wall, np.nan, speed)
    else:
        values = None
        colours = np.array([WALL_COLOUR if w else SPECIES_COLOURS.get(int(s), "C4")
                            for s, w in zip(st["species"], wall)], dtype=object)

    # Discs cut by the periodic boundary reappear on the other side.
    index = np.arange(len(x))
    shifts = [np.zeros(len(x))]
    extra = [index]
    if lx > 0:
        left, right = index[x < r], index[x > lx - r]
        extra += [left, right]
        shifts += [np.full(len(left), lx), np.full(len(right), -lx)]
    idx = np.concatenate(extra)
    dx = np.concatenate(shifts)
    offsets = np.column_stack([x[idx] + dx, y[idx]])
    b = st["minor_radius"]
    coll = EllipseCollection(2 * r[idx], 2 * b[idx], np.degrees(st["theta"][idx]), units="xy", offsets=offsets,
                             offset_transform=ax.transData, linewidths=0.15, edgecolors="0.15")
    if values is None:
        coll.set_facecolors(list(colours[idx]))
    else:
        coll.set_array(np.ma.masked_invalid(values[idx]))
        coll.set_cmap(matplotlib.colormaps["viridis"].with_extremes(bad=WALL_COLOUR))
    ax.add_collection(coll)

    r_max = r.max() if len(r) else 0.5
    ax.set_xlim(0, lx if lx > 0 else 1)
    ax.set_ylim(st["y_bottom"] - r_max - 0.3, st["y_top"] + r_max + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x / \langle d\rangle$ (periodic)")
    ax.set_ylabel(r"$y / \langle d\rangle$")
    ax.set_title(f"final state, strain {st['strain']:.3g}, {int((~wall).sum())} flowing + "
                 f"{int(wall.sum())} wall", fontsize="medium")
    if values is None:
        species = set(np.unique(st["species"][~wall]).tolist())
        handles = []
        if species == {0}:
            handles.append(Patch(facecolor=SPECIES_COLOURS[0], edgecolor="0.15", label="flowing"))
        else:
            handles += [Patch(facecolor=SPECIES_COLOURS[0], edgecolor="0.15", label="small"),
                        Patch(facecolor=SPECIES_COLOURS[1], edgecolor="0.15", label="big")]
        handles.append(Patch(facecolor=WALL_COLOUR, edgecolor="0.15", label="wall"))
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small",
                  frameon=False, borderaxespad=0)
    return coll


def make_figure(run, color="species"):
    """The three-panel figure of one run."""
    st = run.state
    gap = max(st["y_top"] - st["y_bottom"], 1e-9)
    aspect = float(np.clip(st["box_x"] / gap, 0.35, 2.5))
    rows = 3 if run.orientation else 2
    fig = Figure(figsize=(6.0 + 5.0 * aspect, 3.2 * rows), layout="constrained")
    grid = fig.add_gridspec(rows, 2, width_ratios=[1.25, aspect])
    ax_mu = fig.add_subplot(grid[0, 0])
    ax_phi = fig.add_subplot(grid[1, 0], sharex=ax_mu)
    ax_state = fig.add_subplot(grid[:, 1])
    plot_friction(ax_mu, run)
    plot_packing(ax_phi, run)
    ax_mu.tick_params(labelbottom=False)
    panels = [(ax_mu, "a"), (ax_phi, "b"), (ax_state, "c")]
    if run.orientation:
        ax_orient = fig.add_subplot(grid[2, 0])
        plot_orientation(ax_orient, run)
        panels.append((ax_orient, "d"))
    coll = plot_particles(ax_state, run, color)
    if color == "speed":
        fig.colorbar(coll, ax=ax_state, shrink=0.6,
                     label=r"$|\mathbf{v} - \langle v_x\rangle(y)\,\hat{\mathbf{x}}|$  [$\sqrt{P/\rho}$]")
    for ax, letter in panels:
        ax.text(-0.02, 1.02, f"({letter})", transform=ax.transAxes, ha="right", va="bottom", weight="bold")
    p = run.provenance
    name = run.scene.get("name") or p.get("scene_file", "")
    status = p.get("status", "")
    fig.suptitle(f"{name}  -  rheo2d {p.get('program_version', '?')} ({p.get('git_commit', '?')}), "
                 f"seed {p.get('seed', '?')}" + ("" if status in ("", "complete") else f"  -  {status.upper()}"),
                 fontsize="medium", color="black" if status in ("", "complete") else "#b00000")
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", help="a rheo2d run results file (.h5)")
    parser.add_argument("-o", "--output", default="run.png", help="figure file (default run.png)")
    parser.add_argument("--color", choices=("species", "speed"), default="species",
                        help="colour particles by species (walls grey) or by |v - mean flow|")
    parser.add_argument("--dpi", type=int, default=150)
    args = parser.parse_args(argv)
    matplotlib.use("Agg")
    try:
        run = load_run(args.results)
    except NotARunFile as e:
        print(f"{parser.prog}: error: {e}", file=sys.stderr)
        return 1
    if len(run.timeseries.get("strain", [])) == 0:
        print(f"{parser.prog}: warning: {args.results} has no time-series samples", file=sys.stderr)
    make_figure(run, args.color).savefig(args.output, dpi=args.dpi)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
