"""Kinematics and distance-query speed. Prints one JSON object (medians, one core).

- fk_spheres_jacobians_us: FK + all sphere centres and their Jacobians for a (101, 7) trajectory of
  HERB's right WAM with the full sphere model. Target <= 100 us.
- box_sdf_3000pts_us: signed distance + gradient of 3000 points to 10 boxes. Target <= 100 us.
- panda: the Panda of example-robot-data (collision meshes, spheres fitted to their hulls at its
  robot file's tolerance): spheres per link, the time to fit every link's cover (the greedy set
  cover, once, unmemoized), and fk_spheres_jacobians_us as above over a (101, 7) trajectory.
  Target <= 100 us, like the WAM. Skipped (null) without example-robot-data.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, os.path.dirname(__file__))

import numpy as np  # noqa: E402

from _util import median_us  # noqa: E402
from pregrasp import load_robot  # noqa: E402
from pregrasp.geometry import make_transform  # noqa: E402
from pregrasp.io import dumps_json
from pregrasp.scene.collision import Box, CollisionWorld  # noqa: E402


def main() -> None:
    rng = np.random.default_rng(0)
    chain = load_robot("herb").chain("right_arm")
    q = rng.uniform(chain.lower, chain.upper, size=(101, chain.dof))

    def fk():
        chain.spheres(q)

    boxes = [
        Box(
            f"b{i}",
            make_transform(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3)),
            rng.uniform(0.05, 0.5, 3),
        )
        for i in range(10)
    ]
    world = CollisionWorld(boxes)
    pts = rng.uniform(-1.2, 1.2, (3000, 3))

    def sdf():
        world.distance(pts)

    out = {
        "fk_spheres_jacobians_us": round(median_us(fk), 1),
        "spheres": len(chain.sphere_names),
        "box_sdf_3000pts_us": round(median_us(sdf), 1),
        "panda": _panda(rng),
        "targets_us": {
            "fk_spheres_jacobians_us": 100,
            "box_sdf_3000pts_us": 100,
            "panda.fk_spheres_jacobians_us": 100,
        },
    }
    print(dumps_json(out))


def _panda(rng) -> dict | None:
    import time
    from collections import Counter

    from pregrasp.errors import PregraspInputError
    from pregrasp.robot.spheres import _mesh_memo

    try:
        robot = load_robot("panda")
    except PregraspInputError:  # example-robot-data is not installed
        return None
    chain = robot.chain("arm")
    tolerance = 0.02  # data/robots/panda.yaml's spheres.tolerance
    meshes = [g.mesh for g in robot.geometry if g.kind == "mesh"]
    t = time.perf_counter()
    for m in meshes:
        _mesh_memo.__wrapped__(m, tolerance)
    fit = time.perf_counter() - t
    q = rng.uniform(chain.lower, chain.upper, size=(101, chain.dof))
    return {
        "spheres": len(chain.sphere_names),
        "spheres_per_link": dict(Counter(chain.sphere_links)),
        "cover_fit_s": round(fit, 2),
        "meshes": len(meshes),
        "fk_spheres_jacobians_us": round(median_us(lambda: chain.spheres(q)), 1),
    }


if __name__ == "__main__":
    main()
