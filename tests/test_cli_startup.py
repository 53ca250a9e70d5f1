"""Building the ``vtb`` parser (``vtb --help``, ``vtb CMD --help``, argparse errors) loads none
of the heavy libraries: they load inside the commands, after their input is checked."""

import subprocess
import sys

HEAVY = ("torch", "numba", "lerobot", "rerun", "ray", "pinocchio")

_PROBE = (
    "import sys, vtb.cli; vtb.cli.build_parser(); "
    f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
)


def test_building_the_parser_imports_no_heavy_library() -> None:
    # a fresh interpreter: this test process has most of them loaded already
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


def test_the_probe_sees_a_heavy_import() -> None:
    # the check above can fail: the same probe, after one heavy import, names it
    probe = _PROBE.replace("vtb.cli.build_parser(); ", "vtb.cli.build_parser(); import pinocchio; ")
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "['pinocchio']"
