#!/usr/bin/env python3
"""bench sph: blobcast's direct render of the SPH level set against the mesh pipeline users
would otherwise run: splashsurf (pysplashsurf) meshes the same frame with the same
parameters at a fine cube size, and Embree (embreex) ray-casts that mesh with the same
pinhole camera. Prints both times, their ratio, and the agreement (coverage and depth).

usage: bench_sph.py [FRAME ...] [--size 512] [--cube 0.5] [--blobcast build/bin/blobcast]
Frames default to the bunny and the 24k dam-break frame in ../shared/data/particles, or,
without ../shared, to the repository's data/particles/dam_break_8k.ply.
Needs: pip install pysplashsurf embreex numpy OpenEXR (the script says so when they are missing)."""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SHARED = os.path.join(ROOT, "..", "shared", "data", "particles")
DEFAULT_FRAMES = ["bunny_frame_14_7705_particles.vtk", "dam_break_frame_23_24389_particles.bgeo"]

# splashsurf's parameters for these frames (../shared/data/particles/README.md)
PARTICLE_RADIUS = 0.025
SUPPORT = 4 * PARTICLE_RADIUS  # compact support; splashsurf's smoothing length is half of it
THRESHOLD = 0.6


def need(module, pip_name):
    try:
        return __import__(module)
    except ImportError:
        sys.exit(f"bench sph: Python module '{module}' is missing: pip install {pip_name}")


def exr_channels(exr):
    OpenEXR = need("OpenEXR", "OpenEXR")
    ch = OpenEXR.File(exr).channels()
    return ch["RGBA"].pixels[:, :, 3], ch["Z"].pixels


def blobcast_render(blobcast, frame, size, tmp):
    exr = os.path.join(tmp, "blobcast.exr")
    stats_file = os.path.join(tmp, "blobcast.stats.json")
    cmd = [blobcast, "render", "--particles", frame, "--radius", str(SUPPORT), "--mode", "sph", "--threshold",
           str(THRESHOLD), "--width", str(size), "--height", str(size), "-o", exr, "--stats-json", stats_file]
    subprocess.run(cmd, check=True, capture_output=True)  # warm: kernel caches
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    with open(stats_file) as f:
        stats = json.load(f)  # render --stats-json: every figure of the log
    cam = stats["camera"]
    alpha, depth = exr_channels(exr)
    return {
        "wall": wall, "volumes": stats["seconds"]["sph_volumes"], "render": stats["seconds"]["render"],
        "camera": (cam["position"], cam["look_at"], cam["fov_y"]), "A": alpha, "Z": depth,
    }


def camera_rays(camera, size):
    import numpy as np
    position, look_at, fov = camera
    p, la = np.array(position), np.array(look_at)
    f = (la - p) / np.linalg.norm(la - p)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    h = np.tan(np.radians(fov) / 2)
    i, j = np.meshgrid(np.arange(size), np.arange(size))
    x = (2 * (i + 0.5) / size - 1) * h
    y = (1 - 2 * (j + 0.5) / size) * h
    d = f[None, None, :] + x[..., None] * r + y[..., None] * u
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    return np.broadcast_to(p, d.shape).reshape(-1, 3).astype(np.float32), d.reshape(-1, 3).astype(np.float32)


def read_obj(path):
    import numpy as np
    verts, tris = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                verts.append([float(v) for v in line.split()[1:4]])
            elif line.startswith("f "):
                idx = [int(t.split("/")[0]) - 1 for t in line.split()[1:]]
                for k in range(1, len(idx) - 1):
                    tris.append([idx[0], idx[k], idx[k + 1]])
    return np.array(verts, dtype=np.float32), np.array(tris, dtype=np.int32)


def mesh_pipeline(frame, camera, size, cube, tmp):
    import numpy as np
    need("pysplashsurf", "pysplashsurf")
    need("embreex", "embreex")
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
    obj = os.path.join(tmp, "mesh.obj")
    # splashsurf takes the smoothing length and cube size in multiples of the particle radius
    args = ["splashsurf", "reconstruct", frame, "-o", obj, "-q", f"--particle-radius={PARTICLE_RADIUS}", "--smoothing-length=2.0",
            f"--cube-size={cube}", f"--surface-threshold={THRESHOLD}", "--mt-particles=on", "--subdomain-grid=on"]
    # splashsurf sets up its logger once per process: run each reconstruction in its own,
    # timed inside it (without the interpreter's start-up).
    child = ("import sys, time, pysplashsurf; t = time.perf_counter(); pysplashsurf.run_splashsurf(sys.argv[1:]); "
             "print('SECONDS', time.perf_counter() - t)")
    run = subprocess.run([sys.executable, "-c", child] + args, check=True, capture_output=True, text=True)
    t_mesh = float(re.search(r"SECONDS ([0-9.eE+-]+)", run.stdout).group(1))
    verts, tris = read_obj(obj)
    origins, dirs = camera_rays(camera, size)
    t0 = time.perf_counter()
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, verts, tris)
    res = scene.run(origins, dirs, output=1)
    t_cast = time.perf_counter() - t0
    hit = res["geomID"].reshape(size, size) >= 0
    depth = res["tfar"].reshape(size, size)
    return {"mesh": t_mesh, "cast": t_cast, "triangles": len(tris), "A": hit, "Z": depth}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("frames", nargs="*")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--cube", type=float, default=0.5, help="splashsurf cube size, in particle radii (default 0.5)")
    ap.add_argument("--blobcast", default=os.path.join(ROOT, "build", "bin", "blobcast"))
    a = ap.parse_args()
    np = need("numpy", "numpy")
    frames = a.frames or [os.path.join(SHARED, f) for f in DEFAULT_FRAMES]
    if not a.frames and not all(os.path.exists(f) for f in frames):
        # Without ../shared: the repository's own frame (8301 particles of `blobcast sim tank`,
        # support 0.1 in the file, as the shared frames are rendered).
        frames = [os.path.join(ROOT, "data", "particles", "dam_break_8k.ply")]
        print(f"bench sph: the shared SPH frames are absent (../shared/data/particles): using {frames[0]}")
    for frame in frames:
        if not os.path.exists(frame):
            sys.exit(f"bench sph: {frame} is missing (the shared SPH frames live in ../shared/data/particles)")
    print(f"bench sph: {a.size}x{a.size}, support {SUPPORT}, threshold {THRESHOLD}, splashsurf cube {a.cube} r")
    for frame in frames:
        with tempfile.TemporaryDirectory() as tmp:
            ours = blobcast_render(a.blobcast, frame, a.size, tmp)
            peer = mesh_pipeline(frame, ours["camera"], a.size, a.cube, tmp)
        hit_ours, hit_peer = ours["A"] > 0.5, peer["A"]
        both = hit_ours & hit_peer
        union = hit_ours | hit_peer
        dz = np.abs(ours["Z"][both] - peer["Z"][both]) / PARTICLE_RADIUS
        pipeline = peer["mesh"] + peer["cast"]
        print(f"{os.path.basename(frame)}:")
        print(f"  blobcast  : {ours['wall']:.3f} s whole process (volumes {ours['volumes']:.3f} s, render {ours['render']:.3f} s)")
        print(f"  splashsurf: {peer['mesh']:.3f} s mesh ({peer['triangles']} triangles) + Embree {peer['cast']:.3f} s = {pipeline:.3f} s")
        print(f"  ratio     : pipeline / blobcast render = {pipeline / ours['render']:.2f}, / blobcast process = {pipeline / ours['wall']:.2f}")
        print(f"  coverage  : {hit_ours.sum()} vs {hit_peer.sum()} pixels, IoU {both.sum() / max(union.sum(), 1):.4f}, "
              f"{(hit_ours != hit_peer).sum()} differ")
        if dz.size:
            print(f"  depth     : |dz| / particle radius: median {np.median(dz):.4f}, p99 {np.percentile(dz, 99):.4f}, "
                  f"max {dz.max():.3f}")


if __name__ == "__main__":
    main()
