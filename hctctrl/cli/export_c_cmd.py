"""``hctctrl export-c``: the allocator of one system as C99 (:mod:`hctctrl.deploy.codegen`)."""

from __future__ import annotations

import argparse

from hctctrl.cli._arg_types import output_dir
from hctctrl.cli._outputs import commit, staging
from hctctrl.cli._systems import add_model_args, system_from_args

#: The infeasible modes the C code implements (hctctrl.deploy.codegen.spec.MODES, written out
#: here so that building the parser imports nothing heavy; a test checks the two agree).
MODES = ("least_squares",)


def cmd_export_c(args: argparse.Namespace) -> int:
    """Write ``hctctrl_alloc.h`` and ``hctctrl_alloc.c`` of the chosen system into ``--out``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.allocation import Allocator
    from hctctrl.deploy.codegen import FILES, generate, write

    system = system_from_args(args)
    sources = generate(Allocator(system, infeasible=args.infeasible))
    out = args.out
    with staging(out) as stage:  # both files or neither: an interrupted write leaves the old set
        write(sources, stage)
        paths = commit(stage, out, list(FILES))
    spec = sources.spec
    print(f"wrote {paths[0]} and {paths[1]}: {spec.name}, HCT_NQ = {spec.n_q}, HCT_NA = "
          f"{spec.n_a} ({spec.n_t} thrusters, {spec.n_c} cables, {spec.n_m} joints), infeasible "
          f"mode {spec.mode}, at most 2 x {spec.max_iter} dual Newton iterations and "
          f"{spec.ls_max_steps} least-squares steps per call; compile with e.g. cc -std=c99 "
          "-O2 -c hctctrl_alloc.c (link with -lm)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export-c`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser("export-c", help="write the allocator of a system as C99 (firmware)",
                       description="Write hctctrl_alloc.h and hctctrl_alloc.c: a self-contained "
                       "C99 allocator for one system (J_a^T(q), the exact dual Newton solver, "
                       "the least-squares mode, the fault mask; no heap, only <math.h>). It "
                       "answers as hctctrl.Allocator(system).allocate(q, f_q).")
    add_model_args(p)
    p.add_argument("--out", required=True, type=output_dir, metavar="DIR",
                   help="output directory (created if needed; hctctrl_alloc.h and "
                   "hctctrl_alloc.c there are replaced)")
    p.add_argument("--infeasible", choices=MODES, default=MODES[0],
                   help="infeasible mode baked into the C code (the scale mode is not "
                   "generated)")
    p.set_defaults(func=cmd_export_c)
