#!/usr/bin/env python3
"""Throughput (particle-steps per second, one core) against N, rheo2d and LAMMPS.

  build/release/bench/rheo2d_bench --benchmark_filter=PeerShearStep \\
      --benchmark_out=bench-peer.json --benchmark_out_format=json
  /usr/bin/python3 tools/peer/compare.py --json peer.json
  /usr/bin/python3 tools/plot_throughput.py --bench bench-peer.json --peer peer.json -o throughput.png

--bench: Google Benchmark JSON (rheo2d's benchmarks: every entry with the
counters N, friction and particle_steps_per_s; the benchmark family becomes
the line label, so the walled ShearStep and the Lees-Edwards PeerShearStep can
share a plot). --peer: tools/peer/compare.py's JSON (both codes on the same
scene and packing; rheo2d's points there are from whole runs). Either may be
given alone. Aggregates (mean/median of repetitions) are used when present.
"""
import argparse
import json
import sys
from collections import defaultdict


def die(msg):
    print(f"plot_throughput.py: {msg}", file=sys.stderr)
    sys.exit(2)


def load_json(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        die(f"cannot read {what} file {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        die(f"{path} is not JSON ({e}); expected {what}")


def bench_series(doc, path):
    """{(family, friction): [(N, rate)]} from Google Benchmark JSON."""
    if not isinstance(doc, dict) or "benchmarks" not in doc:
        die(f"{path} has no 'benchmarks' list: not Google Benchmark JSON "
            "(write it with --benchmark_out=FILE --benchmark_out_format=json)")
    rows = defaultdict(list)
    entries = doc["benchmarks"]
    has_aggregates = any(b.get("run_type") == "aggregate" for b in entries)
    for b in entries:
        if has_aggregates and b.get("aggregate_name") not in ("median",):
            continue
        if "particle_steps_per_s" not in b or "N" not in b:
            continue
        family = b.get("run_name", b["name"]).split("/")[0].removeprefix("BM_")
        rows[(family, b.get("friction", float("nan")))].append((b["N"], b["particle_steps_per_s"]))
    if not rows:
        die(f"{path} has no benchmark with the counters N and particle_steps_per_s "
            "(run e.g. --benchmark_filter=PeerShearStep)")
    return {k: sorted(v) for k, v in rows.items()}


def peer_series(doc, path):
    """{(code, style): [(N, rate)]} from tools/peer/compare.py JSON."""
    if not isinstance(doc, dict) or "results" not in doc:
        die(f"{path} has no 'results' list: not tools/peer/compare.py --json output")
    rows = defaultdict(list)
    for r in doc["results"]:
        try:
            rows[(r["code"], r["style"])].append((r["n"], r["particle_steps_per_second"]))
        except KeyError as e:
            die(f"{path}: a result lacks {e}")
    return {k: sorted(v) for k, v in rows.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", help="Google Benchmark JSON of rheo2d_bench")
    ap.add_argument("--peer", help="tools/peer/compare.py JSON")
    ap.add_argument("-o", "--output", default="throughput.png")
    a = ap.parse_args()
    if not a.bench and not a.peer:
        die("give --bench and/or --peer")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax_ratio) = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = {0.4: "tab:blue", 0.0: "tab:orange", "frictional": "tab:blue", "frictionless": "tab:orange"}
    if a.bench:
        for (family, mu), pts in bench_series(load_json(a.bench, "benchmark"), a.bench).items():
            n, rate = zip(*pts)
            ax.plot(n, [r / 1e6 for r in rate], "o-", color=colours.get(mu, None),
                    label=f"rheo2d {family}, $\\mu_p$ = {mu:g}")
            # Scaling: cost per particle-step relative to the smallest N.
            ax_ratio.plot(n, [rate[0] / r for r in rate], "o-", color=colours.get(mu, None),
                          label=f"rheo2d {family}, $\\mu_p$ = {mu:g}")
    if a.peer:
        series = peer_series(load_json(a.peer, "peer comparison"), a.peer)
        for (code, style), pts in series.items():
            n, rate = zip(*pts)
            marker = "s--" if code == "lammps" else "D:"
            ax.plot(n, [r / 1e6 for r in rate], marker, color=colours.get(style, None), mfc="none",
                    label=f"{code} ({style}, compare.py)")
            ax_ratio.plot(n, [rate[0] / r for r in rate], marker, color=colours.get(style, None), mfc="none",
                          label=f"{code} ({style}, compare.py)")
        for style in ("frictional", "frictionless"):
            ours, theirs = dict(series.get(("rheo2d", style), [])), dict(series.get(("lammps", style), []))
            for n in sorted(set(ours) & set(theirs)):
                ax.annotate(f"{ours[n] / theirs[n]:.1f}x", (n, ours[n] / 1e6), textcoords="offset points",
                            xytext=(6, 4), fontsize=8, color=colours[style])
    ax.set_xscale("log")
    ax.set_xlabel("N (particles)")
    ax.set_ylabel("M particle-steps / s (one core)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax.set_title("Throughput on the peer scene")
    ax_ratio.axhspan(0.8, 1.2, color="0.9", label="within 20 %")
    ax_ratio.set_xscale("log")
    ax_ratio.set_xlabel("N (particles)")
    ax_ratio.set_ylabel("cost per particle-step / cost at smallest N")
    ax_ratio.legend(fontsize=7)
    ax_ratio.set_title("Scaling")
    fig.tight_layout()
    fig.savefig(a.output, dpi=130)
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
