"""Push planner speed. Prints one JSON object (medians over repeats).

- cost_field_cold_s: lattice built for book_03 (table, obstacle, shelf; 1 cm, 16 headings, 4 sides,
  collision, stability, hand and arm-reach checks) plus the single-source search and the field's
  extension. Target <= 0.5 s.
- cost_field_cached_s: same scene, lattice cached, a new start pose (search + extension). <= 0.15 s.
- path_ms: path extraction with hand poses to the farthest reachable pose. Target <= 5 ms.
- peak_rss_mb: the process's peak resident memory.
"""

from __future__ import annotations

import resource
import time

import numpy as np

from pregrasp.io import dumps_json
from pregrasp.push.field import CostField
from pregrasp.push.lattice import build_lattice
from pregrasp.scene import load_scene


def median_s(fn, repeats):
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def main() -> None:
    scene = load_scene("book_03")
    chain = scene.chain()
    build_lattice(scene, chains=[chain])  # compile kernels once
    cold = median_s(
        lambda: CostField.from_start(
            L := build_lattice(scene, chains=[chain]), L.nearest_node(scene.obj.start)[0]
        ),
        5,
    )
    L = build_lattice(scene, chains=[chain])
    starts = [(0.0, 0.12, 0.0), (-0.1, 0.15, 0.4), (0.05, 0.2, 1.2), (-0.15, 0.1, 2.0), (0.1, 0.15, 3.0)]
    cached = median_s(lambda: [CostField.from_start(L, L.nearest_node(s)[0]) for s in starts], 3) / len(
        starts
    )
    f = CostField.from_start(L, L.nearest_node(scene.obj.start)[0])
    # the farthest reachable pose: the longest path extraction
    far = np.unravel_index(np.argmax(np.where(np.isfinite(f.dist), f.dist, -1)), f.dist.shape)
    target = L.node_pose(L.node(*far))
    assert f.path_to(target, scene) is not None
    path_ms = median_s(lambda: f.path_to(target, scene), 20) * 1e3
    out = {
        "cost_field_cold_s": round(cold, 3),
        "cost_field_cached_s": round(cached, 3),
        "path_ms": round(path_ms, 2),
        "path_length_m": round(f.path_to(target, scene).cost, 3),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "nodes": L.n_nodes,
        "edges": int(len(L.edge_u)),
        "targets": {"cost_field_cold_s": 0.5, "cost_field_cached_s": 0.15, "path_ms": 5},
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
