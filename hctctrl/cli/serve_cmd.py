"""``hctctrl serve``: the allocation node over DDS for ROS 2 (:mod:`hctctrl.deploy.serve`)."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from types import FrameType

from hctctrl.cli._arg_types import float_in, int_in
from hctctrl.cli._systems import add_model_args, system_from_args

#: Request rate the controller keeps [Hz]: the node reports STALE after 10 silent periods.
RATE = float_in(0.0, 1e5, low_open=True, unit="Hz")
#: Oldest request answered with a command [s]; beyond an hour a "stamp" is no stamp.
MAX_AGE = float_in(0.0, 3600.0, low_open=True, unit="s")


def _domain_type() -> argparse._ActionType:
    from hctctrl.deploy.serve_topics import MAX_DOMAIN

    return int_in(0, MAX_DOMAIN)


def _check(system_name: str, args: argparse.Namespace) -> int:
    """Print the topics, types and QoS the node would use (nothing is started)."""
    from hctctrl.deploy.serve_answers import STALE_PERIODS
    from hctctrl.deploy.serve_requests import coordinate_names
    from hctctrl.deploy.serve_topics import dds_config, qos_text, topic_plan

    system = system_from_args(args)
    plan = topic_plan(system, args.namespace)
    _, dds = dds_config()
    print(f"hctctrl serve --check: {system_name}, domain {args.domain}, namespace "
          f"{plan[0].name.rsplit('/', 1)[0] or '/'}; DDS: {dds}")
    print(f"  QoS: in {qos_text('in')}; out {qos_text('out')}; requests older than "
          f"{args.max_age:g} s are refused; STALE after {STALE_PERIODS / args.rate:g} s "
          "without a request")
    print(f"  coordinates (order of q and f_q): {' '.join(coordinate_names(system))}")
    print(f"  actuators (order of actuator_commands): {' '.join(system.actuator_names)}")
    width = max(len(s.name) for s in plan)
    for s in plan:
        print(f"  {s.direction:3s} {s.name:{width}s}  {s.ros_type:38s} {s.dds_name}  "
              f"[{s.dds_type}]  {s.role}")
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    """Run the node until Ctrl-C or SIGTERM (exit 0), or print its plan with ``--check``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.deploy.serve_topics import require_dds, topic_plan

    system = system_from_args(args)
    topic_plan(system, args.namespace)  # a bad namespace or thruster name: before DDS
    if args.check:
        return _check(system.name, args)
    require_dds()
    from hctctrl.deploy.serve import AllocationNode

    logging.basicConfig(level=logging.INFO, stream=sys.stderr,
                        format="hctctrl serve: %(message)s")
    node = AllocationNode(system, namespace=args.namespace, domain=args.domain,
                          max_age=args.max_age, rate=args.rate)
    stopped = {"by": ""}

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stopped["by"] = signal.Signals(signum).name
        node.stop()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        print(f"hctctrl serve: {system.name} on domain {args.domain}, "
              f"{len(node.plan)} topics under {node.plan[0].name.rsplit('/', 1)[0] or '/'} "
              f"({node.dds_description}); Ctrl-C to stop", flush=True)
        counts = node.spin()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        node.close()
    bad = sum(counts.bad_messages.values())
    print(f"hctctrl serve: stopped by {stopped['by'] or 'request'} after {counts.requests} "
          f"requests ({counts.answered} answered with a command, {counts.rejected} refused; "
          f"{bad} bad messages)", flush=True)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``serve`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser(
        "serve", help="run the allocator as a ROS 2-compatible node over DDS",
        description="Answer each cmd_generalized_force (or cmd_wrench) with actuator commands "
        "and a diagnostic status, at the latest configuration, over DDS with ROS 2's topic "
        "and type names (needs the ros extra: pip install 'hctctrl[ros]'). See "
        "docs/guide/ros2.md.")
    add_model_args(p)
    p.add_argument("--rate", type=RATE, default=100.0, metavar="HZ",
                   help="request rate of the controller: a STALE status after 10 periods "
                   "without a request")
    p.add_argument("--domain", type=_domain_type(), default=0, metavar="ID",
                   help="ROS 2 domain id (ROS_DOMAIN_ID)")
    p.add_argument("--namespace", default="", metavar="NS",
                   help="ROS 2 namespace of the topics, e.g. /bluerov (default: none)")
    p.add_argument("--max-age", type=MAX_AGE, default=0.5, metavar="S",
                   help="oldest request stamp answered with a command [s]; older ones get "
                   "an ERROR status")
    p.add_argument("--check", action="store_true",
                   help="print the topics, types and QoS, and exit")
    p.set_defaults(func=cmd_serve)
