"""Point every output flag of each command at a read-only folder; started by
``test_checks_first.py`` inside a private mount namespace (``unshare -rm``), where it
bind-mounts RO read-only over itself (root ignores permission bits, not a read-only mount).

Usage: python -m tests.bad_input.read_only_driver RO CASES.json
CASES.json maps a case id to its argv. Prints one JSON line per case: the exit code and stderr.
"""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path


def run() -> None:
    ro, cases = Path(sys.argv[1]), json.loads(Path(sys.argv[2]).read_text())
    subprocess.run(["mount", "--bind", str(ro), str(ro)], check=True)
    subprocess.run(["mount", "-o", "remount,ro,bind", str(ro)], check=True)
    from vtb.cli import main

    for name, argv in cases.items():
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(argv)
        print(json.dumps({"case": name, "rc": rc, "err": err.getvalue()}), flush=True)


if __name__ == "__main__":
    run()
