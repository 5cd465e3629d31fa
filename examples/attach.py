#!/usr/bin/env python3
"""Attach to a live `formation launch` and print the states its agents publish.

    python3 examples/attach.py RUN_DIR [--seconds S] [--agent ID ...]

A plain iceoryx2 client (the PyPI package `iceoryx2` 0.10, see
examples/requirements.txt), no code of formation: it reads RUN_DIR/run.json, joins
the run's iceoryx2 namespace with the prefix and root path given there, and
subscribes to every agent's observer service (`observe/<agent>`), which never makes
the run wait for it. It prints what it receives as CSV in trajectory.csv's columns
(floats in Python's shortest round-trip form, so a state compares with the
trajectory row of the same step and agent bit for bit) until the run ends (its
iceoryx2 folder is gone) or S seconds have passed.

A reader that falls behind loses the oldest samples of its queue, nothing else: in
realtime runs a sample holds one state, in deterministic runs a batch of
consecutive states of one agent.
"""

import argparse
import ctypes
import json
import math
import os
import sys
import time

import iceoryx2 as iox2


class StateMsg(ctypes.Structure):
    """One agent's state at one step, as it lies in shared memory (104 bytes)."""

    _fields_ = [
        ("layout", ctypes.c_uint64),
        ("step", ctypes.c_uint64),
        ("t", ctypes.c_double),
        ("cos", ctypes.c_double),
        ("sin", ctypes.c_double),
        ("x", ctypes.c_double),
        ("y", ctypes.c_double),
        ("vx", ctypes.c_double),
        ("vy", ctypes.c_double),
        ("omega", ctypes.c_double),
        ("sent_ns", ctypes.c_uint64),
        ("input_step", ctypes.c_uint64),
        ("input_age_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The type name the run's services were created with."""
        return "FormationStateV2"


POLL_S = 0.002


def run_config(attachment):
    """The run's iceoryx2 config: defaults plus its prefix and root path."""
    config = iox2.config.default()
    config.global_cfg.prefix = iox2.FileName.new(attachment["prefix"])
    config.global_cfg.root_path = iox2.Path.new(attachment["root_path"])
    # As the run's own processes: dead processes are the launcher's to clean up.
    config.global_cfg.node.cleanup_dead_nodes_on_creation = False
    config.global_cfg.node.cleanup_dead_nodes_on_destruction = False
    config.global_cfg.service.cleanup_dead_nodes_on_open = False
    return config


def check_message(message):
    """Refuses a run whose message layout this script does not know."""
    if message["type_name"] != StateMsg.type_name():
        sys.exit(f"attach.py: the run sends {message['type_name']}, not FormationStateV2")
    if message["size"] != ctypes.sizeof(StateMsg):
        sys.exit(f"attach.py: states of {message['size']} bytes, expected 104")


def open_observer(node, name):
    """A subscriber to the observer service `name`, or None while it does not exist."""
    try:
        service = (
            node.service_builder(iox2.ServiceName.new(name))
            .publish_subscribe(iox2.Slice[StateMsg])
            .open()
        )
    except iox2.PublishSubscribeOpenError:
        return None
    return service, service.subscriber_builder().create()


def row(agent, m):
    """A trajectory.csv row of state `m` of `agent`."""
    theta = math.atan2(m.sin, m.cos)
    fields = (m.t, m.x, m.y, theta, m.vx, m.vy, m.omega)
    return f"{m.step},{fields[0]!r},{agent}," + ",".join(repr(v) for v in fields[1:])


def drain(agent, subscriber, layout, out):
    """Prints every queued state of `agent`; returns how many."""
    states = 0
    while True:
        sample = subscriber.receive()
        if sample is None:
            return states
        payload = sample.payload()
        # The states in this sample. (In iceoryx2 0.10's Python binding a received
        # slice's `len()` counts bytes, not elements; the header counts elements.)
        for i in range(sample.header.number_of_elements):
            m = payload[i]
            if m.layout != layout:
                print(f"attach.py: {agent}: a state with layout {m.layout:#x}", file=sys.stderr)
                continue
            out.append(row(agent, m))
            states += 1
        # Release the sample at once: an observer may hold only a few.
        sample.delete()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", help="the launch's output folder (with run.json)")
    parser.add_argument("--seconds", type=float, default=None, help="stop after this long")
    parser.add_argument("--agent", action="append", help="only this agent (repeatable)")
    args = parser.parse_args()

    with open(os.path.join(args.run_dir, "run.json"), encoding="utf-8") as f:
        attachment = json.load(f)["iceoryx2"]
    check_message(attachment["message"])
    root = attachment["root_path"]
    wanted = [
        a for a in attachment["agents"]
        if a["services"]["observer"] and (not args.agent or a["id"] in args.agent)
    ]
    if not wanted:
        sys.exit("attach.py: no observer service to attach to (launch --observers 0?)")
    if not os.path.isdir(root):
        sys.exit(f"attach.py: the run is not live ({root} does not exist)")

    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    node = (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new("attach-py"))
        .config(run_config(attachment))
        .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
        .create(iox2.ServiceType.Ipc)
    )
    layout = attachment["message"]["layout"]
    ports = {}
    counts = {a["id"]: 0 for a in wanted}
    print("step,t,id,x,y,theta,vx,vy,omega")
    began = time.monotonic()
    # The run has ended when its iceoryx2 folder is gone.
    while os.path.isdir(root):
        if args.seconds is not None and time.monotonic() - began > args.seconds:
            break
        for agent in wanted:
            agent_id = agent["id"]
            if agent_id not in ports:
                # An agent creates its observer service when it starts.
                port = open_observer(node, agent["services"]["observer"])
                if port is None:
                    continue
                ports[agent_id] = port
                print(f"attach.py: attached to {agent_id}", file=sys.stderr, flush=True)
            out = []
            counts[agent_id] += drain(agent_id, ports[agent_id][1], layout, out)
            if out:
                print("\n".join(out))
        time.sleep(POLL_S)
    sys.stdout.flush()
    summary = ", ".join(f"{a} {n}" for a, n in counts.items())
    print(f"attach.py: states read: {summary}", file=sys.stderr)


if __name__ == "__main__":
    main()
