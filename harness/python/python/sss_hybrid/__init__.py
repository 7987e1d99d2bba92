"""sss_hybrid: the hybrid Monte Carlo subsurface-scattering method of Li, Pellacini and
Torrance (EGSR 2005) from Python.

The same estimators as the ``sss`` command line, and the same bits for the same inputs
and seed on every platform and thread count:

* ``slab``: E1, R(r) of a semi-infinite medium under a pencil beam (``sss slab``);
* ``render``: a TOML scene to an H x W x 3 float32 image (``sss render``);
* ``Medium``, ``Dipole``, ``DipolePair``, ``fresnel_*``, ``hg_*``: the kernel's closed
  forms over floats and NumPy arrays;
* ``slab_shard`` and ``merge``: cluster runs (``sss slab --shard``, ``sss merge``);
* ``read_exr``: the images ``sss render`` writes.

See the package README for examples.
"""

from ._native import (
    CHUNK_PHOTONS,
    PASS_SPP,
    Dipole,
    DipolePair,
    Medium,
    RenderResult,
    SlabResult,
    __version__,
    diffuse_fresnel_reflectance,
    fresnel_reflectance,
    fresnel_transmittance,
    hg_cdf,
    hg_eval,
    hg_pdf,
    hg_sample,
    hg_sample_cos,
    merge,
    read_exr,
    render,
    slab,
    slab_shard,
)

__all__ = [
    "CHUNK_PHOTONS",
    "PASS_SPP",
    "Dipole",
    "DipolePair",
    "Medium",
    "RenderResult",
    "SlabResult",
    "__version__",
    "diffuse_fresnel_reflectance",
    "fresnel_reflectance",
    "fresnel_transmittance",
    "hg_cdf",
    "hg_eval",
    "hg_pdf",
    "hg_sample",
    "hg_sample_cos",
    "merge",
    "read_exr",
    "render",
    "slab",
    "slab_shard",
]
