"""Prototype for issue 14 §4 (readable base parameters), since wired in as
dyngen.derive.base.scan_order, which this now calls: the combinations it prints are those
dyngen generates.

dyngen.derive.base keeps each column of the observation matrix that is independent of
those kept before it. Scanning the standard parameters in order (link 1 first), as it did
before issue 14, gives large coefficients; scanning instead the parameters Khalil's
regrouping keeps (XX, XY, XZ, YZ, ZZ, MX, MY of every link, then the joint parameters)
before those it eliminates (YY, MZ, M) gives his combinations (XXR = XX − YY + …,
MXR = MX + a·M …): on the PUMA 560 the largest |coefficient| is 1.0 instead of 2426.65
(scanning in order: b2 = m2 − 5.36·I_zz2 + 2426.65·I_yy3 + …). Standard DH puts joint i's
axis on z_{i-1}, so for the first links the grouping differs from Khalil's modified-DH
tables (I_yy1 joins b9 and b13 here).

Run: python bench/base_parameter_order.py [robots/puma560.yaml]
"""

from __future__ import annotations

import sys

import numpy as np

from dyngen.derive import base
from dyngen.derive.regressor import ParameterLayout
from dyngen.load import load_robot
from dyngen.pipeline import identification_problem


def main() -> None:
    robot = load_robot(sys.argv[1] if len(sys.argv) > 1 else "robots/puma560.yaml").robot
    model = identification_problem(robot)
    w = base.observation_matrix(robot, model.dynamics.regressor)
    names = model.standard_names
    order = base.scan_order(ParameterLayout.of(robot))
    kept = sorted(order[k] for k in base.independent_columns(w[:, order]))
    dependent = [k for k in range(w.shape[1]) if k not in kept]
    scale = np.linalg.norm(w, axis=0)
    scale[scale == 0] = 1.0
    k_matrix = np.linalg.lstsq(w[:, kept] / scale[kept], w[:, dependent] / scale[dependent])[0]
    k_matrix = k_matrix / scale[kept][:, None] * scale[dependent][None, :]
    for j, k in enumerate(kept):
        terms = [names[k]] + [
            f"{k_matrix[j, c]:+.6g}*{names[d]}"
            for c, d in enumerate(dependent)
            if abs(k_matrix[j, c]) > 1e-9
        ]
        print(f"b{j + 1} = " + " ".join(terms))
    print(f"{len(kept)} base parameters; largest |coefficient| {np.abs(k_matrix).max():.6g}")


if __name__ == "__main__":
    main()
