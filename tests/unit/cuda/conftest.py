"""The CUDA backend's quick-tier tests need numba-cuda (the [gpu] extra: `pip install ".[test,gpu]"`,
as .ci/run does); without it they are skipped, with the reason."""
import pytest

pytest.importorskip("numba_cuda", reason="numba-cuda is not installed (the [gpu] extra)")
