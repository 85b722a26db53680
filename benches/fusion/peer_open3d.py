#!/usr/bin/env python3
"""Peer of the fusion benchmark: Open3D's UniformTSDFVolume on exported frames.

    python peer_open3d.py DIR

DIR holds frames.json and the depth files (format in README.md). Only
`volume.integrate(...)` is timed, one frame at a time, after one untimed warm-up
frame in a throw-away volume. The last line printed is `open3d: <median ms/frame>`.
"""

import json
import math
import os
import pathlib
import statistics
import sys
import time

import numpy as np
import open3d as o3d

integration = o3d.pipelines.integration


def load(folder):
    meta = json.loads((folder / "frames.json").read_text())
    width, height = int(meta["width"]), int(meta["height"])
    depths, world_from_cameras = [], []
    for frame in meta["frames"]:
        path = folder / frame["depth"]
        depth = np.fromfile(path, dtype="<f4")
        if depth.size != width * height:
            sys.exit(f"error: {path} holds {depth.size} floats, expected {width}x{height}")
        depths.append(np.ascontiguousarray(depth.reshape(height, width), dtype=np.float32))
        pose = np.array(frame["world_from_camera"], dtype=np.float64)
        if pose.size != 16:
            sys.exit(f"error: world_from_camera of {path.name} has {pose.size} numbers, expected 16")
        world_from_cameras.append(pose.reshape(4, 4))
    if not depths:
        sys.exit(f"error: {folder / 'frames.json'} lists no frames")
    return meta, depths, world_from_cameras


class Volume:
    """A UniformTSDFVolume covering the exchange box.

    UniformTSDFVolume is a cube of side `length` with `resolution` voxels per side,
    so it is sized by the box's largest side: for a box that is not a cube, Open3D
    holds (and visits, every frame) more voxels than our box. Voxel i's centre sits
    at origin + (i + 0.5) * voxel_m on each axis.
    """

    def __init__(self, meta):
        vol = meta["volume"]
        self.voxel_m = float(vol["voxel_m"])
        self.origin = np.array(vol["origin"], dtype=np.float64)
        self.box_voxels = [math.ceil(s / self.voxel_m - 1e-9) for s in vol["size_m"]]
        self.resolution = max(self.box_voxels)
        # length is rounded up to whole voxels so that the voxel size is exact.
        self.length_m = self.resolution * self.voxel_m
        self.sdf_trunc_m = float(meta["truncation_m"])
        # Open3D >= 0.10 takes the origin; older releases put the cube at the world
        # origin, and then the extrinsics are shifted so the cube lands on ours.
        self.native_origin = True
        try:
            self.make()
        except TypeError:
            self.native_origin = False
            self.make()

    def make(self):
        args = dict(length=self.length_m, resolution=self.resolution,
                    sdf_trunc=self.sdf_trunc_m,
                    color_type=integration.TSDFVolumeColorType.NoColor)
        if self.native_origin:
            self.tsdf = integration.UniformTSDFVolume(**args, origin=self.origin.reshape(3, 1))
        else:
            self.tsdf = integration.UniformTSDFVolume(**args)

    def extrinsic(self, world_from_camera):
        camera_from_world = np.linalg.inv(world_from_camera)
        if self.native_origin:
            return camera_from_world
        world_from_cube = np.eye(4)
        world_from_cube[:3, 3] = self.origin
        return camera_from_world @ world_from_cube

    def points(self):
        pts = np.asarray(self.tsdf.extract_point_cloud().points)
        return pts if self.native_origin else pts + self.origin


def rgbd_images(meta, depths):
    height, width = depths[0].shape
    # NoColor ignores the colour, but RGBDImage wants one of the depth's size.
    colour = o3d.geometry.Image(np.zeros((height, width, 3), dtype=np.uint8))
    max_depth_m = max(float(d.max()) for d in depths)
    images = []
    for depth in depths:
        images.append(o3d.geometry.RGBDImage.create_from_color_and_depth(
            colour, o3d.geometry.Image(depth),
            depth_scale=1.0,  # metres in, metres kept
            depth_trunc=2.0 * max_depth_m + 1.0,  # above every sample: drops nothing
            convert_rgb_to_intensity=False))
    # Open3D may rescale or truncate on the way in; the benchmark needs it not to.
    for depth, image in zip(depths, images):
        if not np.array_equal(np.asarray(image.depth), depth):
            sys.exit("error: Open3D changed the depth values on RGBDImage creation")
    return images


def sphere_check(folder, points):
    """Frames from make_test_frames.py carry sphere.json: compare the surface to it."""
    truth = folder / "sphere.json"
    if not truth.exists():
        return
    if len(points) == 0:
        print("sphere check: no surface points extracted (is the volume where the frames look?)")
        return
    sphere = json.loads(truth.read_text())
    err = np.abs(np.linalg.norm(points - np.array(sphere["centre"]), axis=1) - sphere["radius_m"])
    print(f"sphere check: {len(points)} points, mean |dist - r| {err.mean() * 1e3:.3f} mm, "
          f"max {err.max() * 1e3:.3f} mm (r {sphere['radius_m'] * 1e3:.1f} mm)")


def main(argv):
    if len(argv) != 2:
        print("usage: peer_open3d.py DIR", file=sys.stderr)
        return 2
    folder = pathlib.Path(argv[1])
    meta, depths, world_from_cameras = load(folder)
    intrinsic = o3d.camera.PinholeCameraIntrinsic(
        int(meta["width"]), int(meta["height"]),
        float(meta["fx"]), float(meta["fy"]), float(meta["cx"]), float(meta["cy"]))
    images = rgbd_images(meta, depths)

    volume = Volume(meta)
    extrinsics = [volume.extrinsic(p) for p in world_from_cameras]
    nx, ny, nz = volume.box_voxels
    print(f"open3d {o3d.__version__}, UniformTSDFVolume, "
          f"{len(images)} frames of {meta['width']}x{meta['height']}")
    # Not restricted: our side uses every core too. Open3D 0.20 runs its loops on
    # TBB (o3d.utility.get_max_threads), older releases on OpenMP (OMP_NUM_THREADS).
    max_threads = getattr(o3d.utility, "get_max_threads", None)
    print(f"threads: not restricted; os.cpu_count() = {os.cpu_count()}, "
          f"open3d max threads = {max_threads() if max_threads else 'n/a (OpenMP build)'}, "
          f"OMP_NUM_THREADS = {os.environ.get('OMP_NUM_THREADS', 'unset')}")
    print(f"volume: cube of {volume.resolution}^3 = {volume.resolution**3} voxels, "
          f"{volume.length_m:.4f} m a side at {volume.voxel_m} m; "
          f"our box is {nx}x{ny}x{nz} = {nx * ny * nz} voxels"
          + ("" if nx == ny == nz else " (the cube is larger than our box)"))
    print("origin: " + ("passed to UniformTSDFVolume" if volume.native_origin else
                        "not supported by this Open3D, extrinsics shifted instead"))
    print(f"sdf_trunc: {volume.sdf_trunc_m} m")

    # Warm-up in a throw-away volume: UniformTSDFVolume.reset() only clear()s its
    # voxel vector, and the next integrate reads the stale weights back.
    volume.tsdf.integrate(images[0], intrinsic, extrinsics[0])
    volume.make()

    frame_ms = []
    cpu_s = 0.0
    for image, extrinsic in zip(images, extrinsics):
        cpu0, t0 = time.process_time(), time.perf_counter()
        volume.tsdf.integrate(image, intrinsic, extrinsic)
        t1, cpu1 = time.perf_counter(), time.process_time()
        frame_ms.append((t1 - t0) * 1e3)
        cpu_s += cpu1 - cpu0
    wall_s = sum(frame_ms) / 1e3
    print("per-frame ms: " + " ".join(f"{t:.2f}" for t in frame_ms))
    print(f"integrate: median {statistics.median(frame_ms):.3f} ms/frame, "
          f"mean {statistics.fmean(frame_ms):.3f} ms/frame, "
          f"cpu/wall {cpu_s / wall_s:.2f} (about how many threads were busy)")

    points = volume.points()
    print(f"extract_point_cloud: {len(points)} points")
    sphere_check(folder, points)
    print(f"open3d: {statistics.median(frame_ms):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
