#!/usr/bin/env python3
"""bench peers: blobcast against the programs a user would otherwise run, timed as whole
processes (subprocess wall time, medians of --runs, blobcast and the peer interleaved after
one untimed warm-up each), on the same scenes at the same image size, with each one's wrong
pixels against the independent judge (`blobcast render --reference`).

  default   data/default.json's 3 nodes, as shipped (poly6) and as the `blob` twin, against
            POV-Ray 3.7's `blob` on that twin
  dense     bench scale's dense blocks of 10^4 and 10^5 unit `blob` nodes against POV-Ray
  sph       the shared SPH frames (../shared/data/particles) against splashsurf (meshing, in
            process) + Embree (ray-casting the mesh): their pipeline time, not their process
  million   10^6 dense nodes at 384^2, blobcast alone (timing only)

Scene twins come from `blobcast bench twins` (the JSON blobcast reads and the POV-Ray file,
same float positions, POV-Ray's left-handed frame mirrored); the dense scenes' nodes are read
from a raw float32 .xyz file (docs/particles.md). blobcast and the judge write EXR (read here
without any library); POV-Ray writes a PPM whose white pixels are its hits.

usage: bench_peers.py [--runs 5] [--size 512] [--only default,dense,sph,million] [--quick]
Needs povray on PATH (scripts/install-deps.sh). The sph part makes its own virtual environment
(--venv, default ~/.cache/blobcast-bench/venv) with pip install pysplashsurf embreex numpy,
and re-runs this script in it; --only default,dense,million needs nothing but Python 3.
Exit status: 0, 1 on --check failures, 77 (skip) when --quick finds no povray."""
import argparse
import hashlib
import json
import os
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SHARED = os.path.join(ROOT, "..", "shared", "data", "particles")
SPH_FRAMES = ["bunny_frame_14_7705_particles.vtk", "dam_break_frame_23_24389_particles.bgeo"]
SKIP = 77  # ctest's SKIP_RETURN_CODE

# Targets of issue 14 (whole process): peer seconds / blobcast seconds at least this.
TARGETS = {"default": 10.0, "dense 10^4": 10.0, "dense 10^5": 20.0, "sph": 2.0}
MILLION_TARGET_S = 2.0
# A pixel of a peer is wrong when its hit/miss differs from the judge's, or (where the peer
# has a depth) when both hit and the depths differ by more than this x the median node radius:
# a hit on another layer or far off the surface, not a mesh's or a float's rounding.
DEPTH_TOLERANCE = 0.05
# The judge visits every node for every ray: past this many node-ray pairs (10^4 nodes at 512^2
# is 2.6e9, ~15 s on 2 loaded cores) a dense scene's wrong pixels are counted at --dense-judge-size.
JUDGE_FULL_SIZE_TERMS = 3e9


def log(msg):
    print(msg, flush=True)


# ---------- image readers (standard library only) ----------

def read_exr(path):
    """An uncompressed scanline EXR of FLOAT channels (blobcast --exr-compression none):
    {channel: flat list of floats, row-major}, width, height."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        sys.exit(f"bench peers: {path}: not an OpenEXR file")
    if struct.unpack_from("<I", data, 4)[0] & 0x200:
        sys.exit(f"bench peers: {path}: a tiled EXR (this reader takes scanline files)")
    pos, attrs = 8, {}
    while data[pos] != 0:
        name_end = data.index(b"\0", pos)
        type_end = data.index(b"\0", name_end + 1)
        size = struct.unpack_from("<i", data, type_end + 1)[0]
        attrs[data[pos:name_end].decode()] = data[type_end + 5:type_end + 5 + size]
        pos = type_end + 5 + size
    pos += 1
    if attrs.get("compression") != b"\0":
        sys.exit(f"bench peers: {path}: compressed EXR (write it with --exr-compression none)")
    xmin, ymin, xmax, ymax = struct.unpack("<4i", attrs["dataWindow"])
    width, height = xmax - xmin + 1, ymax - ymin + 1
    channels, chl = [], attrs["channels"]
    k = 0
    while chl[k] != 0:
        end = chl.index(b"\0", k)
        kind = struct.unpack_from("<i", chl, end + 1)[0]
        if kind != 2:
            sys.exit(f"bench peers: {path}: channel {chl[k:end].decode()} is not FLOAT")
        channels.append(chl[k:end].decode())
        k = end + 17
    offsets = struct.unpack_from(f"<{height}Q", data, pos)
    out = {c: [0.0] * (width * height) for c in channels}
    line = struct.Struct(f"<{width}f")
    for off in offsets:
        y = struct.unpack_from("<i", data, off)[0] - ymin
        p = off + 8
        for c in channels:
            out[c][y * width:(y + 1) * width] = line.unpack_from(data, p)
            p += 4 * width
    return out, width, height


def read_ppm_mask(path):
    """POV-Ray's +FP output (binary PPM, 8 bits): 1 where the pixel is lit (its flat white hits)."""
    with open(path, "rb") as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval; '#' comments skipped
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1
    if fields[0] != b"P6":
        sys.exit(f"bench peers: {path}: not a binary PPM")
    width, height, maxval = int(fields[1]), int(fields[2]), int(fields[3])
    step = 3 if maxval < 256 else 6
    px = data[pos:pos + width * height * step]
    return [px[k] > 127 for k in range(0, len(px), step)], width, height


# ---------- processes ----------

def run_timed(cmd, cwd=None):
    t0 = time.perf_counter()
    run = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if run.returncode != 0:
        sys.exit(f"bench peers: `{' '.join(cmd)}` failed (status {run.returncode}):\n{run.stdout}{run.stderr}")
    return seconds, run.stdout


def povray_command(povray, pov, size, out_name):
    # POV-Ray's default I/O restrictions allow writing below the working folder only: run there.
    return [povray, f"+I{os.path.basename(pov)}", f"+O{out_name}", "+FP", f"+W{size}", f"+H{size}", "+WT2",
            "-A", "-D", "-P", "-V", "+Q9"]


def interleaved_medians(commands, runs):
    """commands: {label: (argv, cwd)}. One untimed warm-up each, then `runs` rounds, the order
    reversed every other round; the median wall time of each, in seconds."""
    for argv, cwd in commands.values():
        run_timed(argv, cwd)
    times = {label: [] for label in commands}
    order = list(commands)
    for r in range(runs):
        for label in (order if r % 2 == 0 else order[::-1]):
            argv, cwd = commands[label]
            times[label].append(run_timed(argv, cwd)[0])
    return {label: statistics.median(t) for label, t in times.items()}


# ---------- the judge ----------

def file_digest(paths, extra):
    h = hashlib.sha256(extra.encode())
    for p in paths:
        with open(p, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()[:16]


def judge_image(a, render_args, inputs, size):
    """The judge's EXR for `render_args` at size^2, cached under the work folder by the inputs'
    bytes and the arguments (it renders every node for every ray: slow on big scenes)."""
    args = render_args + ["--width", str(size), "--height", str(size)]
    key = file_digest(inputs, " ".join(args) + "|" + file_digest([a.blobcast], ""))
    path = os.path.join(a.work, "judge", key + ".exr")
    if not os.path.exists(path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        log(f"  judge: rendering {size}x{size} (every node for every ray; cached as {path})...")
        seconds, _ = run_timed([a.blobcast, "render"] + args + ["--reference", "--exr-compression", "none",
                                                                "-o", path + ".part.exr"])
        os.replace(path + ".part.exr", path)
        log(f"  judge: {seconds:.2f} s")
    return read_exr(path)[0]


def blobcast_image(a, render_args, size, tmp):
    """blobcast's EXR and its figures (render --stats-json)."""
    exr = os.path.join(tmp, "blobcast.exr")
    stats_file = os.path.join(tmp, "blobcast.stats.json")
    run_timed([a.blobcast, "render"] + render_args + ["--width", str(size), "--height", str(size),
                                                      "--exr-compression", "none", "-o", exr,
                                                      "--stats-json", stats_file])
    with open(stats_file) as f:
        return read_exr(exr)[0], json.load(f)


def wrong_pixels(judge, hit, depth, median_radius):
    """Pixels whose hit/miss differs from the judge's (the judge's undecided pixels left out),
    and, with a depth, hits more than DEPTH_TOLERANCE median radii from the judge's."""
    hit_miss = off = undecided = 0
    tol = DEPTH_TOLERANCE * median_radius
    for k, jstatus in enumerate(judge["status"]):
        if jstatus == 3:
            undecided += 1
            continue
        jhit = judge["A"][k] > 0.5
        if jhit != hit[k]:
            hit_miss += 1
        elif depth is not None and jhit and abs(depth[k] - judge["Z"][k]) > tol:
            off += 1
    return {"hit_miss": hit_miss, "depth": off if depth is not None else None, "undecided": undecided,
            "judge_hits": sum(1 for v in judge["A"] if v > 0.5)}


def wrong_text(w):
    s = f"{w['hit_miss']}"
    if w["depth"] is not None:
        s += f" + {w['depth']} depth"
    return s


# ---------- the scenes ----------

def make_twins(a, name, source_args, xyz):
    prefix = os.path.join(a.work, name)
    cmd = [a.blobcast, "bench", "twins"] + source_args + ["--out", prefix] + (["--xyz"] if xyz else [])
    run_timed(cmd)
    return prefix


def povray_mask(a, prefix, size, tmp):
    ppm = "judge_size.ppm"
    shutil.copy(prefix + ".pov", os.path.join(tmp, "scene.pov"))
    run_timed(povray_command(a.povray, os.path.join(tmp, "scene.pov"), size, ppm), cwd=tmp)
    mask, w, h = read_ppm_mask(os.path.join(tmp, ppm))
    if (w, h) != (size, size):
        sys.exit(f"bench peers: POV-Ray wrote {w}x{h}, asked for {size}x{size}")
    return mask


def versus_povray(a, label, prefix, judge_size, extra_blobcast=None):
    """blobcast PREFIX.json and POV-Ray PREFIX.pov, whole processes at --size; wrong pixels of
    each against the judge at judge_size."""
    scene = prefix + ".json"
    inputs = [scene] + ([prefix + ".xyz"] if os.path.exists(prefix + ".xyz") else [])
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(prefix + ".pov", os.path.join(tmp, "scene.pov"))
        size_args = ["--width", str(a.size), "--height", str(a.size)]
        commands = {"blobcast": ([a.blobcast, "render", scene] + size_args + ["-o", os.path.join(tmp, "b.png")], None),
                    "povray": (povray_command(a.povray, os.path.join(tmp, "scene.pov"), a.size, "p.ppm"), tmp)}
        if extra_blobcast:
            commands[extra_blobcast[0]] = ([a.blobcast, "render", extra_blobcast[1]] + size_args +
                                           ["-o", os.path.join(tmp, "d.png")], None)
        t = interleaved_medians(commands, a.runs)
        judge = judge_image(a, [scene], inputs, judge_size)
        ours, _ = blobcast_image(a, [scene], judge_size, tmp)
        pov = povray_mask(a, prefix, judge_size, tmp)
    median_radius = median_node_radius(scene)
    row = {"scene": label, "size": a.size, "judge_size": judge_size, "blobcast": t["blobcast"],
           "peer_name": "POV-Ray 3.7 blob (+WT2, process)", "peer": t["povray"],
           "wrong_blobcast": wrong_pixels(judge, [v > 0.5 for v in ours["A"]], ours["Z"], median_radius),
           "wrong_peer": wrong_pixels(judge, pov, None, median_radius)}
    if extra_blobcast:
        row["extra"] = (extra_blobcast[0], t[extra_blobcast[0]])
    return row


def median_node_radius(scene_path):
    with open(scene_path) as f:
        doc = json.load(f)
    if "nodes_file" in doc:  # bench twins --xyz: one radius for every node
        return doc["nodes_file"]["radius"]
    return statistics.median(n[3] for n in doc["nodes"])


def default_scene(a):
    with open(os.path.join(ROOT, "data", "default.json")) as f:
        doc = json.load(f)
    doc["field"]["kernel"] = "blob"  # POV-Ray's blob component is our blob kernel, not poly6
    os.makedirs(a.work, exist_ok=True)
    twin = os.path.join(a.work, "default_blob_source.json")
    with open(twin, "w") as f:
        json.dump(doc, f)
    prefix = make_twins(a, "default_blob", [twin], xyz=False)
    log(f"default: data/default.json (poly6) and its blob twin {prefix}.json vs POV-Ray, {a.size}^2")
    return versus_povray(a, "default", prefix, a.size,
                         extra_blobcast=("blobcast default.json (poly6)", os.path.join(ROOT, "data", "default.json")))


def dense_scene(a, n, judge_size):
    prefix = make_twins(a, f"dense_{n}", ["--dense", str(n), "--size", str(a.size)], xyz=True)
    log(f"dense 10^{len(str(n)) - 1}: {n} nodes ({prefix}.xyz) vs POV-Ray, {a.size}^2, judge at {judge_size}^2")
    return versus_povray(a, f"dense 10^{len(str(n)) - 1}", prefix, judge_size)


def million(a):
    prefix = make_twins(a, "dense_1000000", ["--dense", "1000000", "--size", "384"], xyz=True)
    log(f"million: 10^6 nodes ({prefix}.xyz), 384^2, blobcast alone")
    with tempfile.TemporaryDirectory() as tmp:
        t = interleaved_medians({"blobcast": ([a.blobcast, "render", prefix + ".json", "-o",
                                               os.path.join(tmp, "m.png")], None)}, a.runs)
    return {"scene": "dense 10^6", "size": 384, "blobcast": t["blobcast"]}


def sph_frames(a):
    frames = [os.path.join(SHARED, f) for f in SPH_FRAMES]
    missing = [f for f in frames if not os.path.exists(f)]
    if missing:
        log(f"sph: skipped: {', '.join(missing)} missing (the shared SPH frames live in ../shared/data/particles)")
        return []
    sys.path.insert(0, HERE)
    import bench_sph  # splashsurf's parameters and the mesh pipeline, shared with bench sph
    rows = []
    for frame in frames:
        render_args = ["--particles", frame, "--radius", str(bench_sph.SUPPORT), "--mode", "sph", "--threshold",
                       str(bench_sph.THRESHOLD)]
        log(f"sph: {os.path.basename(frame)} vs splashsurf + Embree, {a.size}^2")
        with tempfile.TemporaryDirectory() as tmp:
            ours, stats = blobcast_image(a, render_args, a.size, tmp)
            cam = stats["camera"]
            camera = (cam["position"], cam["look_at"], cam["fov_y"])
            timed = [a.blobcast, "render"] + render_args + ["--width", str(a.size), "--height", str(a.size), "-o",
                                                            os.path.join(tmp, "b.png")]
            run_timed(timed)  # warm-up
            ours_t, peer_t, peer = [], [], None
            for r in range(a.runs):
                def peer_run():
                    nonlocal peer
                    peer = bench_sph.mesh_pipeline(frame, camera, a.size, a.cube, tmp)
                    peer_t.append(peer["mesh"] + peer["cast"])
                if r % 2:
                    peer_run()
                ours_t.append(run_timed(timed)[0])
                if r % 2 == 0:
                    peer_run()
            judge = judge_image(a, render_args, [frame], a.size)
        hit = peer["A"].reshape(-1).tolist()
        depth = peer["Z"].reshape(-1).tolist()
        rows.append({"scene": f"sph {os.path.basename(frame).split('_particles')[0]}", "size": a.size,
                     "judge_size": a.size, "blobcast": statistics.median(ours_t),
                     "peer_name": f"splashsurf + Embree (in-process pipeline, {peer['triangles']} triangles)",
                     "peer": statistics.median(peer_t),
                     "wrong_blobcast": wrong_pixels(judge, [v > 0.5 for v in ours["A"]], ours["Z"],
                                                    bench_sph.SUPPORT),
                     "wrong_peer": wrong_pixels(judge, hit, depth, bench_sph.SUPPORT)})
    return rows


# ---------- the venv for the sph part ----------

def in_venv_or_reexec(a):
    """Runs the rest of the script in the virtual environment holding pysplashsurf, embreex
    and numpy, making it first when it is missing."""
    try:
        import numpy  # noqa: F401
        import pysplashsurf  # noqa: F401
        import embreex  # noqa: F401
        return
    except ImportError:
        pass
    python = os.path.join(a.venv, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(a.venv) or os.environ.get("BENCH_PEERS_IN_VENV"):
        sys.exit(f"bench peers: {a.venv} lacks pysplashsurf, embreex or numpy; remove it and run again")
    if not os.path.exists(python):
        log(f"bench peers: making {a.venv} (python -m venv; pip install pysplashsurf embreex numpy)")
        subprocess.run([sys.executable, "-m", "venv", a.venv], check=True)
    probe = subprocess.run([python, "-c", "import numpy, pysplashsurf, embreex"], capture_output=True)
    if probe.returncode != 0:
        subprocess.run([python, "-m", "pip", "install", "-q", "pysplashsurf", "embreex", "numpy"], check=True)
    os.environ["BENCH_PEERS_IN_VENV"] = "1"
    os.execv(python, [python] + sys.argv)


# ---------- the report ----------

def print_table(rows, a):
    log("")
    log(f"bench peers: whole processes, median of {a.runs} (interleaved, after a warm-up); "
        f"ratio = peer / blobcast; wrong = pixels whose hit/miss differs from the judge's "
        f"(+ hits more than {DEPTH_TOLERANCE} median radii off its depth), at the judge's size")
    log("| scene | size | blobcast s | peer | peer s | ratio | target | met | wrong: blobcast | wrong: peer | judge size |")
    log("| --- | ---: | ---: | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: |")
    failures = []
    for r in rows:
        if "peer" not in r:
            met = r["blobcast"] < MILLION_TARGET_S
            log(f"| {r['scene']} | {r['size']}² | {r['blobcast']:.3f} | – | – | – | < {MILLION_TARGET_S:g} s | "
                f"{'yes' if met else 'no'} | – | – | – |")
            continue
        ratio = r["peer"] / r["blobcast"]
        target = TARGETS["sph" if r["scene"].startswith("sph") else r["scene"]]
        met = ratio >= target
        log(f"| {r['scene']} | {r['size']}² | {r['blobcast']:.3f} | {r['peer_name']} | {r['peer']:.3f} | "
            f"{ratio:.1f}× | ≥ {target:g}× | {'yes' if met else 'no'} | {wrong_text(r['wrong_blobcast'])} | "
            f"{wrong_text(r['wrong_peer'])} | {r['judge_size']}² |")
        if "extra" in r:
            log(f"| {r['scene']}: {r['extra'][0]} | {r['size']}² | {r['extra'][1]:.3f} | {r['peer_name']} | "
                f"{r['peer']:.3f} | {r['peer'] / r['extra'][1]:.1f}× | ≥ {target:g}× | "
                f"{'yes' if r['peer'] / r['extra'][1] >= target else 'no'} | – | – | – |")
        pixels = r["judge_size"] ** 2
        for who in ("blobcast", "peer"):
            w = r["wrong_" + who]
            if w["judge_hits"] == 0:
                failures.append(f"{r['scene']}: the judge sees no surface (a framing error)")
            elif w["hit_miss"] > a.check_fraction * pixels:
                failures.append(f"{r['scene']}: {who} differs from the judge on {w['hit_miss']} of {pixels} pixels")
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=5, help="timed runs of each program (default 5)")
    ap.add_argument("--size", type=int, default=512, help="image side (default 512; the 10^6 row is 384)")
    ap.add_argument("--only", default="default,dense,sph,million", help="parts to run (default all)")
    ap.add_argument("--dense-judge-size", type=int, default=256,
                    help="image side of the wrong-pixel count of a dense scene too big for the judge at --size "
                         "(nodes x pixels > 3e9: 10^5 nodes; default 256)")
    ap.add_argument("--cube", type=float, default=0.5, help="splashsurf cube size, in particle radii (default 0.5)")
    ap.add_argument("--blobcast", default=os.path.join(ROOT, "build", "bin", "blobcast"))
    ap.add_argument("--work", default=None, help="scene twins and the judge's cache (default: BLOBCAST's "
                                                 "folder/../bench_peers)")
    ap.add_argument("--venv", default=os.path.join(os.path.expanduser("~"), ".cache", "blobcast-bench", "venv"))
    ap.add_argument("--check", action="store_true",
                    help="exit 1 when a hit mask differs from the judge's on more than --check-fraction of the pixels")
    ap.add_argument("--check-fraction", type=float, default=0.005)
    ap.add_argument("--quick", action="store_true",
                    help="the test's mode: default scene only, 64^2, 1 run, --check; exit 77 without povray")
    a = ap.parse_args()
    if a.quick:
        a.only, a.size, a.runs, a.check = "default", 64, 1, True
    parts = set(a.only.split(","))
    unknown = parts - {"default", "dense", "sph", "million"}
    if unknown:
        sys.exit(f"bench peers: --only: unknown part(s) {', '.join(sorted(unknown))}")
    if a.runs < 1 or a.size < 16:
        sys.exit("bench peers: --runs must be >= 1 and --size >= 16")
    a.blobcast = os.path.abspath(a.blobcast)
    if not os.access(a.blobcast, os.X_OK):
        sys.exit(f"bench peers: no blobcast at {a.blobcast} (build it, or give --blobcast)")
    a.work = os.path.abspath(a.work or os.path.join(os.path.dirname(a.blobcast), "..", "bench_peers"))
    a.povray = shutil.which("povray")
    if not a.povray and parts & {"default", "dense"}:
        if a.quick:
            log("bench peers: skipped: no povray on PATH (scripts/install-deps.sh installs it)")
            sys.exit(SKIP)
        sys.exit("bench peers: no povray on PATH (scripts/install-deps.sh installs it), or use --only sph,million")
    if "sph" in parts and all(os.path.exists(os.path.join(SHARED, f)) for f in SPH_FRAMES):
        in_venv_or_reexec(a)
    os.makedirs(a.work, exist_ok=True)
    load = os.getloadavg()
    log(f"bench peers: {a.blobcast}; load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} on {os.cpu_count()} "
        f"cores{' (not a quiet machine: timings are noisy)' if load[0] > 0.5 * (os.cpu_count() or 1) else ''}")
    rows = []
    if "default" in parts:
        rows.append(default_scene(a))
    if "dense" in parts:
        for n in (10000, 100000):
            small = n * a.size ** 2 > JUDGE_FULL_SIZE_TERMS
            rows.append(dense_scene(a, n, min(a.size, a.dense_judge_size) if small else a.size))
    if "sph" in parts:
        rows.extend(sph_frames(a))
    if "million" in parts:
        rows.append(million(a))
    failures = print_table(rows, a)
    if a.check and failures:
        for f in failures:
            print("bench peers: check failed: " + f, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
