#!/usr/bin/python3
"""The speed/accuracy trade of one approximation, from a sweep over it: each
point's error in mu, phi, Z and Z_nr against the sweep's most accurate point, and
its cost, as a Pareto plot per observable (Z_nr: contacts per non-rattler).

    /usr/bin/python3 tools/plot_trade.py SWEEP.h5 -o trade.png [--reference min|max|VALUE] [--target 0.01]

The swept key is the sweep's first parameter. The reference point is its
smallest value for a time step (integration.dt_over_*), its largest for a
stiffness (contact.kn_over_P), else --reference. The error of a point is
X - X_ref relative to X_ref, with the two points' ensemble standard errors
combined; an error within two of them is not resolved by the sweep. Cost is
counted in particle-steps per unit strain (the replicas' provenance
shear_particle_steps over their total strain: exact, whatever else the
machine ran), and priced in core-seconds at each point's measured rate
(shear_particle_steps / shear_wall_time_s, one core per replica: noisy on a
shared machine); the core-seconds a point needs to bring the standard error
of its mu to --target (relative) by sampling longer are its sampled windows'
particle-steps scaled by (stderr / (target mu))^2 at that rate (sampled
core-seconds: each replica's preparation and transient come on top). A
table of the same numbers, with the bulk inertial and viscous numbers (a
setting may change the rate the bulk flows at), goes to stdout.
"""
import argparse
import sys

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from plot_run import NotARunFile, _text  # noqa: E402
from plot_sweep import load_sweep  # noqa: E402

OBSERVABLES = (("mu", r"$\mu$"), ("phi", r"$\phi$"), ("z", "Z"), ("z_nonrattler", r"Z$_{nr}$"))
NON_PARAMETERS = ("index", "replicas_ok", "replicas_failed")


def read_points(f):
    """Per point: the swept value, the observables with errors, the cost."""
    table = f["summary"]
    # The swept key: the scene-key column whose values differ across points.
    params = [k for k in table if "." in k and not k.endswith("_stderr") and len(set(table[k][()])) > 1]
    if not params:
        raise NotARunFile("the sweep has no parameter to trade")
    key = params[0]
    rows = []
    for i, value in enumerate(table[key][()]):
        point = f[f"points/p{i:04d}"]
        wall = steps = 0.0
        replicas = 0
        for name in point["replicas"]:
            prov = point[f"replicas/{name}/provenance"].attrs
            if _text(prov.get("status", "")) != "complete":
                continue
            wall += float(prov["shear_wall_time_s"])
            steps += float(prov["shear_particle_steps"])
            replicas += 1
        row = {"value": float(value), "replicas": replicas, "wall": wall, "steps": steps,
               "rate": steps / wall if wall > 0 else np.nan}
        for name, _ in OBSERVABLES:
            row[name] = float(table[name][i])
            row[name + "_err"] = float(table[name + "_stderr"][i])
        # The rates the bulk flowed at: a setting may change them too.
        for name in ("inertial_number", "viscous_number"):
            row[name] = float(table[name][i]) if name in table else np.nan
        start = float(table["sampling_start_strain"][i])
        row["total"] = float(table["sampling.total_strain"][i]) if "sampling.total_strain" in table \
            else _total_strain(point)
        row["window"] = row["total"] - start
        rows.append(row)
    return key, rows


def _total_strain(point):
    import tomllib  # Python >= 3.11; the scene is stored as TOML text

    scene = tomllib.loads(_text(point["scene_toml"][()]))
    return float(scene["sampling"]["total_strain"])


def reference_index(key, rows, choice):
    values = np.array([r["value"] for r in rows])
    if choice is None:
        if key.startswith("integration.dt_over"):
            choice = "min"
        elif key == "contact.kn_over_P":
            choice = "max"
        else:
            raise SystemExit(f"plot_trade: say which point of {key} is the reference (--reference min|max|VALUE)")
    if choice == "min":
        return int(np.argmin(values))
    if choice == "max":
        return int(np.argmax(values))
    matches = np.flatnonzero(np.isclose(values, float(choice)))
    if matches.size == 0:
        raise SystemExit(f"plot_trade: no point has {key} = {choice} (have {', '.join(map(str, values))})")
    return int(matches[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("-o", "--output", default="trade.png")
    ap.add_argument("--reference", default=None, help="min, max or a value of the swept key")
    ap.add_argument("--target", type=float, default=0.01, help="relative standard error of mu to price (0.01)")
    args = ap.parse_args(argv)
    try:
        f = load_sweep(args.file)
    except NotARunFile as e:
        print(f"plot_trade: {e}", file=sys.stderr)
        return 1
    with f:
        try:
            key, rows = read_points(f)
        except NotARunFile as e:
            print(f"plot_trade: {args.file}: {e}", file=sys.stderr)
            return 1
    ref = reference_index(key, rows, args.reference)
    r0 = rows[ref]
    for r in rows:
        r["steps_per_strain"] = r["steps"] / (r["replicas"] * r["total"]) if r["replicas"] else np.nan
        se = r["mu_err"] / (args.target * abs(r["mu"])) if r["mu"] else np.nan
        r["time_to_target"] = r["steps_per_strain"] * r["replicas"] * r["window"] * se * se / r["rate"]
        for name, _ in OBSERVABLES:
            r[name + "_rel"] = (r[name] - r0[name]) / r0[name]
            # The error of X / X_ref - 1 (independent seeds): |X / X_ref| times
            # the two relative errors combined; the reference's own alone.
            r[name + "_rel_err"] = abs(r[name] / r0[name]) * np.hypot(r[name + "_err"] / r[name],
                                                                      r0[name + "_err"] / r0[name]) \
                if r is not r0 else r0[name + "_err"] / abs(r0[name])

    print(f"{key}: reference {r0['value']:g}; errors relative to it (+- combined standard error)")
    print(f"{'value':>10} {'reps':>4} {'Mp-steps/s':>10} {'p-steps/strain':>14} {'sampled core-s':>14} "
          f"{'bulk I':>7} {'bulk J':>7}  " +
          "  ".join(f"{n + ' rel. error':>22}" for n, _ in OBSERVABLES))
    for r in rows:
        cells = "  ".join(f"{r[n + '_rel']:+10.4f} +- {r[n + '_rel_err']:.4f}" for n, _ in OBSERVABLES)
        print(f"{r['value']:>10g} {r['replicas']:>4d} {r['rate'] / 1e6:>10.2f} {r['steps_per_strain']:>14.3g} "
              f"{r['time_to_target']:>14.3g} {r['inertial_number']:>7.4f} {r['viscous_number']:>7.4f}  {cells}")

    fig = Figure(figsize=(16, 3.8), layout="constrained")
    axes = fig.subplots(1, len(OBSERVABLES) + 1)
    cost = np.array([r["steps_per_strain"] for r in rows])
    for ax, (name, label) in zip(axes, OBSERVABLES):
        err = np.array([abs(r[name + "_rel"]) for r in rows])
        sig = np.array([r[name + "_rel_err"] for r in rows])
        others = [i for i in range(len(rows)) if i != ref]
        ax.errorbar(cost[others], err[others], yerr=sig[others], fmt="o", color="C0", capsize=3)
        for i in others:
            ax.annotate(f"{rows[i]['value']:g}", (cost[i], err[i]), textcoords="offset points", xytext=(5, 4),
                        fontsize=8)
        # The reference's own statistical error: differences below ~2 of it are unresolved.
        ax.axhline(2 * r0[name + "_rel_err"], color="0.5", ls="--", lw=1)
        ax.axvline(cost[ref], color="C3", ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("particle-steps per unit strain")
        ax.set_ylabel(f"|{label} - {label}(ref)| / {label}(ref)")
        ax.set_title(f"{label}: reference {key.split('.')[-1]} = {r0['value']:g} (dotted)", fontsize=9)
    ax = axes[-1]
    values = np.array([r["value"] for r in rows])
    ax.loglog(values, cost / np.array([r["rate"] for r in rows]), "o-", label="core-s per unit strain")
    ax.loglog(values, [r["time_to_target"] for r in rows], "s--",
              label=f"sampled core-s to stderr(mu) = {args.target:g} mu")
    ax.set_xlabel(key)
    ax.set_ylabel("cost")
    ax.legend(fontsize=8)
    name = args.file.rsplit("/", 1)[-1]
    fig.suptitle(f"{name}: the {key} trade (dashed: twice the reference's error)", fontsize=10)
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
