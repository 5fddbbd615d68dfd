"""``hctctrl serve`` in its own process, driven over DDS (loopback only) by a client of this test.

The client's message classes come from rosbags' ROS 2 definitions
(:mod:`ros_types`), not from the node. Its reference is a fresh
:class:`~hctctrl.Allocator` of the same system, fed the same accepted
requests in the same order: the node's answers must equal it bit for bit.
"""

from __future__ import annotations

import signal
import time

import numpy as np
import pytest
from ros_client import Client, domain_id, start_node, values

from hctctrl import Allocator, models
from hctctrl.deploy.serve_requests import coordinate_names

RATE = 1000.0  # requests per second
N_REQUESTS = 10_000


def _requests(system, n, rng):
    """``n`` (q, f_q): poses around the default, f_q = J_a^T(q) f_a, every tenth far outside."""
    q0 = np.array(system.default_configuration(), dtype=float)
    spread = np.r_[0.5, 0.5, 0.2, np.full(system.n_q - 3, 0.3)]
    lo, hi = system.actuator_bounds()
    qs = q0 + rng.uniform(-1.0, 1.0, (n, system.n_q)) * spread
    fqs = np.empty((n, system.n_q))
    for k in range(n):
        fqs[k] = system.actuation_matrix(qs[k]) @ rng.uniform(lo, hi)
        if k % 10 == 9:
            fqs[k] *= 4.0  # outside F_q: least squares
    return qs, fqs


def test_ten_thousand_requests_at_1_khz_answered_as_allocate_does(paper):
    rng = np.random.default_rng(7)
    qs, fqs = _requests(paper, N_REQUESTS, rng)
    names = list(coordinate_names(paper))
    domain, ns = domain_id(), "/bulk"
    node = start_node("--model", "paper_planar", "--domain", str(domain), "--namespace", ns,
                      "--max-age", "60")
    try:
        client = Client(domain, ns, thrusters=("thruster_1",))
        client.wait_matched()
        stamps: list[tuple[int, int]] = []
        statuses, commands, thrusts = [], [], []

        def collect(timeout):  # what has arrived (decoded while the client would sleep)
            statuses.extend(client.answers(N_REQUESTS - len(statuses), timeout))
            commands.extend(client.take(client.commands, N_REQUESTS - len(commands), timeout))
            thrusts.extend(client.take(client.thrust["thruster_1"], N_REQUESTS - len(thrusts),
                                       timeout))

        t0 = time.monotonic()
        for k in range(N_REQUESTS):
            stamps.append(client.send_configuration(names, qs[k].tolist()))
            client.send_force(fqs[k].tolist())
            if k % 50 == 49:
                collect(0.0)
            ahead = t0 + (k + 1) / RATE - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
        collect(60.0)
    finally:
        status, out, err = node.stop(signal.SIGTERM)
    assert status == 0, err
    assert out.splitlines()[-1].startswith("hctctrl serve: stopped by SIGTERM after 10000 requests")
    assert len(statuses) == len(commands) == len(thrusts) == N_REQUESTS  # every answer arrived
    ref = Allocator(paper)
    levels = {"optimal": 0, "fallback": 0, "least_squares": 1, "scaled": 1, "hold": 2}
    seen = set()
    which = {stamp: k for k, stamp in enumerate(stamps)}
    last = 0
    for k in range(N_REQUESTS):
        # the q it was allocated at, by its stamp: the latest configuration the node had
        # taken, which is its own or a neighbour's (topics are not ordered with each other:
        # the next configuration may arrive before a late request is handled, or this one
        # after it); never one older than an earlier answer's
        header = commands[k].header.stamp
        used = which[(header.sec, header.nanosec)]
        assert last <= used < N_REQUESTS
        last = used
        res = ref.allocate(qs[used], fqs[k])
        kv = values(statuses[k])
        assert kv["stamp"] == f"{header.sec}.{header.nanosec:09d}"
        assert kv["request"] == str(k + 1)
        assert commands[k].name == list(paper.actuator_names)
        assert np.array(commands[k].effort).tobytes() == res.f_a.tobytes(), (
            k, np.array(commands[k].effort) - res.f_a, kv, res)  # bit for bit
        assert np.float64(thrusts[k].data).tobytes() == res.f_a[:1].tobytes()
        assert kv["status"] == res.status.value
        assert statuses[k].level == levels[res.status.value]
        assert kv["feasible"] == ("true" if res.feasible else "false")
        assert kv["residual"] == repr(res.residual)
        seen.add(res.status.value)
    assert {"optimal", "least_squares"} <= seen


@pytest.fixture(scope="module")
def spatial_node():
    domain, ns = domain_id(1), "/faults"
    node = start_node("--model", "spatial_example", "--domain", str(domain), "--namespace", ns,
                      "--max-age", "30")
    spatial = models.spatial_example()
    client = Client(domain, ns, thrusters=spatial.actuator_names[:spatial.n_t])
    client.wait_matched()
    yield node, client, spatial
    if node.proc.poll() is None:
        node.stop(signal.SIGINT)


def _ask(client, names, q, f_q):
    stamp = client.send_configuration(names, list(map(float, q)))
    client.send_force(list(map(float, f_q)))
    (status,) = client.answers(1, timeout=30)
    return stamp, status


def test_faults_errors_and_a_clean_stop(spatial_node):
    node, client, system = spatial_node
    names = list(coordinate_names(system))
    ref = Allocator(system)
    q = np.array(system.default_configuration(), dtype=float)
    lo, hi = system.actuator_bounds()
    f_q = system.actuation_matrix(q) @ (0.3 * hi + 0.7 * np.maximum(lo, 0.0))

    def good(expect_zero=None):
        stamp, status = _ask(client, names, q, f_q)
        (cmd,) = client.take(client.commands, 1, timeout=30)
        res = ref.allocate(q, f_q)
        assert values(status)["status"] == res.status.value
        assert (cmd.header.stamp.sec, cmd.header.stamp.nanosec) == stamp
        f_a = np.array(cmd.effort)
        assert f_a.tobytes() == res.f_a.tobytes()
        for name, reader in client.thrust.items():
            (thrust,) = client.take(reader, 1, timeout=30)
            assert thrust.data == f_a[system.actuator_names.index(name)]
        if expect_zero is not None:
            assert f_a[expect_zero] == 0.0
        return f_a

    def refused(match):
        (status,) = client.answers(1, timeout=30)
        kv = values(status)
        assert status.level == 2 and kv["status"] == "rejected", status
        assert match in status.message, status.message
        assert client.take(client.commands, 1, timeout=0.3) == []  # no command for it

    f_a = good()
    busy = int(np.argmax(np.abs(f_a[: system.n_t])))
    assert f_a[busy] != 0.0
    # a fault zeroes that thruster in the next answer
    client.send_available([system.actuator_names[busy]], [0.0])
    mask = np.ones(system.n_a, dtype=bool)
    mask[busy] = False
    ref.set_available(mask)
    good(expect_zero=busy)
    # malformed requests: an ERROR each, no command, and the node keeps answering
    client.send_configuration(names, list(map(float, q)))
    client.send_force([float("nan")] + [0.0] * (system.n_q - 1))
    refused("data[0] = nan is not finite")
    client.send_force([0.0] * (system.n_q + 1))
    refused(f"data has {system.n_q + 1} values, expected {system.n_q}")
    client.send_force([float("nan")] * system.n_q)
    refused("is not finite")
    # a stale request and a malformed configuration
    sec, nanosec = time.time_ns() // 10**9 - 100, 0
    client.send_configuration(names, list(map(float, q)), stamp=(sec, nanosec))
    client.send_force(list(map(float, f_q)))
    refused("s old, more than the node's --max-age 30 s")
    client.send_configuration(names[:-1], list(map(float, q[:-1])))
    refused("configuration: name misses")
    client.send_force(list(map(float, f_q)))
    refused("no valid configuration")
    good(expect_zero=busy)  # still answering, still with the fault
    client.send_available([system.actuator_names[busy]], [1.0])
    ref.set_available(np.ones(system.n_a, dtype=bool))
    good()
    status, out, err = node.stop(signal.SIGINT)
    assert status == 0, err
    last = out.strip().splitlines()[-1]
    assert last.startswith("hctctrl serve: stopped by SIGINT after 9 requests")
    assert "4 answered with a command, 5 refused; 6 bad messages" in last
    assert "Traceback" not in err
    assert err.count("is not finite") == 1  # logged once per kind


def test_cmd_wrench_of_a_vehicle_without_arm(tmp_path):
    """A REP 103 body wrench is allocated as J_v(q)^T of its FRD twin (written out here)."""
    import dataclasses

    from hctctrl.model import HCTSystem

    d = models.spatial_example().description
    rov = HCTSystem(dataclasses.replace(d, name="rov", arm=None, default_configuration=None))
    path = rov.to_toml(tmp_path / "rov.toml")
    domain, ns = domain_id(2), "/rov"
    node = start_node("--file", str(path), "--domain", str(domain), "--namespace", ns,
                      "--max-age", "30")
    try:
        client = Client(domain, ns, wrench=True)
        client.wait_matched()
        ref = Allocator(rov)
        names = list(coordinate_names(rov))
        rng = np.random.default_rng(3)
        for _ in range(20):
            q = np.r_[rng.uniform(-2, 2, 3), rng.uniform(-0.4, 0.4, 3)]
            force, torque = rng.uniform(-40, 40, 3), rng.uniform(-5, 5, 3)
            client.send_configuration(names, q.tolist())
            stamp = client.send_wrench(force.tolist(), torque.tolist())
            (status,) = client.answers(1, timeout=30)
            (cmd,) = client.take(client.commands, 1, timeout=30)
            frd = np.r_[force[0], -force[1], -force[2], torque[0], -torque[1], -torque[2]]
            res = ref.allocate(q, rov.vehicle_jacobian(q).T @ frd)
            assert (cmd.header.stamp.sec, cmd.header.stamp.nanosec) == stamp
            assert values(status)["status"] == res.status.value
            assert np.array(cmd.effort).tobytes() == res.f_a.tobytes()
        client.send_wrench([float("nan"), 0.0, 0.0], [0.0, 0.0, 0.0])
        (status,) = client.answers(1, timeout=30)
        assert status.level == 2 and "wrench.force.x = nan is not finite" in status.message
    finally:
        code, out, err = node.stop()
    assert code == 0, err
    assert "stopped by SIGTERM after 21 requests (20 answered with a command, 1 refused" in out
