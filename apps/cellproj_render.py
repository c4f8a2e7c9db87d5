#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The CLI (cellprojection.render, installed as cellproj-render) run from a
checkout: the package on PYTHONPATH or installed comes first, else the one
scripts/build.sh made in build/."""
import sys
from pathlib import Path

build = Path(__file__).resolve().parents[1] / "build" / "lib" / "python3" / "dist-packages"
if build.is_dir():
    sys.path.append(str(build))
try:
    from cellprojection.render import main
except ImportError as exc:
    sys.exit(f"error: cannot import the cellprojection package ({exc}); build it with "
             f"scripts/build.sh or install it with pip install .")

if __name__ == "__main__":
    sys.exit(main())
