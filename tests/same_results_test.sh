#!/usr/bin/env bash
# tools/same_results.py tells a reproduced run from a different one: one tiny
# scene run twice with one seed compares equal (exit 0), with another seed
# different (exit 1), and an unreadable file is an error (exit 2).
# Usage: same_results_test.sh RHEO2D_BINARY SOURCE_DIR
set -u
rheo2d=$1 root=$2
d=$(mktemp -d) && trap 'rm -rf "$d"' EXIT
cat > "$d/tiny.toml" <<'SCENE'
name = "tiny"
[cell]
n_particles = 80
width = 8.0
[sampling]
total_strain = 0.1
start_strain = 0.05
every_strain = 0.05
SCENE
for run in a:1 b:1 c:2; do
  "$rheo2d" run "$d/tiny.toml" -o "$d/${run%:*}.h5" --seed "${run#*:}" > /dev/null || { echo "rheo2d run failed"; exit 1; }
done
compare() { /usr/bin/python3 "$root/tools/same_results.py" "$@" > "$d/out" 2>&1; echo $?; }
fail=0
[ "$(compare "$d/a.h5" "$d/b.h5")" = 0 ] || { echo "same seed did not compare equal:"; cat "$d/out"; fail=1; }
[ "$(compare "$d/a.h5" "$d/c.h5")" = 1 ] || { echo "another seed did not compare different:"; cat "$d/out"; fail=1; }
[ "$(compare "$d/a.h5" "$d/missing.h5")" = 2 ] || { echo "a missing file was not an error:"; cat "$d/out"; fail=1; }
exit $fail
