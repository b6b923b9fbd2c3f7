"""A real rospy subscriber for the ROS 1 sink's tests, run under Debian's /usr/bin/python3: prints each
JointState it receives as a JSON line (stamp, names, positions, velocity, effort, receive time), and
"ready" once it is registered with the master. usage: ros1_listener.py TOPIC"""

import json
import sys
import time

import rospy
from sensor_msgs.msg import JointState


def on_message(msg):
    row = {
        "recv": time.time(),
        "stamp": msg.header.stamp.to_sec(),
        "seq": msg.header.seq,
        "name": list(msg.name),
        "position": list(msg.position),
        "velocity": list(msg.velocity),
        "effort": list(msg.effort),
    }
    print(json.dumps(row), flush=True)


rospy.init_node("telefmg_test_listener", anonymous=True, disable_signals=True, disable_rosout=True)
rospy.Subscriber(sys.argv[1], JointState, on_message, queue_size=1000, tcp_nodelay=True)
print("ready", flush=True)
while not rospy.is_shutdown():
    time.sleep(0.1)
