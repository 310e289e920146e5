"""The Python training example runs end to end (docs/python.md). It needs torch from Debian's
python3-torch (`bash scripts/setup.sh python`), which the default setup does not install."""
import os
import re
import subprocess
import sys

import pytest

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "examples", "train_sac.py")


def test_the_training_example_trains_and_compares_with_fcfs():
    pytest.importorskip("torch")
    out = subprocess.run([sys.executable, EXAMPLE, "--episodes", "3", "--steps", "100",
                          "--warmup", "100", "--eval-seeds", "1"],
                         check=True, capture_output=True, text=True, env=os.environ).stdout
    assert len(re.findall(r"^episode +\d+: return", out, re.M)) == 3
    rows = dict(re.findall(r"^ *(python-sac|fcfs): delay +([0-9.]+) s", out, re.M))
    assert set(rows) == {"python-sac", "fcfs"} and float(rows["fcfs"]) > 0
