"""ROS 2 without a ROS install: rosbag2 recordings in and out (:mod:`.bag`), messages to and from numpy
(:mod:`.messages`). Needs the ``rosbags`` package (``pip install 'prednbv[ros]'``)."""
