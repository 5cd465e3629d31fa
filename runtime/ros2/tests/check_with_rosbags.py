#!/usr/bin/env python3
"""Independent reference for the Rust crate, built on the `rosbags` package.

Usage: check_with_rosbags.py [ROS_NAME=RIHS01_HASH ...]

* Computes the RIHS01 hash of every type twice: with rosbags' bundled
  ROS2_JAZZY type store, and from the `.msg` definitions below registered in
  an empty store. Both must agree, and must equal every NAME=HASH argument
  (the Rust test passes its constants); any mismatch exits with status 1.
* Serializes fixed sample values (the same ones as `samples()` in
  tests/wire.rs) with rosbags' CDR serializer and prints `SER <name> <hex>`.
"""

import math
import sys

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

MSGS = {
    'builtin_interfaces/msg/Time': 'int32 sec\nuint32 nanosec\n',
    'std_msgs/msg/Header': 'builtin_interfaces/Time stamp\nstring frame_id\n',
    'geometry_msgs/msg/Vector3': 'float64 x\nfloat64 y\nfloat64 z\n',
    'geometry_msgs/msg/Point': 'float64 x\nfloat64 y\nfloat64 z\n',
    'geometry_msgs/msg/Quaternion': 'float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n',
    'geometry_msgs/msg/Pose': 'Point position\nQuaternion orientation\n',
    'geometry_msgs/msg/Twist': 'Vector3 linear\nVector3 angular\n',
    'geometry_msgs/msg/TwistStamped': 'std_msgs/Header header\nTwist twist\n',
    'geometry_msgs/msg/PoseStamped': 'std_msgs/Header header\nPose pose\n',
    'geometry_msgs/msg/PoseWithCovariance': 'Pose pose\nfloat64[36] covariance\n',
    'geometry_msgs/msg/TwistWithCovariance': 'Twist twist\nfloat64[36] covariance\n',
    'nav_msgs/msg/Odometry': (
        'std_msgs/Header header\nstring child_frame_id\n'
        'geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n'
    ),
}


def samples(ts):
    """The sample values; keep in sync with `samples()` in tests/wire.rs."""
    t = ts.types
    time = t['builtin_interfaces/msg/Time']
    header = t['std_msgs/msg/Header']
    vec3 = t['geometry_msgs/msg/Vector3']
    point = t['geometry_msgs/msg/Point']
    quat = t['geometry_msgs/msg/Quaternion']
    pose = t['geometry_msgs/msg/Pose']
    twist = t['geometry_msgs/msg/Twist']
    pwc = t['geometry_msgs/msg/PoseWithCovariance']
    twc = t['geometry_msgs/msg/TwistWithCovariance']

    a_pose = pose(position=point(x=1.0, y=2.0, z=3.0), orientation=quat(x=0.0, y=0.0, z=0.0, w=1.0))
    a_twist = twist(linear=vec3(x=0.5, y=0.0, z=0.0), angular=vec3(x=0.0, y=0.0, z=-0.25))
    a_pwc = pwc(pose=a_pose, covariance=np.array([i * 0.5 - 3.0 for i in range(36)], dtype=np.float64))
    a_twc = twc(twist=a_twist, covariance=np.array([float(i * i) for i in range(36)], dtype=np.float64))
    return {
        'builtin_interfaces/msg/Time': time(sec=-5, nanosec=3_000_000_000),
        'std_msgs/msg/Header': header(stamp=time(sec=1_700_000_000, nanosec=123_456_789), frame_id='caméra_1'),
        'geometry_msgs/msg/Vector3': vec3(x=1.5, y=-2.25, z=1e-9),
        'geometry_msgs/msg/Point': point(x=0.1, y=0.2, z=0.3),
        'geometry_msgs/msg/Quaternion': quat(x=0.0, y=0.0, z=math.sqrt(0.5), w=math.sqrt(0.5)),
        'geometry_msgs/msg/Pose': a_pose,
        'geometry_msgs/msg/Twist': a_twist,
        'geometry_msgs/msg/TwistStamped': t['geometry_msgs/msg/TwistStamped'](
            header=header(stamp=time(sec=10, nanosec=20), frame_id='odom'), twist=a_twist),
        'geometry_msgs/msg/PoseStamped': t['geometry_msgs/msg/PoseStamped'](
            header=header(stamp=time(sec=-1, nanosec=999_999_999), frame_id=''), pose=a_pose),
        'geometry_msgs/msg/PoseWithCovariance': a_pwc,
        'geometry_msgs/msg/TwistWithCovariance': a_twc,
        'nav_msgs/msg/Odometry': t['nav_msgs/msg/Odometry'](
            header=header(stamp=time(sec=42, nanosec=7), frame_id='odom'),
            child_frame_id='base_footprint', pose=a_pwc, twist=a_twc),
    }


def main():
    jazzy = get_typestore(Stores.ROS2_JAZZY)
    from_text = get_typestore(Stores.EMPTY)
    for name, text in MSGS.items():
        from_text.register(get_types_from_msg(text, name))

    expected = dict(arg.split('=', 1) for arg in sys.argv[1:])
    failures = []
    for name in MSGS:
        h_store, h_text = jazzy.hash_rihs01(name), from_text.hash_rihs01(name)
        print(f'HASH {name} {h_store}')
        if h_store != h_text:
            failures.append(f'{name}: ROS2_JAZZY store {h_store} != from .msg text {h_text}')
        if name in expected and expected[name] != h_store:
            failures.append(f'{name}: Rust constant {expected[name]} != rosbags {h_store}')
    for name in expected.keys() - MSGS.keys():
        failures.append(f'{name}: unknown type')

    for name, value in samples(jazzy).items():
        print(f'SER {name} {bytes(jazzy.serialize_cdr(value, name)).hex()}')

    for failure in failures:
        print(f'MISMATCH {failure}', file=sys.stderr)
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
