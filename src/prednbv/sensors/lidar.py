"""A rotating multi-channel LiDAR (Velodyne VLP-16 pattern by default).

Its frame is the ROS sensor convention: x forward, y left, z up. Channels are elevation angles; one sweep turns
through 360 degrees of azimuth in ``azimuth_step_deg`` steps.

Mounting. By default (``optical_mount=True``) the LiDAR is fixed to the pose's optical frame (as made by
``geometry.look_at``): its x axis is the optical z axis, so a pose aimed down at an object pitches the LiDAR too.
On a UAV the LiDAR is held level (``level=True``): only the pose's position and heading count, its z axis is world
up, and ``tilt_deg`` pitches its forward axis down (a mount tilted to see below the UAV).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from prednbv.errors import InvalidSensorConfig
from prednbv.sensors.base import Noise, Sensor

# A pose built by geometry.look_at is an optical frame (z forward, y down). A LiDAR mounted on it is rotated so
# its x axis is the optical z and its z axis is the optical -y: T_optical_lidar.
R_OPTICAL_LIDAR = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
FIRING_CYCLE_S = 55.296e-6
"""Seconds between firings of all channels (the VLP-16's): one azimuth step, so a 0.2° sweep takes 0.0995 s
(10 Hz)."""


class Lidar(Sensor):
    """A rotating LiDAR.

    channels : number of lasers, spread evenly over ``[-vertical_fov_deg/2, +vertical_fov_deg/2]`` (VLP-16: 16, 30).
    azimuth_step_deg : horizontal angle between firings (VLP-16 at 10 Hz: 0.2).
    min_range, max_range : range limits in metres (VLP-16: 0.5 to 100).
    optical_mount : if True (default), poses are optical frames as made by ``geometry.look_at`` and the LiDAR's
        forward axis is the optical z axis; if False, poses are the LiDAR's own frame.
    level : if True, the LiDAR is held level at the pose's position, facing the pose's heading (module docstring).
    tilt_deg : the mount's pitch, forward axis down, in degrees (0: the channels' fan is symmetric about level).
    """

    sparse_rays = True

    def __init__(self, channels: int = 16, vertical_fov_deg: float = 30.0, azimuth_step_deg: float = 0.2,
                 min_range: float = 0.5, max_range: float = 100.0, noise: Noise | None = None,
                 optical_mount: bool = True, level: bool = False, tilt_deg: float = 0.0):
        super().__init__(min_range, max_range, noise)
        if int(channels) != channels or channels < 1:
            raise InvalidSensorConfig(f"need at least 1 channel, got {channels}")
        if not 0 <= vertical_fov_deg < 180:
            raise InvalidSensorConfig(f"need 0 <= vertical_fov_deg < 180, got {vertical_fov_deg}")
        if not 0 < azimuth_step_deg <= 360:
            raise InvalidSensorConfig(f"need 0 < azimuth_step_deg <= 360, got {azimuth_step_deg}")
        if not (np.isfinite(tilt_deg) and -90 <= tilt_deg <= 90):
            raise InvalidSensorConfig(f"need -90 <= tilt_deg <= 90 (forward axis down), got {tilt_deg}")
        from prednbv.limits import MAX_PIXELS

        if channels * 360 / azimuth_step_deg > MAX_PIXELS:
            raise InvalidSensorConfig(f"{channels} channels x {360 / azimuth_step_deg:g} azimuth steps are more than "
                                      f"{MAX_PIXELS:_} rays per capture; use fewer channels or a coarser step")
        self.channels, self.vertical_fov_deg = int(channels), float(vertical_fov_deg)
        self.azimuth_step_deg, self.optical_mount = float(azimuth_step_deg), optical_mount
        self.level, self.tilt_deg = bool(level), float(tilt_deg)

    @property
    def image_shape(self) -> tuple[int, int]:
        return (self.channels, int(round(360.0 / self.azimuth_step_deg)))

    @cached_property
    def elevations_deg(self) -> np.ndarray:
        """(channels,) laser elevation angles, top row first."""
        half = self.vertical_fov_deg / 2
        return np.linspace(half, -half, self.channels) if self.channels > 1 else np.zeros(1)

    @property
    def vertical_reach(self) -> tuple[float, float] | None:
        """Held level: the top channel's elevation and the bottom one's depression toward the heading, the tilt
        taken off (a VLP-16 level: 15° and 15°); None otherwise (the band turns with the pose's aim)."""
        if not self.level:
            return None
        return (float(np.radians(self.elevations_deg[0] - self.tilt_deg)),
                float(np.radians(self.tilt_deg - self.elevations_deg[-1])))

    @cached_property
    def rotation(self) -> np.ndarray:
        """(3, 3) R_frame_lidar: the LiDAR's own axes in the frame of :meth:`ray_frames` (the tilt, then the
        optical mount unless the LiDAR is level)."""
        a = np.radians(self.tilt_deg)
        tilt = np.array([[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]])
        return (R_OPTICAL_LIDAR if self.optical_mount and not self.level else np.eye(3)) @ tilt

    @cached_property
    def directions(self) -> np.ndarray:
        return (self.sample_directions(self.image_shape[1] * self.channels)).astype(np.float32)

    def sample_directions(self, count: int) -> np.ndarray:
        """(C·A, 3) float64 unit directions, frame of :meth:`ray_frames`: every channel at A = max(1, count // C)
        azimuths evenly over 360°, channel-major (A = 360° / azimuth step: the whole pattern)."""
        steps = max(1, int(count) // self.channels)
        azimuth = np.radians(np.arange(steps) * (360.0 / steps if steps != self.image_shape[1] else
                                                 self.azimuth_step_deg))
        el, az = np.meshgrid(np.radians(self.elevations_deg), azimuth, indexing="ij")
        d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)
        return d @ self.rotation.T

    def ray_frames(self, T_world_pose: np.ndarray) -> np.ndarray:
        """The poses (optical frames when ``optical_mount``), or with ``level`` the level frames at their positions
        facing their headings (:func:`level_frames`)."""
        return level_frames(T_world_pose, self.optical_mount) if self.level else T_world_pose

    def in_view(self, points_sensor: np.ndarray, tolerance: float | None = None) -> np.ndarray:
        """(...) bool: within range, and a laser passes within ``tolerance`` metres of the point (elevation gap to
        the nearest channel × range; azimuths are taken as dense: a 360° sweep sees behind it too). None: within
        the channels' band, the fan grown by half a channel gap."""
        p = points_sensor @ self.rotation
        distance = np.linalg.norm(p, axis=-1)
        elevation = np.arcsin(np.clip(p[..., 2] / np.maximum(distance, 1e-12), -1, 1))
        gap = channel_gap(elevation, np.sort(np.radians(self.elevations_deg)))
        near = gap <= self._half_gap if tolerance is None else gap * distance <= tolerance
        return (distance >= self.min_range) & (distance <= self.max_range) & near

    @property
    def _half_gap(self) -> float:
        """Radians: half the gap between neighbouring channels (half the azimuth step for one channel)."""
        if self.channels == 1:
            return float(np.radians(self.azimuth_step_deg) / 2)
        return float(np.radians(self.vertical_fov_deg) / (self.channels - 1) / 2)

    @property
    def acquisition_time(self) -> float:
        """One 360° sweep: a firing (:data:`FIRING_CYCLE_S`) per azimuth step."""
        return self.image_shape[1] * FIRING_CYCLE_S

    def band(self, T_world_pose: np.ndarray, radius: float, segments: int = 72):
        """The band its channels sweep from the (4, 4) pose, as a ``trimesh.Trimesh`` strip: ``segments``
        vertices ``radius`` metres along the top channel's rays over 360°, then as many along the bottom
        channel's, world frame (a level VLP-16: the strip's edges ``radius`` · sin 15° above and below it)."""
        import trimesh

        azimuth = np.radians(np.arange(segments) * 360.0 / segments)
        el, az = np.meshgrid(np.radians(self.elevations_deg[[0, -1]]), azimuth, indexing="ij")
        d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)
        T = self.ray_frames(np.asarray(T_world_pose, np.float64))
        vertices = radius * (d @ self.rotation.T) @ T[:3, :3].T + T[:3, 3]
        k = np.arange(segments)
        after = (k + 1) % segments
        faces = np.concatenate([np.stack([k, after, segments + after], 1), np.stack([k, segments + after,
                                                                                       segments + k], 1)])
        return trimesh.Trimesh(vertices, faces, process=False)

    @property
    def ray_spacing(self) -> float:
        """The azimuth step (the channels' gaps are :meth:`in_view`'s)."""
        return float(np.radians(self.azimuth_step_deg))

    @property
    def widest_ray_gap(self) -> float:
        """The gap between neighbouring channels, or the azimuth step if wider."""
        return max(2 * self._half_gap, self.ray_spacing)

    def pixels(self, points_sensor: np.ndarray) -> np.ndarray:
        """(N, 2) int64 [column, row] of (N, 3) points in the range image: the azimuth step and the nearest
        channel."""
        p = points_sensor @ self.rotation
        azimuth = np.degrees(np.arctan2(p[:, 1], p[:, 0])) % 360.0
        column = np.floor(azimuth / self.azimuth_step_deg).astype(np.int64) % self.image_shape[1]
        elevation = np.degrees(np.arctan2(p[:, 2], np.linalg.norm(p[:, :2], axis=1)))
        row = np.argmin(np.abs(elevation[:, None] - self.elevations_deg[None]), axis=1)
        return np.stack([column, row], axis=1)


def channel_gap(elevation: np.ndarray, channels: np.ndarray) -> np.ndarray:
    """(...) radians from each elevation to the nearest of the sorted (C,) channel elevations."""
    at = np.searchsorted(channels, elevation)
    lower = channels[np.clip(at - 1, 0, len(channels) - 1)]
    upper = channels[np.clip(at, 0, len(channels) - 1)]
    return np.minimum(np.abs(elevation - lower), np.abs(elevation - upper))


def level_frames(T_world_pose: np.ndarray, optical: bool = True) -> np.ndarray:
    """(..., 4, 4) level LiDAR frames (x the heading, z world up) at the positions of (..., 4, 4) poses; the
    heading is the forward axis (optical z, or x when not ``optical``) made horizontal, or for a pose looking
    straight down or up, its image's up axis (optical -y) made horizontal."""
    T = np.asarray(T_world_pose, dtype=np.float64)
    forward = T[..., :3, 2] if optical else T[..., :3, 0]
    fallback = -T[..., :3, 1] if optical else T[..., :3, 2]
    heading = forward * [1.0, 1.0, 0.0]
    flat = np.linalg.norm(heading, axis=-1, keepdims=True) < 1e-6
    heading = np.where(flat, fallback * [1.0, 1.0, 0.0], heading)
    heading = np.where(np.linalg.norm(heading, axis=-1, keepdims=True) < 1e-6, [1.0, 0.0, 0.0], heading)
    x = heading / np.linalg.norm(heading, axis=-1, keepdims=True)
    z = np.broadcast_to([0.0, 0.0, 1.0], x.shape)
    out = np.zeros(T.shape)
    out[..., :3, 0], out[..., :3, 1], out[..., :3, 2] = x, np.cross(z, x), z
    out[..., :3, 3], out[..., 3, 3] = T[..., :3, 3], 1.0
    return out
