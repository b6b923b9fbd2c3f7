"""The ROS 1 side of `--sink ros1://`: run by Debian's /usr/bin/python3, where rospy lives (Debian's
python3-rospy installs into the system Python only, and its C extensions and genpy messages are built
for it), fed hand commands on stdin by teleop's Ros1Sink. Imports nothing of TeleFMG.

stdin records: float64 stamp (s, wall clock), uint8 kind (0: joint command, 1: named grasp "home" on
lib_cmd), then for kind 0 the positions as float64 (rad). stdout: one line, "ready" once the publishers
are registered, or "error: ..." and exit 2.
usage: ros1_bridge.py MASTER_URI TOPIC LIB_CMD_TOPIC NAME,NAME,...
"""

import os
import socket
import struct
import sys

HEAD = struct.Struct("<dB")
JOINT_STATE = "sensor_msgs/JointState"


def fail(text):
    print(f"error: {text}", flush=True)
    sys.exit(2)


def check_master(uri, topic):
    import rosgraph

    socket.setdefaulttimeout(3.0)
    master = rosgraph.Master("/telefmg_teleop_probe", master_uri=uri)
    try:
        master.getPid()
    except (OSError, rosgraph.MasterException) as e:
        fail(
            f"no ROS master answers at {uri} ({e}): start one (rosmaster --core -p PORT) or point ROS_MASTER_URI at it"
        )
    for name, kind in master.getTopicTypes():
        if name == topic and kind != JOINT_STATE:
            fail(f"{topic} already carries {kind} on the master, not {JOINT_STATE}: pick the driver's joint_cmd topic")
    socket.setdefaulttimeout(None)


def main(argv):
    uri, topic, lib_topic, names = argv[1], argv[2], argv[3], argv[4].split(",")
    try:
        import rospy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import String
    except ImportError as e:
        fail(f"{e}: install ROS 1 from Debian with `make ros` (apt-get install python3-rospy python3-sensor-msgs)")
    check_master(uri, topic)
    os.environ["ROS_MASTER_URI"] = uri
    rospy.init_node("telefmg_teleop", anonymous=True, disable_signals=True, disable_rosout=True)
    # frames come in bursts (the reader hands on batches): a queue of one would drop all but the last
    joints = rospy.Publisher(topic, JointState, queue_size=64, tcp_nodelay=True)
    lib = rospy.Publisher(lib_topic, String, queue_size=1, latch=True)
    print("ready", flush=True)
    inp, body = sys.stdin.buffer, struct.Struct(f"<{len(names)}d")
    msg = JointState(name=names, velocity=[], effort=[])
    while True:
        head = inp.read(HEAD.size)
        if len(head) < HEAD.size:
            break  # teleop closed the pipe: done
        stamp, kind = HEAD.unpack(head)
        if kind == 1:
            lib.publish(String(data="home"))
            continue
        msg.position = list(body.unpack(inp.read(body.size)))
        msg.header.stamp = rospy.Time.from_sec(stamp)
        joints.publish(msg)
    rospy.sleep(0.2)  # let the last messages leave before the node goes
    rospy.signal_shutdown("teleop ended")


if __name__ == "__main__":
    main(sys.argv)
