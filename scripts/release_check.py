"""Checks what scripts/release.sh writes, before it lands in release/.

    release_check.py binary PLATFORM FILE   the program is PLATFORM's: its format and
        architecture; on Linux no glibc symbol newer than 2.17; on macOS only the system's
        libraries, and on Apple silicon the ad-hoc signature it needs to run
    release_check.py wheel PLATFORM FILE    the wheel's tags, its extension and heli are
        PLATFORM's, and it carries the FMUs, the scenarios and the `heli` command

Exits 1 naming what is wrong. LLVM's tools (Debian's llvm, which scripts/setup.sh installs)
read every platform's binaries here."""

from __future__ import annotations

import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

# PLATFORM -> (llvm-readobj's Format, its Arch, the wheel's platform tag pattern, extension name)
PLATFORMS = {
    "x86_64-linux": ("elf64-x86-64", "x86_64", r"manylinux2014_x86_64\.manylinux_2_17_x86_64", "_native.abi3.so"),
    "aarch64-linux": ("elf64-littleaarch64", "aarch64", r"manylinux2014_aarch64\.manylinux_2_17_aarch64",
                      "_native.abi3.so"),
    "x86_64-windows": ("COFF-x86-64", "x86_64", r"win_amd64", "_native.pyd"),
    "x86_64-darwin": ("Mach-O 64-bit x86-64", "x86_64", r"macosx_\d+_\d+_x86_64", "_native.abi3.so"),
    "aarch64-darwin": ("Mach-O arm64", "aarch64", r"macosx_\d+_\d+_arm64", "_native.abi3.so"),
}
SHIPPED = ["dist/HeliPlant.fmu", "dist/HeliController.fmu", "dist/HeliSignal.fmu",
           "dist/HeliPlant-fmi3.fmu", "dist/HeliController-fmi3.fmu", "dist/HeliSignal-fmi3.fmu", "dist/heli_lab.wasm",
           "scenarios/task9_2_nonlinear.toml", "scenarios/joystick.toml", "scenarios/joystick.csv",
           "scenarios/sweeps/task7_robustness.toml"]


class Wrong(Exception):
    pass


def llvm(tool: str) -> str:
    found = shutil.which(tool) or (sorted(glob.glob(f"/usr/lib/llvm-*/bin/{tool}")) or [None])[-1]
    if not found:
        raise Wrong(f"{tool} is missing (scripts/setup.sh installs Debian's llvm)")
    return found


def output(*command: str) -> str:
    return subprocess.run(command, capture_output=True, text=True, check=True).stdout


def check_binary(platform: str, path: str) -> None:
    fmt, arch, _, _ = PLATFORMS[platform]
    headers = output(llvm("llvm-readobj"), "--file-headers", path)
    found = dict(re.findall(r"^(Format|Arch): (.*)$", headers, re.M))
    if (found.get("Format"), found.get("Arch")) != (fmt, arch):
        raise Wrong(f"{path} is {found.get('Format')} {found.get('Arch')}, not {platform}'s {fmt} {arch}")
    if platform.endswith("-linux"):
        versions = re.findall(r"GLIBC_2\.(\d+)", output(llvm("llvm-objdump"), "-T", path))
        newest = max(map(int, versions), default=0)
        if newest > 17:
            raise Wrong(f"{path} needs glibc 2.{newest}; manylinux2014 and the FMUs promise 2.17")
    if platform.endswith("-darwin"):
        dump = output(llvm("llvm-objdump"), "--macho", "--dylibs-used", "--private-headers", path)
        used = sorted(set(re.findall(r"^\s+(/\S+\.dylib) \(compatibility", dump, re.M)))
        if any(not u.startswith("/usr/lib/") for u in used):
            raise Wrong(f"{path} links libraries beyond the system's: {used}")
        if platform.startswith("aarch64") and "LC_CODE_SIGNATURE" not in dump:
            raise Wrong(f"{path} has no code signature: Apple silicon refuses to run it")


def check_wheel(platform: str, path: str) -> None:
    _, _, tag, extension = PLATFORMS[platform]
    name = os.path.basename(path)
    if not re.fullmatch(rf"heli-[\w.]+-cp39-abi3-{tag}\.whl", name):
        raise Wrong(f"{name}: not an abi3 wheel tagged for {platform} ({tag})")
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        program = "heli/_data/bin/" + ("heli.exe" if platform.endswith("windows") else "heli")
        wanted = ["heli/__init__.py", "heli/_cli.py", "heli/dask.py", f"heli/{extension}", program]
        wanted += ["heli/_data/" + s for s in SHIPPED]
        missing = [w for w in wanted if w not in names]
        if missing:
            raise Wrong(f"{name} lacks {', '.join(missing)}")
        points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
        if not re.search(r"^heli\s*=\s*heli\._cli:main$", z.read(points).decode(), re.M):
            raise Wrong(f"{name}: no `heli` command in {points}")
        if not platform.endswith("windows") and not (z.getinfo(program).external_attr >> 16) & 0o111:
            raise Wrong(f"{name}: {program} is not executable")
        with tempfile.TemporaryDirectory() as folder:
            for member in (f"heli/{extension}", program):
                check_binary(platform, z.extract(member, folder))


def main() -> int:
    if len(sys.argv) != 4 or sys.argv[1] not in ("binary", "wheel") or sys.argv[2] not in PLATFORMS:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        (check_binary if sys.argv[1] == "binary" else check_wheel)(sys.argv[2], sys.argv[3])
    except (Wrong, subprocess.CalledProcessError) as e:
        print(f"release: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
