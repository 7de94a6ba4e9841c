"""The CUDA backend: numba.cuda kernels behind the driver's backend protocol (docs/gpu.md).

Importing this package imports numba.cuda (the [gpu] extra, numba-cuda); the CPU backend never
does. ``state.CUDAState`` is the backend state; ``cells``, ``update``, ``fluid``, ``structure``
hold the kernels, ``_cuda`` the shared settings.
"""
