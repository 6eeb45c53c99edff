"""The sensor extension point: ``Sensor.capture(scene, T_world_sensor) -> Frame``."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from prednbv.errors import InvalidSensorConfig
from prednbv.geometry import validate_pose
from prednbv.scene.scene import NO_HIT, TARGET, Scene


class Frame:
    """One capture.

    points : (N, 3) float64, world frame — every ray that hit a surface within range.
    labels : (N,) int32 — which mesh each point lies on (0 target, k obstacle k).
    origin : (3,) float64 — the sensor position, world frame.
    image : (H, W) float32 range or z-depth image, NaN where nothing was hit.
    label_image : (H, W) int32 segmentation image, -1 where nothing was hit.
    misses : (M, 3) float64, world frame — for rays that hit nothing in range, the point at max range (free space
        up to there; what an occupancy map needs); with a sensor that drops rays, not those beside a ray that
        returned (:func:`beside_a_return`: dropouts, not free space).

    The images and ``misses`` are computed on first use from the per-ray results the frame keeps.
    """

    def __init__(self, points, labels, origin, ray_t, ray_labels, valid, image_shape, miss_directions=None):
        self.points, self.labels, self.origin = points, labels, origin
        self._ray_t, self._ray_labels, self._valid, self._shape = ray_t, ray_labels, valid, image_shape
        self._miss_directions = miss_directions

    @cached_property
    def image(self) -> np.ndarray:
        return np.where(self._valid, self._ray_t, np.float32(np.nan)).reshape(self._shape)

    @cached_property
    def label_image(self) -> np.ndarray:
        return np.where(self._valid, self._ray_labels, NO_HIT).reshape(self._shape)

    @cached_property
    def misses(self) -> np.ndarray:
        if self._miss_directions is None:
            return np.zeros((0, 3))
        return self.origin + self._miss_directions()

    @property
    def target_points(self) -> np.ndarray:
        """(T, 3) the points that lie on the target."""
        return self.points[self.labels == TARGET]

    def moved(self, T_new_old: np.ndarray) -> Frame:
        """This capture with its points, origin and misses moved by the rigid (4, 4) ``T_new_old`` (a capture
        registered at a pose other than the one it was taken from); the images are the same."""
        R, t = T_new_old[:3, :3], T_new_old[:3, 3]

        def miss_directions():
            return (self.misses - self.origin) @ R.T

        return Frame(self.points @ R.T + t, self.labels, self.origin @ R.T + t, self._ray_t, self._ray_labels,
                     self._valid, self._shape, miss_directions)


@dataclass(frozen=True)
class Noise:
    """Range noise and dropout applied to each ray.

    range_std : standard deviation of Gaussian noise on each measured range, metres.
    dropout : probability that a ray returns nothing.
    range_fraction : standard deviation of Gaussian noise on each measured range as a fraction of it (0.01: 1 %).
    """

    range_std: float = 0.0
    dropout: float = 0.0
    range_fraction: float = 0.0

    def __post_init__(self):
        if not (np.isfinite(self.range_std) and self.range_std >= 0):
            raise InvalidSensorConfig(f"need range_std >= 0 metres, got {self.range_std}")
        if not 0.0 <= self.dropout < 1.0:
            raise InvalidSensorConfig(f"need 0 <= dropout < 1, got {self.dropout}")
        if not (np.isfinite(self.range_fraction) and 0 <= self.range_fraction < 1):
            raise InvalidSensorConfig(f"need 0 <= range_fraction < 1 (a fraction of the range), got "
                                      f"{self.range_fraction}")

    @property
    def active(self) -> bool:
        return self.range_std > 0 or self.dropout > 0 or self.range_fraction > 0


@dataclass(frozen=True)
class PoseError:
    """Error of the pose a capture is taken from, drawn per capture: the robot believes it is at the commanded
    pose, the sensor is at the commanded pose moved by the error.

    position_std : standard deviation of the position error along each axis, metres.
    angle_std_deg : standard deviation of the rotation error's angle, degrees, about an axis drawn uniformly.
    """

    position_std: float = 0.0
    angle_std_deg: float = 0.0

    def __post_init__(self):
        if not (np.isfinite(self.position_std) and self.position_std >= 0):
            raise InvalidSensorConfig(f"need a pose error position_std >= 0 metres, got {self.position_std}")
        if not (np.isfinite(self.angle_std_deg) and 0 <= self.angle_std_deg <= 180):
            raise InvalidSensorConfig(f"need a pose error angle_std_deg in [0, 180] degrees, got {self.angle_std_deg}")

    @property
    def active(self) -> bool:
        return self.position_std > 0 or self.angle_std_deg > 0

    def draw(self, rng: np.random.Generator) -> np.ndarray:
        """(4, 4) T_frame_actual: one error, in the sensor's frame (seven numbers from ``rng`` every time)."""
        from scipy.spatial.transform import Rotation

        offset, axis, angle = rng.normal(0.0, 1.0, 3), rng.normal(0.0, 1.0, 3), rng.normal(0.0, 1.0)
        axis = axis / max(float(np.linalg.norm(axis)), 1e-12)
        T = np.eye(4)
        T[:3, :3] = Rotation.from_rotvec(axis * angle * np.radians(self.angle_std_deg)).as_matrix()
        T[:3, 3] = offset * self.position_std
        return T


class Sensor(ABC):
    """A range sensor with a fixed ray pattern in its own frame.

    Subclasses implement :attr:`image_shape` and :attr:`directions` ((H*W, 3) float32 sensor-frame ray directions,
    usually a ``cached_property``); the length of a direction says what ``t`` means. Ranges are checked against
    ``min_range``/``max_range`` in units of each ray's direction vector, so a camera whose directions have unit z
    measures z-depth and a LiDAR with unit directions measures range.

    The field-of-view model every planner scores views with is :meth:`in_view`, on points in the frame of
    :meth:`ray_frames` (the frame the directions are given in; for a camera, the pose itself).
    """

    min_range: float
    max_range: float
    noise: Noise
    sparse_rays: bool = False
    """Whether its rays lie far apart in some direction (a LiDAR's channels, degrees apart), so that a capture
    leaves unknown gaps between them inside the volume it swept: the gaps' faces are frontier wherever it looked."""

    def __init__(self, min_range: float, max_range: float, noise: Noise | None = None):
        if not (np.isfinite(min_range) and np.isfinite(max_range) and 0 < min_range < max_range):
            raise InvalidSensorConfig(f"need 0 < min_range < max_range, got {min_range}, {max_range}")
        self.min_range, self.max_range = float(min_range), float(max_range)
        self.noise = noise or Noise()

    @property
    @abstractmethod
    def image_shape(self) -> tuple[int, int]:
        """(H, W) of the ray pattern."""

    @property
    @abstractmethod
    def directions(self) -> np.ndarray:
        """(H*W, 3) float32 ray directions, sensor frame, row-major over the image."""

    def ray_frames(self, T_world_pose: np.ndarray) -> np.ndarray:
        """(..., 4, 4) the frames the rays are cast in for (..., 4, 4) poses (as ``geometry.look_at`` makes them):
        the poses themselves unless the sensor is mounted otherwise (a LiDAR held level)."""
        return T_world_pose

    @property
    def vertical_reach(self) -> tuple[float, float] | None:
        """(up, down) radians the sensor sees above and below the horizon toward its heading when held level (a
        UAV's LiDAR); None for a sensor aimed at what it looks at (a camera)."""
        return None

    @abstractmethod
    def in_view(self, points_sensor: np.ndarray, tolerance: float | None = None) -> np.ndarray:
        """(...) bool: which (..., 3) points, in the frame of :meth:`ray_frames`, the sensor measures (inside its
        field of view and range). tolerance : metres a ray may pass from a point and still measure it, for a sensor
        whose rays are sparse in some direction (a LiDAR's channels); None: the sensor's own default."""

    @property
    @abstractmethod
    def acquisition_time(self) -> float:
        """Seconds the real sensor takes for one capture (a LiDAR's sweep, a camera's frame): the time the robot
        holds a view, not the simulation's."""

    @property
    @abstractmethod
    def ray_spacing(self) -> float:
        """Radians between neighbouring rays at the centre of the pattern (along its dense direction)."""

    @property
    def widest_ray_gap(self) -> float:
        """Radians between neighbouring rays along the pattern's sparse direction (a LiDAR's channels; a camera's
        pixels are as far apart both ways): beyond ``voxel / widest_ray_gap`` metres a capture can miss a voxel."""
        return self.ray_spacing

    def rays(self, T_world_sensor: np.ndarray) -> np.ndarray:
        """(R, 6) float32 world-frame rays [origin, direction] for a sensor at ``T_world_sensor``.

        One matrix product ``[1, d] @ M`` with M (4, 6) = [[origin, 0], [0, R^T]], so the rays come out contiguous.
        """
        return self._homogeneous_directions @ _ray_matrix(self.ray_frames(T_world_sensor))

    @cached_property
    def _ray_buffer(self) -> np.ndarray:
        """(R, 6) float32 reused by every capture: fresh pages for 7 MB of rays cost as much as a third of a cast."""
        return np.empty((len(self.directions), 6), dtype=np.float32)

    @cached_property
    def _homogeneous_directions(self) -> np.ndarray:
        """(R, 4) float32 rows [1, dx, dy, dz]."""
        d = self.directions
        return np.column_stack([np.ones(len(d), dtype=np.float32), d])

    def capture(self, scene: Scene, T_world_sensor: np.ndarray, rng: np.random.Generator | None = None,
                error: np.ndarray | None = None) -> Frame:
        """Cast the sensor's rays from ``T_world_sensor`` (4, 4) into ``scene``.

        rng : needed only when the sensor has noise; without one, noise is drawn from a fixed seed.
        error : (4, 4) T_frame_actual, a pose error (:class:`PoseError`): the rays leave from
            ``ray_frames(T_world_sensor) @ error`` (a level LiDAR is tilted by it too).
        Raises InvalidPose unless ``T_world_sensor`` is a finite rigid transform.
        """
        from prednbv.limits import check_type

        check_type("scene", scene, Scene, "build one with prednbv.scene.build.make_scene")
        T_world_sensor = self.ray_frames(validate_pose(T_world_sensor, "T_world_sensor"))
        if error is not None:
            T_world_sensor = T_world_sensor @ validate_pose(error, "error")
        rays = np.matmul(self._homogeneous_directions, _ray_matrix(T_world_sensor), out=self._ray_buffer)
        t_hit, labels = scene.cast(rays)
        if self.noise.active:
            t_hit = self._add_noise(t_hit, rng or np.random.default_rng(0))
        valid = (t_hit >= self.min_range) & (t_hit <= self.max_range)
        hit = np.flatnonzero(valid)
        origin = T_world_sensor[:3, 3].astype(np.float64)
        points = origin + (t_hit[hit, None] * self.directions[hit]) @ T_world_sensor[:3, :3].T

        def miss_directions():  # world-frame offsets to max range, computed only if asked for
            missed = ~valid & ~(t_hit < self.min_range)
            if self.noise.dropout > 0:  # a ray missing among returns is a dropout, not free space
                missed &= ~beside_a_return(valid.reshape(self.image_shape)).ravel()
            return self.max_range * (self.directions[missed].astype(np.float64) @ T_world_sensor[:3, :3].T)

        return Frame(points, labels[hit], origin, t_hit, labels, valid, self.image_shape, miss_directions)

    def _add_noise(self, t_hit: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        lengths = np.linalg.norm(self.directions, axis=1)
        t = t_hit + rng.normal(0.0, self.noise.range_std, size=t_hit.shape).astype(np.float32) / lengths
        dropped = rng.random(t_hit.shape) < self.noise.dropout
        if self.noise.range_fraction > 0:  # drawn after the others, so a sensor without it draws as before
            relative = rng.normal(0.0, self.noise.range_fraction, size=t_hit.shape).astype(np.float32)
            t = t + np.where(np.isfinite(t_hit), t_hit, np.float32(0)) * relative
        return np.where(dropped, np.inf, t).astype(np.float32)


def beside_a_return(returned: np.ndarray) -> np.ndarray:
    """(H, W) bool: the rays of an (H, W) bool ray pattern of which a neighbour (of the 8 around it) returned.

    A sensor that drops rays cannot tell a dropout from a ray that had nothing in range, but the surface its
    neighbours hit lay in front of it too: a ray that returned nothing beside one that returned is no evidence of
    free space (integrated as a miss, it would carve free space through the surface its neighbours saw)."""
    padded = np.pad(returned, 1, constant_values=False)
    height, width = returned.shape
    near = np.zeros_like(returned)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            if (dy, dx) != (1, 1):
                near |= padded[dy:dy + height, dx:dx + width]
    return near


def _ray_matrix(T_world_sensor: np.ndarray) -> np.ndarray:
    """(4, 6) float32 M with [1, d] @ M = [origin, R d]: M = [[origin, 0], [0, R^T]]."""
    M = np.zeros((4, 6), dtype=np.float32)
    M[0, :3] = T_world_sensor[:3, 3]
    M[1:, 3:] = T_world_sensor[:3, :3].T
    return M
