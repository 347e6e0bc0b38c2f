#!/usr/bin/env python3
"""Regenerates the small example inputs under data/ that make every command of README.md and
docs/ run from a clean clone (the larger shared frames and meshes live in ../shared):

  data/particles/dam_break_8k.ply  blobcast sim tank --preset 10k --steps 150 --every 150 (8301
                                   particles: a dam-break block and the poured jet, 0.3 s in)
  data/meshes/ring.obj             a closed torus, major radius 1, tube radius 0.25, 64 x 24 quads
                                   split into 3072 triangles: a fitting target with a hole

usage: scripts/make_example_data.py [BLOBCAST]   (default build/bin/blobcast)
"""
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), "data")


def ring_obj(major=1.0, minor=0.25, around=64, tube=24):
    lines = ["# blobcast example target: a torus (scripts/make_example_data.py)"]
    for i in range(around):
        u = 2 * math.pi * i / around
        for j in range(tube):
            v = 2 * math.pi * j / tube
            r = major + minor * math.cos(v)
            lines.append(f"v {r * math.cos(u):.6f} {minor * math.sin(v):.6f} {r * math.sin(u):.6f}")
    for i in range(around):
        for j in range(tube):
            a = i * tube + j + 1
            b = ((i + 1) % around) * tube + j + 1
            c = ((i + 1) % around) * tube + (j + 1) % tube + 1
            d = i * tube + (j + 1) % tube + 1
            lines += [f"f {a} {d} {c}", f"f {a} {c} {b}"]  # outward: counter-clockwise seen from outside
    return "\n".join(lines) + "\n"


def main():
    blobcast = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(HERE), "build", "bin", "blobcast")
    os.makedirs(os.path.join(DATA, "meshes"), exist_ok=True)
    os.makedirs(os.path.join(DATA, "particles"), exist_ok=True)
    with open(os.path.join(DATA, "meshes", "ring.obj"), "w") as f:
        f.write(ring_obj())
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([blobcast, "sim", "tank", "--preset", "10k", "--steps", "150", "--every", "150", "--out", tmp],
                       check=True)
        shutil.copy(os.path.join(tmp, "frame_0000.ply"), os.path.join(DATA, "particles", "dam_break_8k.ply"))


if __name__ == "__main__":
    main()
