"""The CUDA backend's quick-tier tests need numba-cuda (the [gpu] extra: `pip install ".[test,gpu]"`,
as .ci/run does); without it they are not collected (test_gpu_extra.py says so as a skip)."""
import importlib.util

collect_ignore_glob = [] if importlib.util.find_spec("numba_cuda") else ["test_*_ptx.py", "test_simulator_suite.py"]
