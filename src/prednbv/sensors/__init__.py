"""Simulated range sensors: a pinhole depth camera and a rotating LiDAR, over Open3D ray casting."""

from prednbv.sensors.base import Frame, Noise, PoseError, Sensor
from prednbv.sensors.camera import DepthCamera
from prednbv.sensors.lidar import Lidar

SENSORS = {"camera": DepthCamera, "lidar": Lidar}


def make_sensor(name: str, **kwargs) -> Sensor:
    """Build a sensor by name (``camera`` or ``lidar``) with its keyword arguments."""
    from prednbv.errors import InvalidSensorConfig

    if name not in SENSORS:
        raise InvalidSensorConfig(f"unknown sensor {name!r}; choose one of {', '.join(SENSORS)}")
    return SENSORS[name](**kwargs)


__all__ = ["SENSORS", "DepthCamera", "Frame", "Lidar", "Noise", "PoseError", "Sensor", "make_sensor"]
