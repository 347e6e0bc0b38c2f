# The Python package against the CLI (bit-identical pixels through the one render job), its
# arrays, camera and figures, a 100-frame loop on one session, and bad inputs.
import json
import math
import os
import subprocess

import numpy as np
import pytest

import blobcast
from bench_peers import read_exr


def cloud(n=300, seed=3):
    """A blob of particles: a jittered ball, like one SPH frame."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True) * rng.uniform(0, 1, size=(n, 1)) ** (1 / 3)


def cli_exr(binary, tmp_path, args):
    exr = tmp_path / "cli.exr"
    stats = tmp_path / "cli.json"
    subprocess.run([binary, "render"] + args + ["--exr-compression", "none", "-o", str(exr),
                                                "--stats-json", str(stats)], check=True, capture_output=True)
    channels, width, height = read_exr(str(exr))
    return {k: np.array(v, dtype=np.float32).reshape(height, width) for k, v in channels.items()}, \
        json.loads(stats.read_text())


def assert_same_pixels(img, cli):
    hit = cli["A"] == 1.0
    assert hit.sum() > 0
    np.testing.assert_array_equal(img.hit, hit)
    np.testing.assert_array_equal(img.depth[hit], cli["Z"][hit])  # bit for bit
    assert np.all(np.isinf(img.depth[~hit]))
    for k, c in enumerate("RGBA"):
        np.testing.assert_array_equal(img.rgba[:, :, k], cli[c])
    np.testing.assert_array_equal(img.status, cli["status"].astype(np.uint8))


def test_version_is_the_cli_version(blobcast_binary):
    cli = subprocess.run([blobcast_binary, "--version"], check=True, capture_output=True, text=True).stdout
    assert cli == f"blobcast {blobcast.__version__}\n"


def test_devices_lists_pocl():
    devices = blobcast.devices()
    assert isinstance(devices, list) and devices
    assert any("Portable Computing Language" in d for d in devices), devices


def test_scene_file_is_bit_identical_to_the_cli(blobcast_binary, source_dir, tmp_path):
    scene = os.path.join(source_dir, "data", "default.json")
    img = blobcast.render_scene(scene)
    cli, stats = cli_exr(blobcast_binary, tmp_path, [scene])
    assert (img.height, img.width) == cli["A"].shape == (512, 512)
    assert_same_pixels(img, cli)
    assert img.stats["hits"] == stats["hits"] == int(img.hit.sum())
    assert img.camera == stats["camera"]


def test_particles_are_bit_identical_to_the_cli(blobcast_binary, tmp_path):
    points = cloud().astype(np.float32)
    xyz = tmp_path / "cloud.xyz"
    points.tofile(xyz)  # raw little-endian float32 triples
    args = ["--particles", str(xyz), "--radius", "0.3", "--mode", "sph", "--threshold", "0.6",
            "--width", "96", "--height", "80"]
    cli, stats = cli_exr(blobcast_binary, tmp_path, args)
    img = blobcast.render_particles(points, 0.3, width=96, height=80)  # defaults: sph, 0.6, cubic
    assert img.rgba.shape == (80, 96, 4) and img.rgba.dtype == np.float32
    assert img.normal.shape == (80, 96, 3) and img.depth.dtype == np.float32
    assert img.hit.dtype == np.bool_ and img.status.dtype == np.uint8
    assert_same_pixels(img, cli)
    assert img.camera == stats["camera"]
    # float64 input of the same values renders the same image
    img64 = blobcast.render_particles(points.astype(np.float64), 0.3, width=96, height=80)
    np.testing.assert_array_equal(img64.depth, img.depth)
    # a non-contiguous view is read in place, to the same result
    wide = np.zeros((len(points), 5), dtype=np.float32)
    wide[:, 1:4] = points
    np.testing.assert_array_equal(blobcast.render_particles(wide[:, 1:4], 0.3, width=96, height=80).depth,
                                  img.depth)


def test_camera_dict_and_normals():
    camera = {"position": [0, 0, 6], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 30, "width": 64, "height": 48}
    img = blobcast.render_particles(np.zeros((1, 3)), 1.0, mode="sum", kernel="poly6", threshold=0.5,
                                    camera=camera, width=64, height=48)
    assert img.camera["position"] == [0, 0, 6] and img.camera["fov_y"] == 30
    # One poly6 node: F = (1 - r^2)^3 = 0.5 on the sphere r0 = sqrt(1 - 0.5^(1/3)). The ray of
    # pixel (24, 32) leaves the camera half a (square) pixel off the axis in x and y.
    r0 = math.sqrt(1 - 0.5 ** (1 / 3))
    h = math.tan(math.radians(15)) / 48
    d = np.array([h, h, -1.0]) / math.sqrt(2 * h * h + 1)
    b = 6 * -d[2]  # the ray from (0, 0, 6): |o + t d|^2 = r0^2
    t = b - math.sqrt(b * b - (36 - r0 * r0))
    assert abs(img.depth[24, 32] - t) < 1e-4, (img.depth[24, 32], t)
    n = img.normal[img.hit]
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1, atol=1e-3)
    assert img.normal[24, 32, 2] > 0.99  # facing the camera


def test_hundred_frames_pay_start_up_once():
    base = cloud(200, seed=5)
    first = None
    hits, centre_column = [], []
    for k in range(100):
        img = blobcast.render_particles(base + [0.02 * k, 0, 0], 0.3, width=32, height=32,
                                        camera={"position": [1, 0, 6], "look_at": [1, 0, 0], "fov_y": 40})
        s = img.stats
        if first is None:
            first = s["session"]
        else:
            assert s["session"]["programs_made"] == first["programs_made"], (k, s["session"])
            assert s["session"]["jobs"] > first["jobs"]
        hits.append(int(img.hit.sum()))
        assert s["hits"] == hits[-1]
        centre_column.append(np.nonzero(img.hit)[1].mean())
    assert min(hits) > 0
    # the cloud moves 2 units right across a fixed camera: its image moves right with it
    assert centre_column[-1] > centre_column[0] + 4, (centre_column[0], centre_column[-1])
    assert all(b >= a - 0.5 for a, b in zip(centre_column, centre_column[1:]))


def test_save_png_and_exr(tmp_path):
    img = blobcast.render_particles(cloud(), 0.3, width=40, height=30)
    img.save(str(tmp_path / "a.png"))
    img.save(str(tmp_path / "a.exr"))
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "a.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01"
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]
    with pytest.raises(blobcast.Error, match="output folder"):
        img.save(str(tmp_path / "missing" / "a.png"))


def test_samples_give_fractional_coverage():
    one = blobcast.render_particles(cloud(), 0.3, width=40, height=30)
    aa = blobcast.render_particles(cloud(), 0.3, width=40, height=30, samples=4)
    assert aa.rgba.shape == (30, 40, 4) and aa.stats["samples"] == 4 and aa.stats["rays"] == 4 * 40 * 30
    alpha = aa.rgba[:, :, 3]
    assert np.any((alpha > 0) & (alpha < 1))
    assert set(np.unique(one.rgba[:, :, 3])) <= {0.0, 1.0}
    assert np.all(np.isinf(aa.depth[alpha == 0]))
    with pytest.raises(blobcast.Error, match="square"):
        blobcast.render_particles(cloud(), 0.3, width=8, height=8, samples=3)


def test_scene_dict_renders_like_the_file(source_dir):
    path = os.path.join(source_dir, "data", "default.json")
    with open(path) as f:
        doc = json.load(f)
    doc["camera"]["width"], doc["camera"]["height"] = 40, 40
    a = blobcast.render_scene(doc)
    assert a.width == 40 and a.hit.sum() > 0
    b = blobcast.render_scene(path)
    assert b.width == 512


@pytest.mark.parametrize("points, radius, kwargs, error, match", [
    (np.zeros((5, 2)), 0.1, {}, ValueError, r"\(N, 3\)"),
    (np.zeros((0, 3)), 0.1, {}, ValueError, "no points"),
    (np.array([[0, 0, 0], [np.nan, 0, 0]]), 0.1, {}, ValueError, r"points\[1\] is not finite"),
    (np.zeros((2, 3)), 0.0, {}, ValueError, "radius"),
    (np.zeros((2, 3)), -1.0, {}, ValueError, "radius"),
    (np.zeros((2, 3)), float("nan"), {}, ValueError, "radius"),
    (np.zeros((2, 3)), 0.1, {"strengths": [1.0]}, ValueError, "strengths"),
    (np.zeros((2, 3)), 0.1, {"kernel": "gauss"}, blobcast.Error, "kernel: unknown kernel 'gauss'"),
    (np.zeros((2, 3)), 0.1, {"mode": "max"}, blobcast.Error, "mode"),
    (np.zeros((2, 3)), 0.1, {"width": 0}, blobcast.Error, "camera.width"),
    (np.zeros((2, 3)), 0.1, {"threshold": -1.0}, blobcast.Error, "field.threshold"),
    (np.zeros((2, 3)), 0.1, {"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}}, blobcast.Error, "camera"),
    (np.zeros((2, 3)), 0.1, {"camera": {"fov": 30}}, blobcast.Error, "camera"),
    (np.zeros((2, 3)), 0.1, {"device": "no such device"}, blobcast.Error, "no such device"),
])
def test_bad_inputs_raise_naming_the_cause(points, radius, kwargs, error, match):
    with pytest.raises(error, match=match):
        blobcast.render_particles(points, radius, **kwargs)


def test_bad_scenes_raise_naming_the_file(tmp_path):
    with pytest.raises(blobcast.Error, match="cannot open"):
        blobcast.render_scene(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text('{"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "nodes": [[0, 0, 0, -1]]}')
    with pytest.raises(blobcast.Error, match=r"bad.json.*nodes\[0\]"):
        blobcast.render_scene(str(bad))
    with pytest.raises(blobcast.Error, match="scene dict"):
        blobcast.render_scene({"camera": {}, "nodes": [[0, 0, 0, 1]], "colour": 1})
