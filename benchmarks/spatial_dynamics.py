"""Time the spatial dynamics kernels, and Pinocchio on the rigid bodies when it is installed.

Run: ``python -m benchmarks.spatial_dynamics [--calls N]``. On the spatial
example at its default pose with ``qd = 0.1``: our recursive Newton-Euler
pass (added mass and current included), our CRBA mass matrix, the fast
evaluator, and an empty kernel taking the same chain record (the call's
fixed cost); then, with the ``[pinocchio]`` extra, Pinocchio's ``rnea`` and
``crba`` on the rigid part of the same system (no added mass, buoyancy, drag
or current: what Pinocchio can model). Medians of 7 repeats of N calls.
"""

from __future__ import annotations

import argparse
import timeit
from collections.abc import Callable

import numpy as np

from benchmarks._results import add_results_options, headline, quick_sizes, results_page
from benchmarks._timing import machine
from hctctrl import models


def _time(fun: Callable[[], object], calls: int) -> float:
    """Median over 7 repeats of the mean time of one call [us]."""
    return float(np.median(timeit.repeat(fun, number=calls, repeat=7))) / calls * 1e6


@results_page("spatial_dynamics", "Spatial dynamics kernels (and Pinocchio's)")
def main(argv: list[str] | None = None) -> int:
    """Run and print the Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=2000, help="calls per repeat")
    add_results_options(parser)
    args = parser.parse_args(argv)
    quick_sizes(args, parser, calls=10)
    import numba as nb

    from hctctrl.model import _compiled_rnea as kern

    system = models.spatial_example()
    n = system.n_q
    q = system.default_configuration().copy()
    qd, zero = np.full(n, 0.1), np.zeros(n)
    dyn = system.dynamics
    chain = dyn.chain_data
    ev = system.dynamics_evaluator()
    out, mm = np.empty(n), np.empty((n, n))

    @nb.njit
    def empty(c, q, qd, qdd, w1, w2, w3, rel, out):  # pragma: no cover - compiled
        out[0] = c.weight[0]

    empty(chain, q, qd, zero, 1.0, 1.0, 1.0, True, out)
    rows = [
        ("ours: recursive Newton-Euler kernel (bias, added mass and current)",
         _time(lambda: kern.rnea(chain, q, qd, zero, 1.0, 1.0, 1.0, True, out), args.calls)),
        ("ours: CRBA kernel (M with added mass)", _time(lambda: kern.crba(chain, q, mm),
                                                          args.calls)),
        ("ours: evaluate (M, C qd + D + Q, x_e, J_e, Jdot_e qd)",
         _time(lambda: ev.evaluate(q, qd), args.calls)),
        ("an empty kernel with the same arguments (call cost)",
         _time(lambda: empty(chain, q, qd, zero, 1.0, 1.0, 1.0, True, out), args.calls)),
    ]
    try:
        from hctctrl.model.pinocchio_model import pinocchio_model, rigid_part

        pm = pinocchio_model(rigid_part(system))
    except ImportError:
        print("Pinocchio not installed (pip install 'hctctrl[pinocchio]'): its rows are skipped")
    else:
        data = pm.model.createData()
        qp, vp, zp = q[pm.perm], qd[pm.perm], zero[pm.perm]
        rows += [
            ("Pinocchio rnea (rigid bodies only)",
             _time(lambda: pm.pin.rnea(pm.model, data, qp, vp, zp), args.calls)),
            ("Pinocchio crba (rigid bodies only)",
             _time(lambda: pm.pin.crba(pm.model, data, qp), args.calls)),
        ]
    n_b = len(system.description.links) + 1
    print(f"machine: {machine()}; spatial_example (n_q = {n}, {n_b} bodies), "
          f"medians of 7 x {args.calls} calls\n")
    print("| call | time [us] |")
    print("|---|---|")
    for name, t in rows:
        print(f"| {name} | {t:.1f} |")
    headline("spatial example: M, C qd + D + Q, x_e, J_e, Jdot_e qd in one call",
             f"{rows[2][1]:.1f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
