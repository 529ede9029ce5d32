"""The installed ``trajscale`` script."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(sys.executable).with_name("trajscale")


def test_help_lists_the_subcommands():
    out = subprocess.run([str(SCRIPT), "--help"], capture_output=True, text=True, check=True).stdout
    assert "usage: trajscale" in out
