"""The store of Testing/insitu/fortran_example.f90: step 1 (v(i, j, k), x fastest) and step 3
(the same field declared w(k, j, i), passed z fastest) hold the same RAF within 1e-6.

    python3 check_fortran_store.py STORE
"""
import sys

import numpy as np

import raf


def main(path):
    steps = {e.time_step: e for e in raf.open(path)}
    if sorted(steps) != [1, 3]:
        print("FAIL: entries of steps %s, expected [1, 3]" % sorted(steps))
        return 1
    worst = 0.0
    for name in ("attenuation", "transmittance"):
        a, b = getattr(steps[1], name), getattr(steps[3], name)
        if a.shape != b.shape:
            print("FAIL: %s shapes %s and %s" % (name, a.shape, b.shape))
            return 1
        worst = max(worst, float(np.abs(a - b).max()))
    print("fortran store: steps 1 (x fastest) and 3 (z fastest) differ by %.3g" % worst)
    return 0 if worst <= 1e-6 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
