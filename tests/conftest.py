import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))  # tools/replay_check.py


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
