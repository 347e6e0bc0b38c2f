"""blobcast: ray-cast implicit surfaces of radial kernels (metaballs, blobby molecules, SPH
fluids) on OpenCL, without a mesh. The same render job as the `blobcast render` command:
the same scene, camera and settings give bit-identical pixels. docs/python.md.

    import numpy as np, blobcast
    img = blobcast.render_particles(np.random.rand(1000, 3), 0.1, width=256, height=256)
    img.depth          # H x W float32, inf where the ray misses
    img.stats["hits"]  # every figure `blobcast render --stats-json` writes
    img.save("fluid.exr")
"""
from ._blobcast import Error, Image, __version__, devices, render_particles, render_scene

__all__ = ["Error", "Image", "devices", "render_particles", "render_scene"]
