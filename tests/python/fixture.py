"""Paths the Python tests share: CTest sets GAITLAB_SOURCE_DIR and GAITLAB_BIN (tests/CMakeLists.txt);
run by hand, they default to this checkout and its build/ folder."""

import os
import pathlib

SOURCE_DIR = pathlib.Path(
    os.environ.get("GAITLAB_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
GAITLAB_BIN = pathlib.Path(os.environ.get("GAITLAB_BIN", SOURCE_DIR / "build/app/gaitlab"))
QUICKSTART = SOURCE_DIR / "experiments/quickstart.yaml"
REFERENCE_RUN = SOURCE_DIR / "assets/reference_run"
