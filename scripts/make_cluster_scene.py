#!/usr/bin/env python3
"""Writes the 1000-node poly6 benchmark scene (issue 2): clustered nodes within radius 40
of the origin, R = 2.25, T = 0.5, camera at (0, -80, 0) looking at the origin, up (0, 0, 1),
fov_y 72. Deterministic (seeded).  usage: make_cluster_scene.py OUT.json [N] [SEED]"""
import json, math, random, sys

out = sys.argv[1]
count = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 7)

def in_ball(radius):
    while True:
        p = [rng.uniform(-radius, radius) for _ in range(3)]
        if sum(c * c for c in p) <= radius * radius:
            return p

centres = [in_ball(30.0) for _ in range(max(1, count // 50))]
nodes = []
while len(nodes) < count:
    c = rng.choice(centres)
    p = [c[k] + rng.gauss(0.0, 3.5) for k in range(3)]
    if sum(x * x for x in p) <= 40.0 ** 2:
        nodes.append([round(x, 4) for x in p] + [2.25])

scene = {
    "camera": {"position": [0, -80, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov_y": 72,
               "width": 512, "height": 512},
    "field": {"kernel": "poly6", "mode": "sum", "threshold": 0.5},
    "nodes": nodes,
}
with open(out, "w") as f:
    f.write(json.dumps(scene, separators=(",", ":")).replace("],[", "],\n[") + "\n")
