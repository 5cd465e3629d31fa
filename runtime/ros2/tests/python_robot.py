#!/usr/bin/env python3
"""Independent simulated ROS 2 robot(s) for the ROS 2 tests of runtime/ros2.

It speaks rmw_zenoh_cpp's wire format (ROS 2 Jazzy) on a Zenoh session. It is
written only with the PyPI packages `rosbags` (CDR, RIHS01 hashes) and
`eclipse-zenoh`, and shares no code with the Rust implementation, so a test
that drives it from the Rust runtime checks the Rust encoding against an
independent one.

For each --namespace NS, one node `python_robot`:
* subscribes to geometry_msgs/msg/Twist (or TwistStamped) on NS/<cmd>;
  samples without a valid 33-byte rmw_zenoh attachment, or whose CDR does
  not decode, are counted as malformed and ignored (rmw_zenoh drops them);
* integrates SE(2) kinematics exactly (exponential map) over each period
  1/rate with the last body twist (vx = linear.x, vy = linear.y,
  omega = angular.z);
* publishes nav_msgs/msg/Odometry on NS/<odom> at --rate Hz;
* declares the node, subscription and publisher liveliness tokens.

Usage:
  python_robot.py [--listen EP]... [--connect EP]... [--namespace NS]...
      [--pose X,Y,THETA]... [--domain 0] [--cmd cmd_vel]
      [--cmd-type Twist|TwistStamped] [--odom odom] [--rate 50]
      [--duration S] [--silent-after S] [--report FILE] [--junk] [--graph-after S]
      [--keys rmw_zenoh|ros2dds]
Without --listen and --connect it listens on tcp/127.0.0.1:7447 (peer mode,
multicast scouting off). It prints `ready` once everything is declared, runs
until SIGINT/SIGTERM (or --duration), then closes the session and writes the
JSON report: {"zid", "domain", "tokens", "robots": {NS: {...}}}.
"""

import argparse
import itertools
import json
import math
import os
import signal
import struct
import sys
import threading
import time

import numpy as np
import zenoh
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
ODOM = 'nav_msgs/msg/Odometry'
POSE = 'geometry_msgs/msg/PoseStamped'
NODE_NAME = 'python_robot'
ENCLAVE = '/'
QOS_DEPTH = 10  # what rclcpp's QoS(10) asks for: keep last 10, reliable, volatile


def dds_name(ros_type):
    """'nav_msgs/msg/Odometry' -> 'nav_msgs::msg::dds_::Odometry_'."""
    pkg, kind, name = ros_type.split('/')
    return f'{pkg}::{kind}::dds_::{name}_'


def mangle(name):
    return name.replace('/', '%')


def qos_keyexpr(depth):
    """rmw_zenoh's token QoS `rel:dur:hist,depth:dl:ls:lv,lease`, each field
    empty when equal to its default (reliable, volatile, keep last 42, infinite
    durations, automatic liveliness). After best_available, a keep-last
    reliable volatile profile differs from the default only in its depth."""
    return f"::,{'' if depth == 42 else depth}:,:,:,,"


def fq_name(ns, name):
    return name if name.startswith('/') else ns.rstrip('/') + '/' + name


KEYS = 'rmw_zenoh'  # or 'ros2dds' (--keys): zenoh-bridge-ros2dds's keys


def data_key(domain, topic, ros_type, type_hash):  # '*' as hash to subscribe
    if KEYS == 'ros2dds':  # the bridge: the topic alone, no domain, type or hash
        return topic.strip('/')
    return f'{domain}/{topic.strip("/")}/{dds_name(ros_type)}/{type_hash}'


def token_key(zid, domain, nid, eid, kind, ns, topic=None, ros_type=None):
    parts = ['@ros2_lv', str(domain), zid, str(nid), str(eid), kind,
             mangle(ENCLAVE), mangle(ns), NODE_NAME]
    if topic is not None:
        parts += [mangle(topic), mangle(dds_name(ros_type)),
                  mangle(TS.hash_rihs01(ros_type)), qos_keyexpr(QOS_DEPTH)]
    return '/'.join(parts)


class AttachmentWriter:
    """i64 LE sequence number (from 1), i64 LE source timestamp (ns since the
    epoch), LEB128 length 16 (0x10), 16-byte GID random per publisher."""

    def __init__(self):
        self.seq, self.gid = 0, os.urandom(16)

    def next(self):
        self.seq += 1
        return struct.pack('<qq', self.seq, time.time_ns()) + b'\x10' + self.gid


def parse_attachment(att):
    """(seq, timestamp, gid), or None if missing or malformed."""
    b = att.to_bytes() if att is not None else b''
    if len(b) < 33 or b[16] != 0x10:
        return None
    seq, stamp = struct.unpack_from('<qq', b)
    return seq, stamp, b[17:33]


def se2_step(x, y, th, vx, vy, w, dt):
    """Exact pose after moving with body twist (vx, vy, w) for dt."""
    a = w * dt
    if abs(a) < 1e-6:  # series of sin(a)/w and (1 - cos(a))/w
        s, c = dt * (1 - a * a / 6), dt * a / 2 * (1 - a * a / 12)
    else:
        s, c = math.sin(a) / w, (1 - math.cos(a)) / w
    dx, dy = s * vx - c * vy, c * vx + s * vy  # displacement in the body frame
    ct, st = math.cos(th), math.sin(th)
    return x + ct * dx - st * dy, y + st * dx + ct * dy, math.remainder(th + a, math.tau)


def twist_dict(t):
    return {'linear': [t.linear.x, t.linear.y, t.linear.z],
            'angular': [t.angular.x, t.angular.y, t.angular.z]}


class Robot:
    def __init__(self, ns, pose, cmd_type, lock):
        self.ns, self.cmd_type, self.lock = ns, cmd_type, lock
        self.x, self.y, self.th = pose
        zero = T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0)
        self.twist = T['geometry_msgs/msg/Twist'](linear=zero, angular=zero)
        self.commands = self.malformed = self.odom_published = self.junk_published = 0
        self.last_seq = None
        self.last_nonzero = self.first_zero_after = None  # (monotonic_ns, time_ns)
        self.silent_since = None  # monotonic_ns of the first Odometry not published
        self.stops = []  # every zero command received after a nonzero one

    def on_command(self, sample):  # runs on a zenoh thread
        mono, wall = time.monotonic_ns(), time.time_ns()
        att = parse_attachment(sample.attachment)
        try:
            msg = TS.deserialize_cdr(sample.payload.to_bytes(), self.cmd_type)
        except Exception:  # noqa: BLE001 -- any decoding failure is malformed
            msg = None
        with self.lock:
            if (att is None and KEYS == 'rmw_zenoh') or msg is None:
                self.malformed += 1
                return
            tw = msg.twist if self.cmd_type.endswith('TwistStamped') else msg
            self.commands += 1
            self.last_seq = att[0] if att is not None else None
            self.twist = tw
            if any(v for vs in twist_dict(tw).values() for v in vs):  # zero: all six are 0
                self.last_nonzero, self.first_zero_after = (mono, wall), None
            elif self.last_nonzero is not None and self.first_zero_after is None:
                self.first_zero_after = (mono, wall)
                self.stops.append(mono)

    def step(self, periods, dt):
        with self.lock:
            tw = self.twist
        for _ in range(periods):
            self.x, self.y, self.th = se2_step(self.x, self.y, self.th, tw.linear.x,
                                               tw.linear.y, tw.angular.z, dt)
        return tw

    def odometry(self, stamp_ns, tw):
        g, h = 'geometry_msgs/msg/', self.th / 2
        yaw = T[g + 'Quaternion'](x=0.0, y=0.0, z=math.sin(h), w=math.cos(h))
        pose = T[g + 'Pose'](position=T[g + 'Point'](x=self.x, y=self.y, z=0.0), orientation=yaw)
        stamp = T['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
        return T[ODOM](header=T['std_msgs/msg/Header'](stamp=stamp, frame_id='odom'),
                       child_frame_id='base_link',
                       pose=T[g + 'PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
                       twist=T[g + 'TwistWithCovariance'](twist=tw, covariance=np.zeros(36)))

    def pose_stamped(self, stamp_ns):
        g = 'geometry_msgs/msg/'
        stamp = T['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
        pose = T[g + 'Pose'](position=T[g + 'Point'](x=self.x, y=self.y, z=0.0),
                             orientation=T[g + 'Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0))
        return T[POSE](header=T['std_msgs/msg/Header'](stamp=stamp, frame_id='odom'), pose=pose)

    def report(self):
        def times(t):  # receive time: CLOCK_MONOTONIC and Unix epoch ns
            return None if t is None else {'monotonic_ns': t[0], 'time_ns': t[1]}
        return {'commands': self.commands, 'malformed': self.malformed,
                'last_sequence_number': self.last_seq, 'odom_published': self.odom_published,
                'junk_published': self.junk_published,
                'last_nonzero_command': times(self.last_nonzero),
                'first_zero_command_after': times(self.first_zero_after),
                'silent_since_monotonic_ns': self.silent_since,
                'stops_monotonic_ns': self.stops,
                'last_command': twist_dict(self.twist),
                'final_pose': {'x': self.x, 'y': self.y, 'theta': self.th}}


def parse_args():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    for name, meta in [('connect', 'ENDPOINT'), ('listen', 'ENDPOINT'), ('namespace', 'NS'),
                       ('pose', 'X,Y,THETA')]:
        p.add_argument('--' + name, action='append', default=[], metavar=meta)
    p.add_argument('--domain', type=int, default=0)
    p.add_argument('--cmd', default='cmd_vel')
    p.add_argument('--cmd-type', choices=['Twist', 'TwistStamped'], default='Twist')
    p.add_argument('--odom', default='odom')
    p.add_argument('--rate', type=float, default=50.0)
    p.add_argument('--duration', type=float)
    p.add_argument('--silent-after', type=float)
    p.add_argument('--report')
    p.add_argument('--keys', choices=['rmw_zenoh', 'ros2dds'], default='rmw_zenoh',
                   help="ros2dds: zenoh-bridge-ros2dds's keys (the topic alone), samples "
                        'without the attachment, no liveliness tokens')
    p.add_argument('--graph-after', type=float, metavar='S',
                   help='S seconds after ready, list every liveliness token of the domain '
                        '(what `ros2 node list` and `ros2 topic list` read) into the report')
    p.add_argument('--junk', action='store_true',
                   help='every tenth period also publish, on the odometry topic, a truncated '
                        'Odometry and a geometry_msgs/msg/PoseStamped (both with a valid '
                        'attachment): a receiver must count them and never apply them')
    a = p.parse_args()
    a.namespace = ['/' + ns.strip('/') for ns in a.namespace or ['/robot1']]
    if len(set(a.namespace)) != len(a.namespace) or len(a.pose) > len(a.namespace):
        p.error('namespaces must be distinct, with at most one --pose each')
    try:
        a.pose = [tuple(float(v) for v in s.split(',')) for s in a.pose]
    except ValueError:
        p.error('--pose takes X,Y,THETA')
    if any(len(q) != 3 for q in a.pose) or a.rate <= 0:
        p.error('--pose takes X,Y,THETA; --rate must be positive')
    a.pose += [(0.0, 0.0, 0.0)] * (len(a.namespace) - len(a.pose))
    if not a.listen and not a.connect:
        a.listen = ['tcp/127.0.0.1:7447']
    return a


def main():
    global KEYS
    args = parse_args()
    KEYS = args.keys
    # The handler only appends to a list: a handler that takes a lock (Event.set)
    # can deadlock against the main thread it interrupts inside Event.wait.
    stopping = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stopping.append(True))

    conf = zenoh.Config()
    conf.insert_json5('mode', '"peer"')
    conf.insert_json5('scouting/multicast/enabled', 'false')
    if args.listen:
        conf.insert_json5('listen/endpoints', json.dumps(args.listen))
    if args.connect:
        conf.insert_json5('connect/endpoints', json.dumps(args.connect))
    session = zenoh.open(conf)
    zid = str(session.info.zid())

    cmd_type = f'geometry_msgs/msg/{args.cmd_type}'
    lock = threading.Lock()
    robots, entities, tokens = [], [], []
    next_id = itertools.count()  # rmw_zenoh's per-context entity counter, from 0
    for ns, pose in zip(args.namespace, args.pose):
        r = Robot(ns, pose, cmd_type, lock)
        cmd_topic, odom_topic = fq_name(ns, args.cmd), fq_name(ns, args.odom)
        nid = next(next_id)
        sub = session.declare_subscriber(data_key(args.domain, cmd_topic, cmd_type, '*'),
                                         r.on_command)
        odom_key = data_key(args.domain, odom_topic, ODOM, TS.hash_rihs01(ODOM))
        pub = session.declare_publisher(odom_key)
        keys = [token_key(zid, args.domain, nid, nid, 'NN', ns),
                token_key(zid, args.domain, nid, next(next_id), 'MS', ns, cmd_topic, cmd_type),
                token_key(zid, args.domain, nid, next(next_id), 'MP', ns, odom_topic, ODOM)]
        if KEYS == 'ros2dds':  # the bridge declares no rmw_zenoh tokens
            keys = []
        entities += [sub, pub] + [session.liveliness().declare_token(k) for k in keys]
        tokens += keys
        junk = None
        if args.junk:
            pose_key = data_key(args.domain, odom_topic, POSE, TS.hash_rihs01(POSE))
            junk = (session.declare_publisher(pose_key), AttachmentWriter())
            entities.append(junk[0])
        robots.append((r, pub, AttachmentWriter(), junk))
    print('ready', flush=True)

    period, start, ticks = 1.0 / args.rate, time.monotonic(), 0
    graph = None
    while not stopping:
        elapsed = time.monotonic() - start
        if graph is None and args.graph_after is not None and elapsed >= args.graph_after:
            replies = session.liveliness().get(f'@ros2_lv/{args.domain}/**', timeout=2)
            graph = sorted(str(r.ok.key_expr) for r in replies if r.ok is not None)
        if args.duration is not None and elapsed >= args.duration:
            break
        due = int(elapsed * args.rate)
        stamp = time.time_ns()
        for r, pub, att, junk in robots:
            tw = r.step(due - ticks, period)
            if args.silent_after is None or elapsed < args.silent_after:
                cdr = bytes(TS.serialize_cdr(r.odometry(stamp, tw), ODOM))
                if KEYS == 'ros2dds':
                    pub.put(cdr)  # the bridge forwards DDS's bytes, nothing else
                else:
                    pub.put(cdr, attachment=att.next())
                r.odom_published += 1
                if junk is not None and due // 10 != ticks // 10:
                    pub.put(cdr[:len(cdr) // 2], attachment=att.next())  # truncated
                    junk[0].put(bytes(TS.serialize_cdr(r.pose_stamped(stamp), POSE)),
                                attachment=junk[1].next())
                    r.junk_published += 2
            elif r.silent_since is None:
                r.silent_since = time.monotonic_ns()
        ticks = due
        time.sleep(max(0.0, start + (ticks + 1) * period - time.monotonic()))

    for e in entities:
        e.undeclare()
    session.close()
    if args.report:
        with lock, open(args.report, 'w', encoding='utf-8') as f:
            json.dump({'zid': zid, 'domain': args.domain, 'tokens': tokens, 'graph': graph,
                       'robots': {r.ns: r.report() for r, _, _, _ in robots}}, f, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
