"""A ROS 2 subscriber for `make bench`, in its own process: a Cyclone DDS reader with ROS 2's JointState
type and the driver's QoS, woken by the middleware (a WaitSet, as rclcpp's executor is); each sample's
stamp and the time it reached this callback, as JSON lines on stdout until stdin closes.
usage: ros2_listener.py TOPIC"""

import json
import sys
import threading
import time

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from teleop.sinks.ros2_sink import ros2_qos
from teleop.sinks.ros2_types import JointState

dp = DomainParticipant(0)
qos = ros2_qos()
reader = DataReader(dp, Topic(dp, f"rt/{sys.argv[1]}", JointState, qos=qos), qos=qos)
cond = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
waitset = WaitSet(dp)
waitset.attach(cond)
done = threading.Event()
threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
print("ready", flush=True)
rows = []
while not done.is_set():
    waitset.wait(duration(milliseconds=100))
    now = time.time()
    for s in reader.take(N=64):
        if hasattr(s, "header"):
            rows.append((s.header.stamp.sec + s.header.stamp.nanosec * 1e-9, now))
for stamp, recv in rows:
    print(json.dumps({"stamp": stamp, "recv": recv}))
