"""The binaries for other platforms in the FMUs of `heli dist`: win64 exports exactly the FMI
functions, and runs Task 3 under Wine (a loader built with mingw-w64) with the linux64 angles;
darwin64 is one file for x86_64 and arm64 that exports exactly the FMI functions (built, not run:
no macOS here)."""

import os
import shutil
import subprocess
import tempfile
import zipfile

import glob

import fmpy
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DIST = os.path.join(ROOT, 'dist')


def extract(fmu, member, folder):
    with zipfile.ZipFile(os.path.join(DIST, fmu)) as z:
        return z.extract(member, folder)


def guid(fmu):
    with zipfile.ZipFile(os.path.join(DIST, fmu)) as z:
        xml = z.read('modelDescription.xml').decode()
    return xml.split('guid="', 1)[1].split('"', 1)[0]


def llvm(tool):
    found = shutil.which(tool) or (sorted(glob.glob(f'/usr/lib/llvm-*/bin/{tool}')) or [None])[-1]
    assert found, f'{tool} is missing (scripts/setup.sh installs Debian\'s llvm)'
    return found


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_archive_holds_binaries_for_linux64_win64_and_darwin64(which):
    fmu = os.path.join(DIST, f'{which}.fmu')
    assert fmpy.supported_platforms(fmu) == ['darwin64', 'linux64', 'win64']
    assert fmpy.validation.validate_fmu(fmu) == []


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_darwin64_dylib_is_universal_and_exports_exactly_the_44_fmi2_functions(which, tmp_path):
    dylib = extract(f'{which}.fmu', f'binaries/darwin64/{which}.dylib', tmp_path)
    info = subprocess.run([llvm('llvm-lipo'), '-info', dylib], capture_output=True, text=True,
                          check=True).stdout
    assert info.split('are:', 1)[1].split() == ['x86_64', 'arm64'], info
    for arch in ['x86_64', 'arm64']:
        dump = subprocess.run([llvm('llvm-objdump'), '--macho', f'--arch={arch}', '--exports-trie',
                               '--dylibs-used', dylib], capture_output=True, text=True, check=True).stdout
        exports = [line.split()[-1] for line in dump.split('Exports trie:', 1)[1].strip().splitlines()]
        assert len(exports) == 44 and all(e.startswith('_fmi2') for e in exports), (arch, exports)
        # Only the system library, and the install name is the file's, not a build folder.
        used = [line.split()[0] for line in dump.split('Exports trie:', 1)[0].splitlines()[1:] if line.strip()]
        assert used[0].startswith('@rpath/') and used[1:] == ['/usr/lib/libSystem.B.dylib'], used


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_win64_dll_exports_exactly_the_44_fmi2_functions(which, tmp_path):
    dll = extract(f'{which}.fmu', f'binaries/win64/{which}.dll', tmp_path)
    dump = subprocess.run(['x86_64-w64-mingw32-objdump', '-p', dll], capture_output=True, text=True,
                          check=True).stdout
    table = dump.split('[Ordinal/Name Pointer] Table', 1)[1].split('\n\n', 1)[0]
    names = [line.split()[-1] for line in table.strip().splitlines()]
    assert len(names) == 44 and all(n.startswith('fmi2') for n in names), names


def test_the_win64_dll_runs_task3_under_wine_with_the_angles_of_linux64(tmp_path):
    src = os.path.join(ROOT, 'tests', 'win64')
    loader, stub = tmp_path / 'loader.exe', tmp_path / 'bcryptprimitives.dll'
    subprocess.run(['x86_64-w64-mingw32-gcc', '-O2', '-o', loader, f'{src}/loader.c'], check=True)
    subprocess.run(['x86_64-w64-mingw32-gcc', '-shared', '-O2', '-o', stub, f'{src}/bcryptprimitives.c',
                    '-ladvapi32'], check=True)
    dll = extract('HeliPlant.fmu', 'binaries/win64/HeliPlant.dll', tmp_path)
    shutil.copy(dll, tmp_path / 'HeliPlant.dll')
    env = dict(os.environ, WINEDEBUG='-all')
    run = subprocess.run(['wine', str(loader), 'HeliPlant.dll', guid('HeliPlant.fmu')], cwd=tmp_path,
                         env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    wine = np.array([[float(x) for x in line.split()] for line in run.stdout.splitlines()])
    assert wine.shape == (1001, 3)
    # The same scenario on the linux64 binary, through the harness.
    out = tmp_path / 'linux64'
    subprocess.run([os.path.join(ROOT, 'target', 'release', 'heli'), 'run', '--quiet', '--out', out,
                    os.path.join(ROOT, 'scenarios', 'task3_open_loop.toml')], check=True,
                   capture_output=True)
    linux = np.genfromtxt(out / 'task3_open_loop.csv', delimiter=',', names=True)
    assert np.allclose(wine[:, 0], linux['time'], atol=1e-12)
    worst = max(np.abs(wine[:, 1] - linux['plantphi_H']).max(), np.abs(wine[:, 2] - linux['plantphi_V']).max())
    assert worst < 1e-10, worst
