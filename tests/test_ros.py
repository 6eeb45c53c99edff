"""rosbag2 in and out: an episode's bag read back by rosbags and, independently, by the mcap reader with its ROS 2
decoder; a replay of it gives the episode's views; bad bags are one-line errors."""

import json

import numpy as np
import pytest

from prednbv.errors import InputFileError
from prednbv.planning import make_planner
from prednbv.planning.episode import EpisodeConfig, run_episode
from prednbv.ros import bag as rosbag
from prednbv.ros import messages as m
from prednbv.ros.replay import replay, settings_from_meta
from prednbv.scene.build import make_scene
from prednbv.sensors import DepthCamera

CAMERA = DepthCamera(48, 36)
CONFIG = EpisodeConfig(max_steps=3, seed=1, surface_samples=1000, map_resolution=0.5, max_free_range=6.0,
                       plan_time=0.2)


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    scene = make_scene(object_class="rocket", size=10.0, seed=0, family="classic")
    path = tmp_path_factory.mktemp("bags") / "episode"
    bag = rosbag.EpisodeBag(path)
    record = run_episode(scene, make_planner("frontier"), CAMERA, CONFIG, observers=(bag,))
    bag.close()
    return record, path


def test_a_replayed_bag_gives_the_episodes_views(episode):
    record, path = episode
    meta = rosbag.session_meta(path)
    assert meta["planner"] == "frontier" and meta["seed"] == 1 and meta["sensor"]["width"] == 48
    sensor = rosbag.sensor_from_json(meta["sensor"])
    answers = list(replay(path, make_planner("frontier"), sensor, settings_from_meta(meta), meta["seed"]))
    assert len(answers) == len(record.steps)
    for answer, following in zip(answers, record.steps[1:], strict=False):
        np.testing.assert_array_equal(answer.view.pose, following.pose)
    assert json.loads(json.dumps(answers[0].to_json()))["next_view"] == record.steps[1].pose.tolist()


def test_the_bag_reads_back_with_the_mcap_library_and_its_ros2_decoder(episode):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    record, path = episode
    (mcap_file,) = path.glob("*.mcap")
    seen = {}
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            seen.setdefault(channel.topic, []).append((message.log_time, decoded))
    assert {rosbag.CAPTURE, rosbag.POSE, rosbag.PATH, rosbag.VIEWS, "/tf", "/tf_static"} <= set(seen)
    assert len(seen[rosbag.CAPTURE]) == len(record.steps)
    _, pose = seen[rosbag.POSE][1]
    assert pose.header.frame_id == "world"
    np.testing.assert_allclose([pose.pose.position.x, pose.pose.position.y, pose.pose.position.z],
                               record.steps[1].pose[:3, 3])
    _, cloud = seen[rosbag.CAPTURE][0]
    assert [f.name for f in cloud.fields] == ["x", "y", "z", "label"] and cloud.fields[0].datatype == 8  # float64
    assert cloud.width >= record.steps[0].new_points > 0
    _, path_msg = seen[rosbag.PATH][-1]
    assert len(path_msg.poses) == len(record.steps[-1].waypoints)
    _, tf = seen["/tf"][0]
    assert tf.transforms[0].header.frame_id == "world" and tf.transforms[0].child_frame_id == "base_link"


def test_a_cloud_round_trips_with_extra_fields():
    points = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    message = m.point_cloud2(points, 5 * 10**9 + 7, intensity=np.array([0.5, 1.0], np.float32),
                             ring=np.array([3, 4], np.uint16))
    raw = m.typestore().serialize_cdr(message, "sensor_msgs/msg/PointCloud2")
    back = m.typestore().deserialize_cdr(raw, "sensor_msgs/msg/PointCloud2")
    assert back.point_step == 3 * 4 + 4 + 2 and m.nanoseconds(back.header) == 5 * 10**9 + 7
    np.testing.assert_array_equal(m.cloud_points(back), points)  # small integers are exact in float32
    assert m.cloud_fields(back)["ring"].tolist() == [3, 4]


def test_a_cloud_without_xyz_is_a_one_line_error():
    message = m.make("sensor_msgs/msg/PointCloud2", fields=[m.make("sensor_msgs/msg/PointField", name="i", offset=0,
                                                                   datatype=7, count=1)],
                     height=1, width=1, point_step=4, row_step=4, data=np.zeros(4, np.uint8))
    with pytest.raises(InputFileError, match="has no x, y, z field \\(its fields: i\\); need x, y and z"):
        m.cloud_points(message)


def test_missing_topics_and_bad_bags_are_one_line_errors(episode, tmp_path):
    _, path = episode
    with pytest.raises(InputFileError, match="topic /lidar/points is absent; need sensor_msgs/msg/PointCloud2 "
                                             "\\(its topics: .*/prednbv/capture \\(PointCloud2\\)"):
        next(read(path, cloud_topic="/lidar/points"))
    with pytest.raises(InputFileError, match="no such bag"):
        rosbag.topics(tmp_path / "nothing")
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "metadata.yaml").write_text("not: a bag\n")
    with pytest.raises(InputFileError, match="not a readable rosbag2"):
        rosbag.topics(tmp_path / "broken")


def read(path, **kwargs):
    return rosbag.read_captures(path, **kwargs)


def test_depth_images_with_camera_info_become_captures(tmp_path):
    from prednbv.geometry import look_at
    from prednbv.planning.session import Capture

    K = np.array([[20.0, 0, 8.0], [0, 20.0, 6.0], [0, 0, 1]])
    depth = np.full((12, 16), 3.0, np.float32)
    depth[0, :4] = np.nan
    T = look_at([0.0, -5.0, 1.0], [0.0, 0.0, 1.0])
    with rosbag.BagWriter(tmp_path / "depth") as bag:
        info = m.make("sensor_msgs/msg/CameraInfo", header=m.header(10, "camera_optical"), height=12, width=16,
                      k=K.ravel())
        image = m.make("sensor_msgs/msg/Image", header=m.header(10, "camera_optical"), height=12, width=16,
                       encoding="32FC1", is_bigendian=0, step=16 * 4, data=depth.view(np.uint8).ravel())
        bag.write("/camera/info", "sensor_msgs/msg/CameraInfo", info, 10)
        bag.write("/pose", "geometry_msgs/msg/PoseStamped", m.pose_stamped(T, 10), 10)
        bag.write("/camera/depth", "sensor_msgs/msg/Image", image, 10)
    (recorded,) = rosbag.read_captures(tmp_path / "depth", depth_topic="/camera/depth")
    expected = Capture.from_depth(depth, K, T)
    assert len(recorded.capture.points) == 12 * 16 - 4
    np.testing.assert_allclose(recorded.capture.points, expected.points, atol=1e-9)
    with pytest.raises(InputFileError, match="need sensor_msgs/msg/Image"):
        next(rosbag.read_captures(tmp_path / "depth", depth_topic="/pose"))
