#!/usr/bin/python3
"""rheo2d against LAMMPS on the same sheared disc packing (docs/peer-comparison.md).

    /usr/bin/python3 tools/peer/compare.py                       # N = 1e4, 1e5; frictional, frictionless
    /usr/bin/python3 tools/peer/compare.py --sizes 10000 --styles frictional --json peer.json

For each case (N, style) it
  1. writes the rheo2d scene (Lees-Edwards box, rheo2d units) into the work
     directory and checks it with `rheo2d validate`;
  2. prepares the packing with rheo2d: a run to a tiny strain s0 from the
     scene's own preparation (deterministic from --seed), whose final state
     tools/peer/h5md_to_lammps.py turns into a LAMMPS data file;
  3. runs LAMMPS (tools/peer/shear.lmp, one process, one thread) from that
     packing: `warmup` untimed steps, then `steps` timed steps;
  4. runs rheo2d's timed run: the same scene and seed, so it prepares the same
     packing and passes through the same state at strain s0, sheared to
     s0 + (warmup + steps) gamma_dot dt; its stresses are averaged over the
     same strain window as LAMMPS's timed run;
  5. prints particle-steps/s of each code (rheo2d: /provenance
     shear_particle_steps / shear_wall_time_s, the shear phase only; LAMMPS:
     N steps / loop time of the timed run), the ratio rheo2d/LAMMPS, and the
     mean shear stress, pressure and mu = <tau>/<P> of both over the window.

All physical parameters are the peer scene's in LAMMPS units (small
diameter 1, area density 1, k_n = 1e4); the rheo2d scene is the same scene in
rheo2d's units (length = number-mean diameter <d> = 1.2 d_small). The mapping
is printed with --dry-run and explained in docs/peer-comparison.md.
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no __pycache__ in tools/peer
import h5md_to_lammps  # noqa: E402

STYLES = ("frictional", "frictionless")


# ---------------------------------------------------------------------------
# The scene, in LAMMPS units (d_small = 1, rho = 1 per area, k_n = 1e4).
# ---------------------------------------------------------------------------
def classical_beta(e):
    """Damping ratio of the unclamped linear spring-dashpot restituting e."""
    le = math.log(e)
    return -le / math.sqrt(math.pi ** 2 + le ** 2)


def clamped_restitution(beta, steps=20000):
    """Restitution of a head-on collision under the clamped law f = k x + c x'
    >= 0 (unit frequency, damping ratio beta): the pair separates with the
    velocity it has when the force first reaches zero."""
    # x'' = -x - 2 beta x', x(0) = 0, x'(0) = 1; RK4 to the first f = x + 2 beta x' <= 0.
    def rhs(s):
        return np.array([s[1], -s[0] - 2 * beta * s[1]])

    s = np.array([0.0, 1.0])
    h = (math.pi + 20.0 * beta) / steps
    for _ in range(steps * 4):
        k1 = rhs(s)
        k2 = rhs(s + 0.5 * h * k1)
        k3 = rhs(s + 0.5 * h * k2)
        k4 = rhs(s + h * k3)
        n = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        f0, f1 = s[0] + 2 * beta * s[1], n[0] + 2 * beta * n[1]
        if f1 <= 0.0 < f0 or n[0] <= 0.0:
            # linear interpolation of the velocity at the zero of f (or of x)
            g0, g1 = (f0, f1) if f1 <= 0.0 < f0 else (s[0], n[0])
            w = g0 / (g0 - g1) if g0 != g1 else 1.0
            return -((1 - w) * s[1] + w * n[1])
        s = n
    return 0.0


def clamped_beta(e):
    """The damping ratio whose clamped collision restitutes e (bisection)."""
    lo, hi = 0.0, 20.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if clamped_restitution(mid, 4000) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def lammps_parameters(a):
    """The scene in LAMMPS units: dt, dashpots, erate."""
    R, kn, e = a.size_ratio, a.kn, a.restitution
    kt = a.kt_over_kn * kn
    m_small = math.pi / 4.0               # d = 1, density 1 per area
    m_eff = m_small / 2.0                 # the small-small pair
    t_c = math.pi * math.sqrt(m_eff / kn)
    beta = clamped_beta(e) if a.clamp else classical_beta(e)
    gamma_n = 2.0 * beta * math.sqrt(kn / m_eff)   # LAMMPS: zeta_n = m_eff gamma_n
    gamma_t = 2.0 * beta * math.sqrt(kt / m_eff)   # rheo2d: zeta_t = 2 beta sqrt(m_ij k_t)

    def e_of(meff):  # restitution LAMMPS gives a pair of this effective mass (gamma_n fixed)
        b = gamma_n * math.sqrt(meff / kn) / 2.0
        if a.clamp:
            return clamped_restitution(b, 4000)
        return math.exp(-b * math.pi / math.sqrt(1 - b * b)) if b < 1 else 0.0

    m_big = m_small * R * R
    return {
        "d_small": 1.0, "d_big": R, "kn": kn, "kt": kt, "t_c": t_c,
        "dt": a.dt_over_tc * t_c, "beta": beta, "gamma_n": gamma_n, "gamma_t": gamma_t,
        "erate": a.shear_rate, "skin": a.skin, "mu": a.friction,
        "restitution_by_pair": {
            "small-small": e_of(m_small / 2), "small-big": e_of(m_small * m_big / (m_small + m_big)),
            "big-big": e_of(m_big / 2)},
    }


def rheo2d_scene(a, style, n, total_strain, start_strain, every_strain):
    """The same scene in rheo2d units (length <d> = scale d_small, same stress
    and density units, so time = scale x LAMMPS time)."""
    R = a.size_ratio
    psi_b = R * R / (1.0 + R * R)              # 50/50 by number
    n_b = psi_b / (psi_b + R * R * (1 - psi_b))
    d_s = 1.0 / (1.0 + n_b * (R - 1.0))        # rheo2d's small diameter, in <d>
    scale = 1.0 / d_s                          # LAMMPS length per rheo2d length
    mean_area = math.pi / 4.0 * d_s ** 2 * ((1 - n_b) + n_b * R * R)
    width = math.sqrt(n * mean_area / a.phi)   # a square box
    friction = a.friction if style == "frictional" else 0.0
    text = f"""# Written by tools/peer/compare.py: the peer scene in rheo2d units.
# LAMMPS units (d_small = 1) -> rheo2d units (<d> = {scale:.6g} d_small): lengths / {scale:.6g},
# times / {scale:.6g}; stresses, densities and velocities unchanged.
name = "peer_{style}_{n}"

[sizes]
kind = "bidisperse"
size_ratio = {R!r}
big_area_fraction = {psi_b!r}

[cell]
boundary = "lees_edwards"
packing_fraction = {a.phi!r}
n_particles = {n}
width = {width!r}

[contact]
kn_over_P = {a.kn!r}
kt_over_kn = {a.kt_over_kn!r}
restitution = {a.restitution!r}
friction = {friction!r}
clamp_normal = {"true" if a.clamp else "false"}

[drive]
inertial_number = {a.shear_rate * scale!r}

[integration]
dt_over_tc = {a.dt_over_tc!r}
skin = {a.skin / scale!r}

[preparation]
# the packing need only be jammed: both codes start from the same state and
# time steady shear after it (the default 1e-8 takes minutes longer at 1e5)
rest_kinetic = {a.rest_kinetic!r}

[sampling]
total_strain = {total_strain!r}
start_strain = {start_strain!r}
every_strain = {every_strain!r}
"""
    return text, {"scale": scale, "width": width, "d_small": d_s, "psi_b": psi_b,
                  "shear_rate": a.shear_rate * scale, "skin": a.skin / scale}


# ---------------------------------------------------------------------------
# Running things
# ---------------------------------------------------------------------------
class Failure(Exception):
    pass


def run(cmd, log, cwd, env=None):
    print("  $ " + " ".join(cmd), flush=True)
    t0, r0 = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(log, "w") as fo:
        p = subprocess.run(cmd, cwd=cwd, stdout=fo, stderr=subprocess.STDOUT, env=env)
    dt, r1 = time.monotonic() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if p.returncode != 0:
        with open(log) as fi:
            tail = fi.read().splitlines()[-15:]
        raise Failure(f"{cmd[0]} exited with {p.returncode} after {dt:.1f} s; log {log}:\n    "
                      + "\n    ".join(tail))
    return dt, cpu


def one_thread_env():
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = "1"
    return env


def parse_lammps_log(path):
    text = open(path).read()
    loops = re.findall(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    if len(loops) < 2:
        raise Failure(f"{path}: expected two 'Loop time' lines (warm-up, timed run), found {len(loops)}")
    t, procs, steps, atoms = loops[-1]
    cpu = re.findall(r"([\d.]+)% CPU use", text)
    builds = re.findall(r"Neighbor list builds = (\d+)", text)
    dangerous = re.findall(r"Dangerous builds = (\d+)", text)
    sections = {}
    blocks = text.split("MPI task timing breakdown:")
    if len(blocks) > 1:
        for line in blocks[-1].splitlines()[3:10]:
            cols = [c.strip() for c in line.split("|")]
            if len(cols) >= 6 and cols[0]:
                try:
                    sections[cols[0]] = float(cols[-1])
                except ValueError:
                    pass
    version = re.search(r"LAMMPS \(([^)]*)\)", text)
    return {
        "loop_time_s": float(t), "procs": int(procs), "steps": int(steps), "n": int(atoms),
        "cpu_use_percent": float(cpu[-1]) if cpu else float("nan"),
        "neighbor_builds": int(builds[-1]) if builds else -1,
        "dangerous_builds": int(dangerous[-1]) if dangerous else -1,
        "time_breakdown_percent": sections,
        "version": version.group(1) if version else "?",
    }


def blocked_mean(x, blocks=10):
    """Mean and standard error from block means (samples are correlated)."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2 * blocks:
        return float(np.mean(x)), float("nan")
    b = np.array([np.mean(c) for c in np.array_split(x, blocks)])
    return float(np.mean(x)), float(np.std(b, ddof=1) / math.sqrt(blocks))


def ratio_with_error(t, dt, p, dp):
    mu = t / p
    return mu, abs(mu) * math.sqrt((dt / t) ** 2 + (dp / p) ** 2) if t and p else float("nan")


def lammps_stress(path):
    rows = np.loadtxt(path, comments="#", ndmin=2)  # step strain tau p pk
    tau, dtau = blocked_mean(rows[:, 2])
    p, dp = blocked_mean(rows[:, 3])
    mu, dmu = ratio_with_error(tau, dtau, p, dp)
    return {"shear": tau, "shear_stderr": dtau, "pressure": p, "pressure_stderr": dp,
            "mu": mu, "mu_stderr": dmu, "kinetic_pressure": float(np.mean(rows[:, 4])),
            "samples": int(len(rows)), "window": [float(rows[0, 1]), float(rows[-1, 1])]}


def read_rheo2d(path):
    import h5py
    with h5py.File(path, "r") as f:
        pv = f["provenance"].attrs

        def attr(k, default=None):
            v = pv.get(k, default)
            return v.decode() if isinstance(v, bytes) else v

        out = {"status": attr("status", "?"), "version": f"{attr('program_version', '?')} "
               f"({attr('git_commit', '?')})", "threads": int(attr("threads", -1))}
        if "shear_wall_time_s" in pv and "shear_particle_steps" in pv:
            out["wall_time_s"] = float(pv["shear_wall_time_s"])
            out["particle_steps"] = int(pv["shear_particle_steps"])
            out["timed"] = "shear phase"
        else:  # an older rheo2d: the whole run, preparation included
            out["wall_time_s"] = float(pv["wall_time_s"])
            out["particle_steps"] = int(pv["particle_steps"])
            out["timed"] = "whole run (no shear_wall_time_s in /provenance)"
        for k in ("list_builds", "shear_list_builds", "neighbor_builds"):
            if k in pv:
                out["neighbor_builds"] = int(pv[k])
        s = f["summary"].attrs
        for k in ("mu", "shear", "pressure", "kinetic_pressure", "samples"):
            if k in s:
                m, e = np.asarray(s[k], dtype=float).ravel()[:2]
                out[k], out[k + "_stderr"] = float(m), float(e)
        if "samples" in out:
            out["samples"] = int(out["samples"])
        st = f["timeseries/strain"][()] if "timeseries/strain" in f else None
        if st is not None and len(st):
            out["final_strain"] = float(st[-1])
    return out


# ---------------------------------------------------------------------------
def default_steps(n):
    """About 2e8 particle-steps per run (LAMMPS: ~30 s at 1e4, ~1 min at 1e5 here)."""
    return int(min(50000, max(1000, round(2e8 / n, -2))))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="See docs/peer-comparison.md.")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10000, 100000], help="particle numbers N")
    ap.add_argument("--styles", nargs="+", choices=STYLES, default=list(STYLES))
    ap.add_argument("--steps", type=int, default=None,
                    help="timed steps of each run (default: about 2e8/N, between 1000 and 50000)")
    ap.add_argument("--warmup", type=int, default=500, help="untimed LAMMPS steps before the timed run")
    ap.add_argument("--sample", type=int, default=100, help="stress sampling interval (steps)")
    ap.add_argument("--prep-strain", type=float, default=0.01,
                    help="strain of rheo2d's packing run whose final state LAMMPS starts from")
    ap.add_argument("--seed", type=int, default=1, help="rheo2d seed (the packing)")
    ap.add_argument("--rest-kinetic", type=float, default=1e-6,
                    help="rheo2d preparation.rest_kinetic of the packing (kinetic energy per particle "
                         "in P <d>^2 below which it is at rest; the scene default 1e-8 is slower)")
    ap.add_argument("--workdir", default=os.path.join(ROOT, "build", "peer-run"),
                    help="scenes, packings, logs and results go here")
    ap.add_argument("--rheo2d", default=os.path.join(ROOT, "build", "release", "driver", "rheo2d"))
    ap.add_argument("--lmp", default="lmp", help="LAMMPS binary (Debian: lmp)")
    ap.add_argument("--lammps-only", action="store_true",
                    help="prepare with rheo2d and run LAMMPS, skip rheo2d's timed run")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run each timed run this many times, LAMMPS and rheo2d alternating, and keep "
                         "the fastest of each (a shared machine); the ratio of each round is printed too")
    ap.add_argument("--json", help="write the table as JSON (for tools/plot_throughput.py)")
    ap.add_argument("--dry-run", action="store_true", help="print the parameters and scenes, run nothing")
    g = ap.add_argument_group("scene (LAMMPS units: d_small = 1, area density 1)")
    g.add_argument("--phi", type=float, default=0.83)
    g.add_argument("--size-ratio", type=float, default=1.4)
    g.add_argument("--kn", type=float, default=1e4)
    g.add_argument("--kt-over-kn", type=float, default=0.5)
    g.add_argument("--restitution", type=float, default=0.1)
    g.add_argument("--friction", type=float, default=0.4, help="mu_p of the frictional style")
    g.add_argument("--dt-over-tc", type=float, default=0.02)
    g.add_argument("--skin", type=float, default=0.3)
    g.add_argument("--shear-rate", type=float, default=0.1)
    g.add_argument("--clamp", action="store_true",
                   help="clamp f_n >= 0 in both codes (LAMMPS limit_damping, rheo2d clamp_normal, the "
                        "clamped law's damping ratio); default: unclamped, as LAMMPS's default")
    a = ap.parse_args(argv)

    lp = lammps_parameters(a)
    strain_per_step = a.shear_rate * lp["dt"]
    shear_lmp = os.path.join(HERE, "shear.lmp")
    print(f"peer scene (LAMMPS units): bidisperse discs d = 1 and {a.size_ratio:g} (50/50 by number, "
          f"area density 1), phi = {a.phi:g}, k_n = {a.kn:g}, k_t = {lp['kt']:g}, e = {a.restitution:g} "
          f"({'clamped' if a.clamp else 'unclamped'}, beta = {lp['beta']:.4f}), mu_p = {a.friction:g} / 0, "
          f"dt = {a.dt_over_tc:g} t_c = {lp['dt']:.6g}, skin {a.skin:g}, shear rate {a.shear_rate:g} "
          f"({strain_per_step:.6g} strain/step)")
    print(f"LAMMPS dashpots: gamma_n = {lp['gamma_n']:.6g}, gamma_t = {lp['gamma_t']:.6g} (per unit effective "
          "mass, set for the small-small pair); restitution by pair: "
          + ", ".join(f"{k} {v:.3g}" for k, v in lp["restitution_by_pair"].items()))

    cases = [(style, n) for n in a.sizes for style in a.styles]
    if not a.dry_run:
        if not os.access(a.rheo2d, os.X_OK):
            sys.exit(f"compare.py: no rheo2d binary at {a.rheo2d} (build it, or pass --rheo2d)")
        if shutil.which(a.lmp) is None:
            sys.exit(f"compare.py: no LAMMPS binary '{a.lmp}' (tools/setup.sh --peer installs Debian's lmp)")
        a.rheo2d = os.path.abspath(a.rheo2d)
        a.lmp = shutil.which(a.lmp)
        a.workdir = os.path.abspath(a.workdir)
        os.makedirs(a.workdir, exist_ok=True)

    results, failures = [], []
    for style, n in cases:
        steps = a.steps or default_steps(n)
        tag = f"{style}_{n}"
        wd = os.path.join(a.workdir, tag)
        s0 = a.prep_strain
        t_start = s0 + a.warmup * strain_per_step
        t_end = s0 + (a.warmup + steps) * strain_per_step
        every = a.sample * strain_per_step
        prep_text, info = rheo2d_scene(a, style, n, s0, 0.0, s0)
        timed_text, _ = rheo2d_scene(a, style, n, t_end, t_start, every)
        print(f"\n== {style}, N = {n}: {steps} timed steps (strain {t_start:.4g} .. {t_end:.4g}), "
              f"rheo2d units: width {info['width']:.6g} <d>, inertial_number {info['shear_rate']:.6g}, "
              f"skin {info['skin']:.6g} <d>")
        if a.dry_run:
            print(timed_text)
            continue
        os.makedirs(wd, exist_ok=True)
        prep_toml, timed_toml = os.path.join(wd, "prep.toml"), os.path.join(wd, "timed.toml")
        open(prep_toml, "w").write(prep_text)
        open(timed_toml, "w").write(timed_text)
        try:
            # 1-2: the packing, by rheo2d
            run([a.rheo2d, "validate", timed_toml], os.path.join(wd, "validate.log"), wd)
            run([a.rheo2d, "run", prep_toml, "-o", "prep.h5", "--seed", str(a.seed)],
                os.path.join(wd, "prep.log"), wd)
            conv = h5md_to_lammps.convert(os.path.join(wd, "prep.h5"), os.path.join(wd, "packing.data"))
            print(f"  packing: N = {conv['n']}, box {conv['lx']:.6g} x {conv['ly']:.6g}, tilt {conv['xy']:.4g}, "
                  f"phi {conv['phi']:.5f}, strain {conv['strain']:.4g}, length scale {conv['scale']:.6g}")
            if abs(conv["shear_rate"] - a.shear_rate) > 1e-9 * a.shear_rate:
                raise Failure(f"the packing's shear rate is {conv['shear_rate']} in LAMMPS units, "
                              f"expected {a.shear_rate}")
            # 3: LAMMPS
            lmp_vars = {"data": "packing.data", "friction": 1 if style == "frictional" else 0,
                        "mu": a.friction, "kn": a.kn, "kt": lp["kt"], "gamman": repr(lp["gamma_n"]),
                        "gammat": repr(lp["gamma_t"]), "clamp": 1 if a.clamp else 0,
                        "dt": repr(lp["dt"]), "erate": a.shear_rate, "skin": a.skin,
                        "warmup": a.warmup, "steps": steps, "sample": a.sample,
                        "tsfile": "lammps_stress.txt", "thermo": max(a.sample, steps // 10)}
            cmd = [a.lmp, "-in", shear_lmp, "-log", "lammps.log", "-screen", "none"]
            for k, v in lmp_vars.items():
                cmd += ["-var", k, str(v)]
            # 3, 4: LAMMPS and rheo2d's timed run in rounds, one of each per round, so
            # that a round's two runs see the same window of a shared machine (its
            # speed drifts by tens of percent within minutes)
            runs, reps = [], []
            for k in range(a.repeat):
                run(cmd, os.path.join(wd, "lammps.stdout"), wd, one_thread_env())
                runs.append(parse_lammps_log(os.path.join(wd, "lammps.log")))
                if k == 0:
                    ls = lammps_stress(os.path.join(wd, "lammps_stress.txt"))
                if a.lammps_only:
                    continue
                wall, cpu = run([a.rheo2d, "run", timed_toml, "-o", "timed.h5", "--seed", str(a.seed)],
                                os.path.join(wd, "timed.log"), wd)
                reps.append(read_rheo2d(os.path.join(wd, "timed.h5")))
                reps[-1]["cpu_use_percent"] = 100.0 * cpu / wall  # of the whole process
            all_l = [g["n"] * g["steps"] / g["loop_time_s"] for g in runs]
            lg = runs[int(np.argmax(all_l))]  # the fastest repetition
            lrec = {"code": "lammps", "style": style, "n": lg["n"], "steps": lg["steps"],
                    "wall_time_s": lg["loop_time_s"],
                    "particle_steps_per_second": max(all_l), "repetitions": all_l,
                    "cpu_use_percent": lg["cpu_use_percent"], "neighbor_builds": lg["neighbor_builds"],
                    "dangerous_builds": lg["dangerous_builds"],
                    "time_breakdown_percent": lg["time_breakdown_percent"], "version": lg["version"],
                    **{k: ls[k] for k in ("mu", "mu_stderr", "shear", "shear_stderr", "pressure",
                                          "pressure_stderr", "kinetic_pressure", "samples")},
                    "strain_window": [s0 + w for w in ls["window"]]}
            results.append(lrec)
            print(f"  LAMMPS: {lrec['particle_steps_per_second'] / 1e6:.3f} M particle-steps/s "
                  f"({lg['steps']} steps in {lg['loop_time_s']:.2f} s, {lg['cpu_use_percent']:.0f}% CPU, "
                  f"{lg['neighbor_builds']} list builds), mu = {ls['mu']:.4f}, P = {ls['pressure']:.4g}")
            if lg["dangerous_builds"] > 0:
                print(f"  warning: LAMMPS reports {lg['dangerous_builds']} dangerous builds")
            if lg["cpu_use_percent"] < 90:
                print(f"  warning: LAMMPS got {lg['cpu_use_percent']:.0f}% of a core: the machine is busy")
            if a.lammps_only:
                continue
            all_r = [r["particle_steps"] / r["wall_time_s"] for r in reps]
            rr = reps[int(np.argmax(all_r))]  # the fastest repetition (the physics is the same bits)
            rrec = {"code": "rheo2d", "style": style, "n": n,
                    "steps": round(rr["particle_steps"] / n), "wall_time_s": rr["wall_time_s"],
                    "particle_steps_per_second": max(all_r), "repetitions": all_r,
                    "timed": rr["timed"], "status": rr["status"], "threads": rr["threads"],
                    "cpu_use_percent": rr["cpu_use_percent"],
                    "version": rr["version"], "strain_window": [t_start, t_end]}
            for k in ("mu", "mu_stderr", "shear", "shear_stderr", "pressure", "pressure_stderr",
                      "kinetic_pressure", "samples", "neighbor_builds"):
                if k in rr:
                    rrec[k] = rr[k]
            rrec["ratio_to_lammps"] = rrec["particle_steps_per_second"] / lrec["particle_steps_per_second"]
            rrec["round_ratios"] = [r / l for r, l in zip(all_r, all_l)]
            results.append(rrec)
            print(f"  rheo2d: {rrec['particle_steps_per_second'] / 1e6:.3f} M particle-steps/s "
                  f"({rr['particle_steps']} particle-steps in {rr['wall_time_s']:.2f} s, {rr['timed']}"
                  + (f", {rr['neighbor_builds']} list builds" if "neighbor_builds" in rr else "") + "), "
                  f"mu = {rr.get('mu', float('nan')):.4f}, P = {rr.get('pressure', float('nan')):.4g}; "
                  f"ratio {rrec['ratio_to_lammps']:.2f}"
                  + (f" (best against best; round by round {', '.join(f'{q:.2f}' for q in rrec['round_ratios'])},"
                     f" median {np.median(rrec['round_ratios']):.2f})" if a.repeat > 1 else ""))
            if rr["cpu_use_percent"] < 90:
                print(f"  warning: rheo2d got {rr['cpu_use_percent']:.0f}% of a core: the machine is busy")
            if rr["status"] != "complete":
                print(f"  warning: rheo2d status: {rr['status']}")
        except (Failure, h5md_to_lammps.ConversionError, OSError, KeyError) as e:
            print(f"  FAILED: {e}")
            failures.append({"style": style, "n": n, "error": str(e)})

    if a.dry_run:
        return 0
    print_table(results)
    if a.json:
        context = {
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "host": platform.node(), "cpu": cpu_model(), "load_average": os.getloadavg(),
            "command": " ".join([sys.executable] + sys.argv),
            "scene": {"phi": a.phi, "d": [1.0, a.size_ratio], "number_fraction_big": 0.5,
                      "kn": a.kn, "kt": lp["kt"], "restitution": a.restitution, "clamp": a.clamp,
                      "friction": a.friction, "dt_over_tc": a.dt_over_tc, "dt": lp["dt"],
                      "skin": a.skin, "shear_rate": a.shear_rate, "gamma_n": lp["gamma_n"],
                      "gamma_t": lp["gamma_t"], "units": "LAMMPS: d_small = 1, area density 1"},
            "warmup": a.warmup, "seed": a.seed, "repeat": a.repeat, "failures": failures,
        }
        with open(a.json, "w") as fo:  # strict JSON: NaN (no error estimate) becomes null
            json.dump(finite({"context": context, "results": results}), fo, indent=1, allow_nan=False)
        print(f"wrote {a.json}")
    return 1 if failures else 0


def finite(x):
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite(v) for v in x]
    return x


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def print_table(results):
    if not results:
        return
    by = {(r["code"], r["style"], r["n"]): r for r in results}
    keys = sorted({(r["style"], r["n"]) for r in results}, key=lambda k: (k[1], STYLES.index(k[0])))
    print("\nparticle-steps/s on one core (M = 1e6); mu = <tau>/<P> over the same strain window")
    print(f"{'style':<13}{'N':>8}{'rheo2d':>10}{'LAMMPS':>10}{'ratio':>7}{'CPU% r/L':>10}   "
          f"{'mu rheo2d':>16}{'mu LAMMPS':>16}{'P rheo2d':>10}{'P LAMMPS':>10}")

    def mu(r):
        return f"{r['mu']:.4f}+-{r['mu_stderr']:.4f}" if r and "mu" in r else "-"

    for style, n in keys:
        rr, lr = by.get(("rheo2d", style, n)), by.get(("lammps", style, n))
        fr = f"{rr['particle_steps_per_second'] / 1e6:.2f}M" if rr else "-"
        fl = f"{lr['particle_steps_per_second'] / 1e6:.2f}M" if lr else "-"
        ratio = f"{rr['ratio_to_lammps']:.2f}" if rr and lr else "-"
        pr = f"{rr['pressure']:.4g}" if rr and "pressure" in rr else "-"
        pl = f"{lr['pressure']:.4g}" if lr else "-"
        cpu = "/".join(f"{r['cpu_use_percent']:.0f}" if r else "-" for r in (rr, lr))
        print(f"{style:<13}{n:>8}{fr:>10}{fl:>10}{ratio:>7}{cpu:>10}   {mu(rr):>16}{mu(lr):>16}{pr:>10}{pl:>10}")


if __name__ == "__main__":
    sys.exit(main())
