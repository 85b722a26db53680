#!/usr/bin/env python3
"""Write synthetic depth frames in the fusion exchange format (see README.md).

    python3 make_test_frames.py DIR

A sphere of radius 5 cm sits at the centre of a 0.16 m cube (2 mm voxels) and is
seen by 8 cameras on a ring around it, alternately 25 degrees above and below its
equator, so that the poles are covered too. Depth is the analytic ray-sphere hit,
measured along the optical axis (z), 0 where the ray misses.

Besides the exchange files it writes DIR/sphere.json (centre, radius): not part of
the format, only read by peer_open3d.py to check the fused surface.
"""

import json
import math
import pathlib
import sys

import numpy as np

WIDTH, HEIGHT = 640, 480
FX = FY = 525.0
CX, CY = 319.5, 239.5
VOXEL_M = 0.002
SIDE_M = 0.16
TRUNCATION_M = 0.01
RADIUS_M = 0.05
# Off the world origin on purpose, so that a peer that ignores the volume origin
# fails the sphere check instead of passing by luck.
ORIGIN = np.array([0.30, -0.20, 0.50])
CENTRE = ORIGIN + SIDE_M / 2.0
CAMERA_DISTANCE_M = 0.30
CAMERA_COUNT = 8
ELEVATION_RAD = math.radians(25.0)


def world_from_camera_looking_at(eye, target):
    """Optical frame: x right, y down, z forward; world up is +z."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.array([0.0, 0.0, 1.0]))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z, eye
    return pose


def sphere_depth(world_from_camera):
    """z-depth of the first hit of each pixel-centre ray with the sphere."""
    u, v = np.meshgrid(np.arange(WIDTH, dtype=np.float64),
                       np.arange(HEIGHT, dtype=np.float64))
    # Ray d = ((u-cx)/fx, (v-cy)/fy, 1): its parameter t is the z-depth itself.
    d = np.stack([(u - CX) / FX, (v - CY) / FY, np.ones_like(u)], axis=-1)
    rot = world_from_camera[:3, :3]
    eye = world_from_camera[:3, 3]
    centre_camera = rot.T @ (CENTRE - eye)
    # |t d - c|^2 = r^2  ->  a t^2 - 2 b t + (|c|^2 - r^2) = 0
    a = np.einsum("hwk,hwk->hw", d, d)
    b = d @ centre_camera
    c = centre_camera @ centre_camera - RADIUS_M**2
    disc = b * b - a * c
    hit = disc >= 0.0
    t = np.where(hit, (b - np.sqrt(np.where(hit, disc, 0.0))) / a, 0.0)
    return np.where(hit & (t > 0.0), t, 0.0).astype("<f4")


def main(argv):
    if len(argv) != 2:
        print("usage: make_test_frames.py DIR", file=sys.stderr)
        return 2
    out = pathlib.Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    frames = []
    for i in range(CAMERA_COUNT):
        azimuth = 2.0 * math.pi * i / CAMERA_COUNT
        elevation = ELEVATION_RAD if i % 2 == 0 else -ELEVATION_RAD
        eye = CENTRE + CAMERA_DISTANCE_M * np.array([
            math.cos(elevation) * math.cos(azimuth),
            math.cos(elevation) * math.sin(azimuth),
            math.sin(elevation),
        ])
        world_from_camera = world_from_camera_looking_at(eye, CENTRE)
        name = f"frame_{i:03d}.f32"
        sphere_depth(world_from_camera).tofile(out / name)
        frames.append({
            "depth": name,
            "world_from_camera": [float(x) for x in world_from_camera.reshape(-1)],
        })
    meta = {
        "width": WIDTH, "height": HEIGHT,
        "fx": FX, "fy": FY, "cx": CX, "cy": CY,
        "volume": {
            "origin": [float(x) for x in ORIGIN],
            "size_m": [SIDE_M, SIDE_M, SIDE_M],
            "voxel_m": VOXEL_M,
        },
        "truncation_m": TRUNCATION_M,
        "frames": frames,
    }
    (out / "frames.json").write_text(json.dumps(meta, indent=1))
    (out / "sphere.json").write_text(json.dumps(
        {"centre": [float(x) for x in CENTRE], "radius_m": RADIUS_M}))
    print(f"wrote {len(frames)} frames of a {RADIUS_M} m sphere to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
