#!/usr/bin/python3
"""Convert a rheo2d Lees-Edwards final state (H5MD) into a LAMMPS data file.

    /usr/bin/python3 tools/peer/h5md_to_lammps.py run.h5 -o packing.data

The input is a results file of `rheo2d run` for a scene with
[cell] boundary = "lees_edwards" (no walls): its final state at
/particles/all/{position,velocity,radius,species,omega,group}/value, the box
edges [L_x, L_y] at /particles/all/box/edges and the Lees-Edwards offset (the
x shift of the image above) at the attribute lees_edwards_offset of
/particles/all/box.

The output is a LAMMPS data file for atom_style sphere in a triclinic box
(2D: z = 0 in a slab -0.5..0.5): type 1 = small discs (species 0), type 2 =
big (species 1), diameter, density 1, position; a Velocities section with
(v_x, v_y, 0) and the spin (0, 0, omega). The tilt xy is the offset mapped
into [-L_x/2, L_x/2), the range LAMMPS keeps it in (fix deform flips the box
by L_x past it); LAMMPS's image above is shifted by xy, rheo2d's by the
offset, which is the same lattice.

Units. rheo2d's length unit is the number-mean diameter <d>; LAMMPS runs in
units where the small diameter is 1, so lengths are multiplied by
scale = 1/d_small (1.2 for the peer scene's 50/50 mixture of d = 1 and 1.4; set
--scale 1 to keep rheo2d's units). Both codes use density 1 and the same
stress unit (k_n is 1e4 in both), so the velocity unit sqrt(P/rho) is the
same; the time unit is multiplied by `scale` as lengths are, so the shear rate
in LAMMPS units is gamma_dot / scale, angular velocities are divided by scale.

Frame. The converter wraps every particle into the primary cell (a particle
above L_y is the image it stands for: x - offset, v_x - gamma_dot L_y) and
removes the uniform x drift u0 = <v_x - gamma_dot y> and the mean v_y, a
Galilean shift that Lees-Edwards dynamics are invariant under, so the flow is
zero at the bottom of the box and gamma_dot L_y at the top as LAMMPS's
fix deform / compute temp/deform assume. rheo2d already writes it that way
(u0 ~ 0); the shift is reported.
"""

import argparse
import math
import os
import sys
import tomllib

import numpy as np


class ConversionError(Exception):
    """A problem with the input file, worded for the user."""


def _require(cond, msg):
    if not cond:
        raise ConversionError(msg)


def read_lees_edwards_state(path):
    """Read the final state of a rheo2d Lees-Edwards run: a dict of numpy arrays
    and box data in rheo2d units."""
    _require(os.path.exists(path), f"{path}: no such file")
    _require(os.path.isfile(path), f"{path}: not a regular file")
    import h5py  # late: the error above should not need h5py

    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise ConversionError(f"{path}: not an HDF5 file ({e})") from None
    with f:
        fmt = f.attrs.get("rheo2d_format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        _require(fmt is not None, f"{path}: an HDF5 file but not a rheo2d results file (no rheo2d_format attribute)")
        _require(fmt == "rheo2d-run",
                 f"{path}: a '{fmt}' file; this converter needs the results file of one run "
                 "(rheo2d run scene.toml -o run.h5)")
        _require("particles/all" in f, f"{path}: rheo2d run file without a final state (/particles/all)")
        part = f["particles/all"]
        _require("box" in part, f"{path}: /particles/all has no box")
        box = part["box"]
        boundary = [b.decode() if isinstance(b, bytes) else str(b) for b in np.atleast_1d(box.attrs.get("boundary", []))]
        _require("lees_edwards_offset" in box.attrs,
                 f"{path}: not a Lees-Edwards final state (/particles/all/box has no lees_edwards_offset, "
                 f"boundary = {boundary}); run a scene with [cell] boundary = \"lees_edwards\"")
        edges = np.asarray(box["edges"][()], dtype=float).ravel()
        _require(edges.size == 2 and np.all(np.isfinite(edges)) and np.all(edges > 0),
                 f"{path}: /particles/all/box/edges = {edges} is not a finite 2D box")

        def value(name, required=True):
            key = f"{name}/value"
            if key not in part:
                _require(not required, f"{path}: the final state has no /particles/all/{key}")
                return None
            return np.asarray(part[key][()])[0]

        s = {
            "path": path,
            "lx": float(edges[0]),
            "ly": float(edges[1]),
            "offset": float(box.attrs["lees_edwards_offset"]),
            "y_bottom": float(box.attrs.get("y_bottom", 0.0)),
            "position": value("position").astype(float),
            "velocity": value("velocity").astype(float),
            "radius": value("radius").astype(float),
            "species": value("species", required=False),
            "group": value("group", required=False),
            "omega": value("omega", required=False),
            "id": value("id", required=False),
            "strain": float(part.attrs.get("strain", float("nan"))),
        }
        _require("minor_radius" not in part,
                 f"{path}: the particles are ellipses; LAMMPS's granular styles here are for discs")
        n = s["radius"].shape[0]
        _require(n > 0, f"{path}: the final state holds no particles")
        _require(s["position"].shape == (n, 2) and s["velocity"].shape == (n, 2),
                 f"{path}: position/velocity are not (N, 2) arrays of the N = {n} radii")
        if s["group"] is not None:
            walls = int(np.count_nonzero(s["group"] != 0))
            _require(walls == 0, f"{path}: {walls} wall particles in a Lees-Edwards state (expected none)")
        for k in ("position", "velocity", "radius"):
            _require(np.all(np.isfinite(s[k])), f"{path}: non-finite values in {k}")

        # Shear rate: the run's own record, else the scene (inertial_number = gamma_dot).
        rate = None
        if "timeseries/shear_rate" in f and f["timeseries/shear_rate"].shape[0] > 0:
            rate = float(f["timeseries/shear_rate"][-1])
        scene = {}
        if "provenance/scene_toml" in f:
            text = f["provenance/scene_toml"][()]
            if isinstance(text, bytes):
                text = text.decode()
            try:
                scene = tomllib.loads(text)
            except tomllib.TOMLDecodeError:
                scene = {}
        cell = scene.get("cell", {})
        if cell:
            _require(cell.get("boundary", "lees_edwards") == "lees_edwards",
                     f"{path}: scene has [cell] boundary = \"{cell.get('boundary')}\", not \"lees_edwards\"")
        if rate is None:
            rate = float(scene.get("drive", {}).get("inertial_number", float("nan")))
        _require(math.isfinite(rate), f"{path}: cannot tell the shear rate (no /timeseries/shear_rate, no scene)")
        s["shear_rate"] = rate
        s["scene"] = scene
        return s


def wrap_into_cell(s):
    """Wrap positions into [0, L_x) x [y_bottom, y_bottom + L_y) with the
    Lees-Edwards image rule; returns (x, y, vx, number of particles moved in y)."""
    lx, ly, off, rate = s["lx"], s["ly"], s["offset"], s["shear_rate"]
    x = s["position"][:, 0].copy()
    y = s["position"][:, 1] - s["y_bottom"]
    vx = s["velocity"][:, 0].copy()
    k = np.floor(y / ly)  # rows above (k > 0) or below (k < 0) the primary cell
    y = y - k * ly
    x = x - k * off
    vx = vx - k * rate * ly
    x = np.mod(x, lx)
    return x, y, vx, int(np.count_nonzero(k))


def spatial_order(x, y, lx, ly, cell=0.85):
    """Indices that put the particles in row-major order of square bins of
    side `cell` (output units; 0.85 = half LAMMPS's neighbour cutoff d_big +
    skin, the bins of its own atom sort): rows of bins bottom to top, x
    increasing along a row. The data file's order is the order LAMMPS keeps
    (its periodic atom sort does not reorder atoms in this triclinic box, see
    docs/peer-comparison.md), so it is set here rather than inherited; row
    order ran ~10 % faster in LAMMPS than a Z (Morton) order."""
    nx, ny = max(1, int(lx / cell)), max(1, int(ly / cell))
    ix = np.clip((np.mod(x, lx) / lx * nx).astype(np.int64), 0, nx - 1)
    iy = np.clip((y / ly * ny).astype(np.int64), 0, ny - 1)
    return np.lexsort((np.arange(len(x)), ix, iy))


def convert(path, out, scale=None, keep_frame=False, order="spatial"):
    """Write the LAMMPS data file `out`; returns a dict describing the result
    (in LAMMPS units): n, lx, ly, xy, scale, shear_rate, d_small, d_big."""
    s = read_lees_edwards_state(path)
    r = s["radius"]
    if scale is None:
        scale = 1.0 / (2.0 * float(r.min()))
    _require(scale > 0 and math.isfinite(scale), f"scale = {scale} must be a positive number")
    x, y, vx, moved = wrap_into_cell(s)
    vy = s["velocity"][:, 1].copy()
    mass = math.pi * r * r  # density 1 (the constant does not matter for the means)
    u0 = v0 = 0.0
    if not keep_frame:
        u0 = float(np.sum(mass * (vx - s["shear_rate"] * y)) / np.sum(mass))
        v0 = float(np.sum(mass * vy) / np.sum(mass))
        vx -= u0
        vy -= v0
    omega = s["omega"] if s["omega"] is not None else np.zeros_like(r)
    if s["species"] is not None:
        types = s["species"].astype(int) + 1
    else:  # two sizes: the smaller is type 1
        types = np.where(r > 0.5 * (r.min() + r.max()), 2, 1)
    _require(set(np.unique(types)) <= {1, 2}, f"{path}: species other than 0 (small) and 1 (big)")

    lx, ly = s["lx"], s["ly"]
    xy = s["offset"] - lx * math.floor(s["offset"] / lx + 0.5)  # into [-L_x/2, L_x/2)
    # The triclinic cell: a particle at height y lies in [xy y/L_y, xy y/L_y + L_x).
    x = xy * y / ly + np.mod(x - xy * y / ly, lx)

    L, Y, XY = lx * scale, ly * scale, xy * scale
    X, Yp = x * scale, y * scale
    D = 2.0 * r * scale
    rate_l = s["shear_rate"] / scale
    _require(order in ("spatial", "id"), f"order = {order!r}: 'spatial' or 'id'")
    if order == "id":  # rheo2d's id order
        perm = np.argsort(s["id"], kind="stable") if s["id"] is not None else np.arange(len(r))
    else:
        perm = spatial_order(X, Yp, L, Y)
    ids = np.arange(1, len(r) + 1)

    tmp = f"{out}.tmp-{os.getpid()}"
    with open(tmp, "w") as fo:
        fo.write(f"LAMMPS data file from rheo2d {os.path.basename(path)} (tools/peer/h5md_to_lammps.py): "
                 f"strain {s['strain']:.6g}, length scale {scale:.10g}, shear rate {rate_l:.10g}\n\n")
        fo.write(f"{len(r)} atoms\n2 atom types\n\n")
        fo.write(f"0 {L:.17g} xlo xhi\n0 {Y:.17g} ylo yhi\n-0.5 0.5 zlo zhi\n{XY:.17g} 0 0 xy xz yz\n\n")
        fo.write("Atoms # sphere\n\n")
        for n, i in zip(ids, perm):
            fo.write(f"{n} {types[i]} {D[i]:.17g} 1 {X[i]:.17g} {Yp[i]:.17g} 0\n")
        fo.write("\nVelocities\n\n")
        for n, i in zip(ids, perm):
            fo.write(f"{n} {vx[i]:.17g} {vy[i]:.17g} 0 0 0 {omega[i] / scale:.17g}\n")
    os.replace(tmp, out)
    return {
        "data": out,
        "n": int(len(r)),
        "lx": L,
        "ly": Y,
        "xy": XY,
        "scale": scale,
        "shear_rate": rate_l,
        "d_small": float(D.min()),
        "d_big": float(D.max()),
        "n_big": int(np.count_nonzero(types == 2)),
        "phi": float(np.sum(math.pi * D * D / 4) / (L * Y)),
        "strain": s["strain"],
        "wrapped_in_y": moved,
        "drift_removed": [u0, v0],
        "order": order,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog="See docs/peer-comparison.md.")
    ap.add_argument("input", help="rheo2d results file of a Lees-Edwards run (rheo2d run ... -o run.h5)")
    ap.add_argument("-o", "--output", required=True, help="LAMMPS data file to write")
    ap.add_argument("--scale", type=float, default=None,
                    help="length factor rheo2d -> LAMMPS (default: 1/d_small, so the small disc has d = 1)")
    ap.add_argument("--keep-frame", action="store_true",
                    help="keep the velocities as stored (no removal of the uniform drift)")
    ap.add_argument("--order", choices=("spatial", "id"), default="spatial",
                    help="atom order in the file: spatial (rows of bins, the default) or rheo2d's ids")
    a = ap.parse_args(argv)
    try:
        info = convert(a.input, a.output, a.scale, a.keep_frame, a.order)
    except ConversionError as e:
        print(f"h5md_to_lammps: {e}", file=sys.stderr)
        return 2
    print(f"h5md_to_lammps: wrote {info['data']}: N = {info['n']} ({info['n_big']} big), "
          f"box {info['lx']:.6g} x {info['ly']:.6g}, tilt {info['xy']:.6g}, phi {info['phi']:.5f}, "
          f"d = {info['d_small']:.6g}/{info['d_big']:.6g}, length scale {info['scale']:.6g}, "
          f"shear rate {info['shear_rate']:.6g} (LAMMPS units), drift removed {info['drift_removed'][0]:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
