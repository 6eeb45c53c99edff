"""A rotating multi-channel LiDAR (Velodyne VLP-16 pattern by default).

Its frame is the ROS sensor convention: x forward, y left, z up. Channels are elevation angles; one sweep turns
through 360 degrees of azimuth in ``azimuth_step_deg`` steps.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from prednbv.errors import InvalidSensorConfig
from prednbv.sensors.base import Noise, Sensor

# A pose built by geometry.look_at is an optical frame (z forward, y down). A LiDAR mounted on it is rotated so
# its x axis is the optical z and its z axis is the optical -y: T_optical_lidar.
R_OPTICAL_LIDAR = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


class Lidar(Sensor):
    """A rotating LiDAR.

    channels : number of lasers, spread evenly over ``[-vertical_fov_deg/2, +vertical_fov_deg/2]`` (VLP-16: 16, 30).
    azimuth_step_deg : horizontal angle between firings (VLP-16 at 10 Hz: 0.2).
    min_range, max_range : range limits in metres (VLP-16: 0.5 to 100).
    optical_mount : if True (default), poses are optical frames as made by ``geometry.look_at`` and the LiDAR's
        forward axis is the optical z axis; if False, poses are the LiDAR's own frame.
    """

    def __init__(self, channels: int = 16, vertical_fov_deg: float = 30.0, azimuth_step_deg: float = 0.2,
                 min_range: float = 0.5, max_range: float = 100.0, noise: Noise | None = None,
                 optical_mount: bool = True):
        super().__init__(min_range, max_range, noise)
        if int(channels) != channels or channels < 1:
            raise InvalidSensorConfig(f"need at least 1 channel, got {channels}")
        if not 0 <= vertical_fov_deg < 180:
            raise InvalidSensorConfig(f"need 0 <= vertical_fov_deg < 180, got {vertical_fov_deg}")
        if not 0 < azimuth_step_deg <= 360:
            raise InvalidSensorConfig(f"need 0 < azimuth_step_deg <= 360, got {azimuth_step_deg}")
        from prednbv.limits import MAX_PIXELS

        if channels * 360 / azimuth_step_deg > MAX_PIXELS:
            raise InvalidSensorConfig(f"{channels} channels x {360 / azimuth_step_deg:g} azimuth steps are more than "
                                      f"{MAX_PIXELS:_} rays per capture; use fewer channels or a coarser step")
        self.channels, self.vertical_fov_deg = int(channels), float(vertical_fov_deg)
        self.azimuth_step_deg, self.optical_mount = float(azimuth_step_deg), optical_mount

    @property
    def image_shape(self) -> tuple[int, int]:
        return (self.channels, int(round(360.0 / self.azimuth_step_deg)))

    @cached_property
    def elevations_deg(self) -> np.ndarray:
        """(channels,) laser elevation angles, top row first."""
        half = self.vertical_fov_deg / 2
        return np.linspace(half, -half, self.channels) if self.channels > 1 else np.zeros(1)

    @cached_property
    def directions(self) -> np.ndarray:
        azimuth = np.radians(np.arange(self.image_shape[1]) * self.azimuth_step_deg)
        elevation = np.radians(self.elevations_deg)
        el, az = np.meshgrid(elevation, azimuth, indexing="ij")
        d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)
        if self.optical_mount:
            d = d @ R_OPTICAL_LIDAR.T
        return d.astype(np.float32)
