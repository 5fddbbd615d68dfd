"""A ROS 2-style client of ``hctctrl serve`` in another process, with rosbags-built types.

The node runs as ``python -m hctctrl serve`` (:func:`start_node`); the client
talks to it over DDS on the loopback interface only, with message classes
built from rosbags' ROS 2 definitions (:mod:`ros_types`), never the node's.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Any

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from ros_types import ros_class

from hctctrl.deploy.serve_topics import LOOPBACK_CONFIG

#: The client's DDS settings: the node's loopback-only ones (127.0.0.1, unicast discovery).
LOOPBACK = LOOPBACK_CONFIG

JS, FMA, F64 = (ros_class("sensor_msgs/msg/JointState"),
                ros_class("std_msgs/msg/Float64MultiArray"), ros_class("std_msgs/msg/Float64"))
WS, DS = ros_class("geometry_msgs/msg/WrenchStamped"), ros_class(
    "diagnostic_msgs/msg/DiagnosticStatus")
HEADER, TIME = ros_class("std_msgs/msg/Header"), ros_class("builtin_interfaces/msg/Time")
LAYOUT = ros_class("std_msgs/msg/MultiArrayLayout")


def domain_id(k: int = 0) -> int:
    """Domain id ``k`` (0, 1 or 2) of this test process: two test runs do not hear each other.

    Under pytest-xdist each worker's ids are its own residue modulo the number of
    workers, so two workers of one run never share a domain (their process ids may
    agree modulo 80); ids stay within 150-229.
    """
    count = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:] or 0)
    return 150 + worker + count * (k + 3 * (os.getpid() % max(1, 80 // (3 * count))))


@dataclass
class Node:
    """A running ``hctctrl serve`` process."""

    proc: subprocess.Popen
    first_line: str

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 30.0) -> tuple[int, str, str]:
        """Send ``sig``; ``(exit status, stdout, stderr)``."""
        self.proc.send_signal(sig)
        out, err = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, self.first_line + out, err


def start_node(*args: str, timeout: float = 120.0) -> Node:
    """``python -m hctctrl serve ARGS`` with loopback DDS, once it says it runs."""
    env = {k: v for k, v in os.environ.items() if k != "CYCLONEDDS_URI"}
    proc = subprocess.Popen([sys.executable, "-m", "hctctrl", "serve", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = proc.stdout.readline() if proc.stdout else ""
    if "Ctrl-C to stop" not in line:
        proc.kill()
        out, err = proc.communicate(timeout=timeout)
        raise RuntimeError(f"the node did not start: {line}{out}{err}")
    return Node(proc, line)


def stamp_now() -> tuple[int, int]:
    """``(sec, nanosec)`` of the system clock."""
    ns = time.time_ns()
    return ns // 1_000_000_000, ns % 1_000_000_000


class Client:
    """Publishes requests to the node and collects its answers.

    Parameters
    ----------
    domain : int
    namespace : str
        ``/ns`` of the node.
    thrusters : sequence of str
        Thruster names whose ``cmd_thrust`` the client subscribes to.
    """

    def __init__(self, domain: int, namespace: str, thrusters: tuple[str, ...] = (),
                 wrench: bool = False) -> None:
        self.domain = Domain(domain, LOOPBACK)
        self.dp = DomainParticipant(domain)
        reliable = Policy.Reliability.Reliable(duration(milliseconds=100))
        qos = Qos(reliable, Policy.History.KeepAll)

        def topic(name: str, cls: type) -> Any:
            return Topic(self.dp, f"rt{namespace}/{name}", cls)

        self.config = DataWriter(self.dp, topic("configuration", JS), qos)
        self.force = DataWriter(self.dp, topic("cmd_generalized_force", FMA), qos)
        self.available = DataWriter(self.dp, topic("actuator_available", JS), qos)
        self.wrench = DataWriter(self.dp, topic("cmd_wrench", WS), qos) if wrench else None
        self.commands = DataReader(self.dp, topic("actuator_commands", JS), qos)
        self.status = DataReader(self.dp, topic("allocation_status", DS), qos)
        self.thrust = {t: DataReader(self.dp, topic(f"{t}/cmd_thrust", F64), qos)
                       for t in thrusters}

    def wait_matched(self, timeout: float = 30.0) -> None:
        """Until the node's readers and writers have matched ours."""
        end = time.monotonic() + timeout
        writers = (self.config, self.force, self.available,
                   *((self.wrench,) if self.wrench is not None else ()))
        readers = (self.commands, self.status, *self.thrust.values())
        while time.monotonic() < end:
            if all(w.get_matched_subscriptions() for w in writers) and all(
                    r.get_matched_publications() for r in readers):
                return
            time.sleep(0.05)
        raise TimeoutError("the node's topics did not match within the time limit")

    def send_configuration(self, names: list[str], q: list[float],
                           stamp: tuple[int, int] | None = None) -> tuple[int, int]:
        """Publish q; returns its stamp."""
        sec, nanosec = stamp_now() if stamp is None else stamp
        self.config.write(JS(header=HEADER(stamp=TIME(sec=sec, nanosec=nanosec), frame_id=""),
                             name=names, position=q, velocity=[], effort=[]))
        return sec, nanosec

    def send_force(self, f_q: list[float]) -> None:
        """Publish a request f_q."""
        self.force.write(FMA(layout=LAYOUT(dim=[], data_offset=0), data=f_q))

    def send_wrench(self, force: list[float], torque: list[float],
                    stamp: tuple[int, int] | None = None) -> tuple[int, int]:
        """Publish a body wrench request (REP 103: x forward, y left, z up); returns its stamp."""
        sec, nanosec = stamp_now() if stamp is None else stamp
        vec = ros_class("geometry_msgs/msg/Vector3")
        wrench = ros_class("geometry_msgs/msg/Wrench")(force=vec(x=force[0], y=force[1],
                                                                 z=force[2]),
                                                       torque=vec(x=torque[0], y=torque[1],
                                                                  z=torque[2]))
        self.wrench.write(WS(header=HEADER(stamp=TIME(sec=sec, nanosec=nanosec),
                                           frame_id="base_link"), wrench=wrench))
        return sec, nanosec

    def send_available(self, names: list[str], effort: list[float]) -> None:
        """Publish a fault mask."""
        self.available.write(JS(header=HEADER(stamp=TIME(sec=0, nanosec=0), frame_id=""),
                                name=names, position=[], velocity=[], effort=effort))

    @staticmethod
    def take(reader: Any, n: int, timeout: float = 60.0, keep: Any = None) -> list[Any]:
        """Up to ``n`` samples of ``reader`` (those ``keep`` accepts), fewer at the time limit.

        A timeout of 0 takes what has arrived and returns.
        """
        out: list[Any] = []
        end = time.monotonic() + timeout
        while len(out) < n:
            got = [s for s in reader.take(min(1000, n - len(out)))
                   if getattr(s, "sample_info", None) is not None and s.sample_info.valid_data]
            out += [s for s in got if keep is None or keep(s)]
            if not got:
                if time.monotonic() >= end:
                    break
                time.sleep(0.01)
        return out

    def answers(self, n: int, timeout: float = 60.0) -> list[Any]:
        """The next ``n`` statuses that answer requests (STALE ones left out)."""
        return self.take(self.status, n, timeout, keep=lambda s: s.level != 3)


def values(status: Any) -> dict[str, str]:
    """A DiagnosticStatus's key-value pairs."""
    return {kv.key: kv.value for kv in status.values}
