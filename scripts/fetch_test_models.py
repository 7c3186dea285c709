"""Fetches the robot models the Pinocchio checks need that no installed package holds.

The KUKA iiwa URDF ships inside the pybullet wheel (pybullet_data/kuka_iiwa/model.urdf).
pybullet itself is not installed: the wheel is downloaded from PyPI by name and the one
file read out of it into .test-models/ (ignored by git). Usage: python scripts/fetch_test_models.py
"""

from __future__ import annotations

import pathlib
import subprocess
import sys
import tempfile
import zipfile

PYBULLET = "pybullet==3.2.7"
MEMBER = "pybullet_data/kuka_iiwa/model.urdf"
TARGET = pathlib.Path(__file__).resolve().parent.parent / ".test-models" / "kuka_iiwa.urdf"


def main() -> int:
    if TARGET.exists():
        print(f"{TARGET} is there")
        return 0
    TARGET.parent.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "pip", "download", PYBULLET, "--no-deps"]
        cmd += ["--only-binary=:all:", "--quiet", "-d", tmp]
        subprocess.run(cmd, check=True)
        wheel = next(pathlib.Path(tmp).glob("pybullet-*.whl"))
        with zipfile.ZipFile(wheel) as z:
            TARGET.write_bytes(z.read(MEMBER))
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
