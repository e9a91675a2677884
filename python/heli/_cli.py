"""The `heli` command of the Python package: the heli program a wheel carries (the same program
as a release archive's), or in a build from source the repository's target/release/heli, run
with this command's arguments."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path


def program() -> Path:
    name = "heli.exe" if os.name == "nt" else "heli"
    here = Path(__file__).resolve().parent
    bundled = here / "_data" / "bin" / name
    return bundled if bundled.is_file() else here.parent.parent / "target" / "release" / name


def main() -> None:
    exe = program()
    if not exe.is_file():
        sys.exit(f"heli: no heli program at {exe}: this installation of the Python package carries "
                 "none; in the repository, build it with `cargo build --release -p heli`")
    args = [str(exe), *sys.argv[1:]]
    if os.name != "nt":
        os.execv(args[0], args)
    # Windows has no exec: the child gets Ctrl-C itself (one console) and says how it ended.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(subprocess.call(args))
