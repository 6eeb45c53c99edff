"""Sensor capture against Open3D's raw ``cast_rays`` on the same rays, interleaved in one process.

ratio = raw time / capture time (1.0 = no overhead; the target is >= 0.8).
Run: .venv/bin/python benchmarks/bench_sensors.py
"""

import platform
import time

import numpy as np
import open3d as o3d
import trimesh

from prednbv.geometry import look_at
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera, Lidar

REPEATS = 30


def build_scene() -> Scene:
    try:
        from prednbv.objects import generate

        target = generate("airplane", seed=0)
    except ImportError:
        target = trimesh.creation.icosphere(subdivisions=6, radius=10.0)
    hangar = trimesh.creation.box((30.0, 40.0, 15.0))
    hangar.apply_translation([0.0, 60.0, 7.5])
    return Scene(target, (hangar,))


def median_times(scene, sensor, T):
    rays = o3d.core.Tensor.from_numpy(sensor.rays(T))
    scene.cast(sensor.rays(T))  # warm up
    raw, ours = [], []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        scene.raycaster.cast_rays(rays)
        t1 = time.perf_counter()
        sensor.capture(scene, T)
        t2 = time.perf_counter()
        raw.append(t1 - t0)
        ours.append(t2 - t1)
    return np.median(raw), np.median(ours)


def main():
    scene = build_scene()
    eye = scene.target_center + np.array([1.5 * scene.target_radius, -0.5 * scene.target_radius, 5.0])
    T = look_at(eye, scene.target_center)
    print(f"machine: {platform.processor() or platform.machine()}, {o3d.core.Device('CPU:0')}, "
          f"target {len(scene.target.faces)} triangles")
    print("| sensor | rays | raw cast_rays (ms) | capture (ms) | ratio raw/capture |")
    print("|---|---|---|---|---|")
    for name, sensor in (("camera 640x480", DepthCamera(640, 480)), ("VLP-16 sweep (0.2 deg)", Lidar())):
        raw, ours = median_times(scene, sensor, T)
        print(f"| {name} | {len(sensor.directions)} | {raw * 1e3:.1f} | {ours * 1e3:.1f} | {raw / ours:.2f} |")


if __name__ == "__main__":
    main()
