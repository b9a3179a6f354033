#!/usr/bin/python3
"""Whether two rheo2d results files hold the same numbers, to the bit.

    /usr/bin/python3 tools/same_results.py a.h5 b.h5

Every dataset and attribute is compared byte for byte (NaN equals NaN of the
same bits), except the groups named `provenance` (host, times, command line,
git commit), which differ between any two runs. Exit status 0 when equal, 1
when not (the first differing paths are printed), 2 on a file it cannot read.
Use it to check that a change to the engine leaves a scene's results alone,
or that a rerun reproduces a published file.
"""

import sys

import h5py
import numpy as np


def items(group, out, path=""):
    for name, value in group.attrs.items():
        out[f"{path}@{name}"] = value
    for name, obj in group.items():
        if name == "provenance":
            continue
        if isinstance(obj, h5py.Group):
            items(obj, out, f"{path}/{name}")
        else:
            out[f"{path}/{name}"] = obj[()]
            for a, value in obj.attrs.items():
                out[f"{path}/{name}@{a}"] = value
    return out


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.hasobject:  # variable-length strings: compare the values, not their pointers
        return a.tolist() == b.tolist()
    return a.tobytes() == b.tobytes()


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    try:
        with h5py.File(sys.argv[1], "r") as fa, h5py.File(sys.argv[2], "r") as fb:
            a, b = items(fa, {}), items(fb, {})
    except OSError as e:
        print(f"same_results.py: {e}", file=sys.stderr)
        return 2
    differ = sorted(set(a) ^ set(b)) + [k for k in sorted(set(a) & set(b)) if not same(a[k], b[k])]
    for k in differ[:20]:
        print(f"  differs: {k}" + ("" if k in a and k in b else " (in one file only)"))
    verdict = "DIFFERENT" if differ else "same"
    print(f"{verdict}: {sys.argv[1]} and {sys.argv[2]} ({len(a)} items compared, provenance skipped)")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
