"""PyBullet on the scenes that examples/bench_physics.rs exported.

    python peer.py DIR

Reads DIR/physics.json (format: README.md), builds every scene's bodies in PyBullet (DIRECT
mode: no window) with the same shapes, poses, masses, friction and restitution, the same step
and solver iterations and gravity, steps each scene as many times as ours did for as many
steps, and times the steps only. Prints per scene the median microseconds per step and how far
the dynamic bodies end from where ours ended (for information: two engines differ), and as its
last line `peer: <median us/step over both scenes>`.
"""

import json
import math
import statistics
import sys
import time

import numpy as np
import pybullet as p

SHAPE_TYPES = {"box": p.GEOM_BOX, "sphere": p.GEOM_SPHERE, "cylinder": p.GEOM_CYLINDER}


def fail(message):
    sys.exit(f"peer: error: {message}")


def bullet_coefficient(ours):
    """Bullet multiplies the coefficients of the two bodies in contact, ours takes their mean:
    per body the square root gives the same coefficient in every contact of two bodies that
    carry the same value, as all bodies of these scenes do."""
    return math.sqrt(ours)


def primitive_args(shape):
    """createCollisionShape's arguments for a box, sphere, cylinder or capsule (ours: half
    extents, radius and half height along z; Bullet's cylinder and capsule are along z too,
    with `height` the full height of the cylinder part)."""
    kind = shape["kind"]
    if kind == "box":
        return {"shapeType": p.GEOM_BOX, "halfExtents": shape["half_extents_m"]}
    if kind == "sphere":
        return {"shapeType": p.GEOM_SPHERE, "radius": shape["radius_m"]}
    if kind == "cylinder":
        return {"shapeType": p.GEOM_CYLINDER, "radius": shape["radius_m"], "height": 2.0 * shape["half_height_m"]}
    if kind == "capsule":
        return {"shapeType": p.GEOM_CAPSULE, "radius": shape["radius_m"], "height": 2.0 * shape["half_height_m"]}
    if kind == "convex_hull":
        return {"shapeType": p.GEOM_MESH, "vertices": shape["vertices_m"]}
    fail(f"a shape of kind {kind!r}")


def solid_volume_and_inertia(shape):
    """Volume and inertia tensor about the centre at unit density of a box, sphere or cylinder
    (along z), in its own frame."""
    kind = shape["kind"]
    if kind == "box":
        a, b, c = (2.0 * h for h in shape["half_extents_m"])
        v = a * b * c
        return v, np.diag([v * (b * b + c * c), v * (a * a + c * c), v * (a * a + b * b)]) / 12.0
    if kind == "sphere":
        r = shape["radius_m"]
        v = 4.0 / 3.0 * math.pi * r**3
        return v, np.eye(3) * 0.4 * v * r * r
    if kind == "cylinder":
        r, h = shape["radius_m"], 2.0 * shape["half_height_m"]
        v = math.pi * r * r * h
        side = v * (3.0 * r * r + h * h) / 12.0
        return v, np.diag([side, side, 0.5 * v * r * r])
    fail(f"a compound child of kind {kind!r}")


def compound_mass_frame(children, mass_kg):
    """Where a compound's centre of mass lies, its principal axes and moments at `mass_kg`,
    its children at uniform density (as ours computes them), in the body's frame. Bullet
    itself would put the centre at the body's origin and take the inertia of its bounding box."""
    parts = []
    for child in children:
        v, inertia = solid_volume_and_inertia(child["shape"])
        rotation = np.array(p.getMatrixFromQuaternion(child["pose"]["rotation_xyzw"])).reshape(3, 3)
        parts.append((v, np.array(child["pose"]["translation_m"]), rotation @ inertia @ rotation.T))
    volume = sum(v for v, _, _ in parts)
    density = mass_kg / volume
    centre = sum(v * c for v, c, _ in parts) / volume
    tensor = np.zeros((3, 3))
    for v, c, inertia in parts:
        d = c - centre
        tensor += density * (inertia + v * (np.dot(d, d) * np.eye(3) - np.outer(d, d)))
    moments, axes = np.linalg.eigh(tensor)
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return centre.tolist(), rotation_to_quaternion(axes), moments.tolist()


def rotation_to_quaternion(m):
    """A rotation matrix as a quaternion (x, y, z, w)."""
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = math.copysign(math.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0, m[2, 1] - m[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0, m[0, 2] - m[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0, m[1, 0] - m[0, 1])
    return [x, y, z, w]


def add_body(body):
    """One body in the connected world; returns its id and its body-from-inertial frame."""
    shape = body["shape"]
    inertial = ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    moments = None
    dynamic = body["motion"] == "dynamic"
    if body["motion"] not in ("dynamic", "static"):
        fail(f"a {body['motion']} body ({body['name']})")
    if shape["kind"] == "compound":
        children = shape["children"]
        for c in children:
            if c["shape"]["kind"] not in SHAPE_TYPES:
                fail(f"a compound child of kind {c['shape']['kind']!r} in {body['name']} "
                     "(the peer takes boxes, spheres and cylinders in compounds)")
        collision = p.createCollisionShapeArray(
            shapeTypes=[SHAPE_TYPES[c["shape"]["kind"]] for c in children],
            halfExtents=[c["shape"].get("half_extents_m", [0.0, 0.0, 0.0]) for c in children],
            radii=[c["shape"].get("radius_m", 0.0) for c in children],
            lengths=[2.0 * c["shape"].get("half_height_m", 0.0) for c in children],
            collisionFramePositions=[c["pose"]["translation_m"] for c in children],
            collisionFrameOrientations=[c["pose"]["rotation_xyzw"] for c in children],
        )
        if dynamic:
            centre, axes, moments = compound_mass_frame(children, body["mass_kg"])
            inertial = (centre, axes)
    else:
        collision = p.createCollisionShape(**primitive_args(shape))
    if collision < 0:
        fail(f"PyBullet refused the shape of {body['name']}")
    pose = body["pose"]
    uid = p.createMultiBody(
        baseMass=body["mass_kg"] if dynamic else 0.0,
        baseCollisionShapeIndex=collision,
        basePosition=pose["translation_m"],
        baseOrientation=pose["rotation_xyzw"],
        baseInertialFramePosition=inertial[0],
        baseInertialFrameOrientation=inertial[1],
    )
    dynamics = {
        "lateralFriction": bullet_coefficient(body["friction"]),
        "restitution": bullet_coefficient(body["restitution"]),
    }
    if moments is not None:
        dynamics["localInertiaDiagonal"] = moments
    p.changeDynamics(uid, -1, **dynamics)
    return uid, inertial


def build(doc, scene):
    p.resetSimulation()
    p.setPhysicsEngineParameter(fixedTimeStep=doc["timestep_s"], numSolverIterations=doc["solver_iterations"])
    p.setGravity(*doc["gravity_m_s2"])
    return [add_body(b) for b in scene["bodies"]]


def table_top(scene):
    """The top of the body named `table` (a box standing upright), or -inf without one."""
    for body in scene["bodies"]:
        if body["name"] == "table" and body["shape"]["kind"] == "box":
            return body["pose"]["translation_m"][2] + body["shape"]["half_extents_m"][2]
    return -math.inf


def body_position(uid, inertial):
    """Where the body's own frame stands (PyBullet reports its inertial frame)."""
    position, orientation = p.getBasePositionAndOrientation(uid)
    inverse = p.invertTransform(*inertial)
    return p.multiplyTransforms(position, orientation, *inverse)[0]


def step_scene(doc, scene):
    """Builds the scene (not timed), steps it (timed); the seconds and the bodies' ids."""
    ids = build(doc, scene)
    began = time.perf_counter()
    for _ in range(doc["steps"]):
        p.stepSimulation()
    return time.perf_counter() - began, ids


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: peer.py DIR")
    with open(f"{sys.argv[1]}/physics.json") as f:
        doc = json.load(f)
    if p.connect(p.DIRECT) < 0:
        fail("PyBullet cannot connect in DIRECT mode")
    steps, repeats, scenes = doc["steps"], doc["repeats"], doc["scenes"]
    seconds = [[] for _ in scenes]
    differences, finals_z = [], []
    for repeat in range(repeats):
        for k, scene in enumerate(scenes):
            elapsed, ids = step_scene(doc, scene)
            seconds[k].append(elapsed)
            if repeat == 0:
                d, z = [], []
                for body, (uid, inertial) in zip(scene["bodies"], ids):
                    if "final_position_m" in body:
                        here = body_position(uid, inertial)
                        d.append(math.dist(here, body["final_position_m"]))
                        z.append((body["final_position_m"][2], here[2]))
                differences.append(d)
                finals_z.append(z)
    for k, scene in enumerate(scenes):
        per_step = [s * 1e6 / steps for s in seconds[k]]
        d, z = differences[k], finals_z[k]
        dynamic = sum(1 for b in scene["bodies"] if b["motion"] == "dynamic")
        fell = sum(1 for ours, peer in z if peer < table_top(scene))
        fell_ours = sum(1 for ours, peer in z if ours < table_top(scene))
        print(f"{scene['name']}: {len(scene['bodies'])} bodies ({dynamic} dynamic), {steps} steps of "
              f"{doc['timestep_s'] * 1e3:g} ms: median {statistics.median(per_step):.1f} us/step, "
              f"min {min(per_step):.1f}, max {max(per_step):.1f} over {repeats} runs; after "
              f"{steps * doc['timestep_s']:g} s the dynamic bodies stand {1e3 * statistics.mean(d):.1f} mm "
              f"(mean; max {1e3 * max(d):.1f}) from where ours stand, {fell} below the table top (ours {fell_ours})")
    both = [sum(s[r] for s in seconds) * 1e6 / (steps * len(scenes)) for r in range(repeats)]
    median = statistics.median(both)
    print(f"both scenes: median {median:.1f} us/step, min {min(both):.1f} over {repeats} runs "
          f"(pybullet API {p.getAPIVersion()}, numpy {np.__version__})")
    p.disconnect()
    print(f"peer: {median:.2f}")


if __name__ == "__main__":
    main()
