#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a result: installs what is
# missing, builds rheo2d (Release), runs the quickstart sweep
# (cases/quickstart_sweep.toml: mu(I) of 1000 frictional discs at four
# inertial numbers x 2 replicas, on all cores) and draws its figure.
# Output: results.h5 and quickstart.png in the current directory (OUT=dir to
# change). An interrupted quickstart continues where it stopped when rerun.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${OUT:-$PWD}
mkdir -p "$out"
"$here/tools/setup.sh"
cmake -S "$here" -B "$here/build/release" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$here/build/release" -j"$(nproc)" --target rheo2d
resume=()
[ -d "$out/results.h5.parts" ] && resume=(--resume)
"$here/build/release/driver/rheo2d" sweep "$here/cases/quickstart_sweep.toml" -o "$out/results.h5" \
    -j "$(nproc)" "${resume[@]}"
/usr/bin/python3 "$here/tools/plot_sweep.py" "$out/results.h5" -o "$out/quickstart.png"
echo "quickstart: wrote $out/results.h5 and $out/quickstart.png"
