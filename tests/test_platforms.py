"""The binaries for other platforms in the FMUs of `heli dist`, in the folders of FMI 2.0.4
(section 2.3): win64 exports exactly the FMI functions and runs Task 3 under Wine (a loader built
with mingw-w64) with the linux64 angles; aarch64-linux does the same, and the Task 9.2 closed loop,
under qemu-user (a loader built with zig); darwin64 holds the x86_64 and aarch64-darwin the arm64
library, each exporting exactly the FMI functions (built, not run: no macOS here). Each FMU's
documentation lists the folders it carries."""

import os
import shutil
import subprocess
import tempfile
import zipfile

import glob
import re

import fmpy
import fmpy.validation
import numpy as np
import pytest

from conftest import arm64_sysroot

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


PLATFORMS = ['aarch64-darwin', 'aarch64-linux', 'darwin64', 'linux64', 'win64']
# One library serves an FMU's FMI 2.0 and FMI 3.0 archives: it exports both C APIs.
N_FMI2, N_FMI3 = 44, 75


def exports_both_apis(names):
    """The 44 fmi2* and the 75 fmi3* functions, nothing else (names with or without Mach-O's _)."""
    bare = [n.lstrip('_') for n in names]
    return (len(bare) == N_FMI2 + N_FMI3 and sum(n.startswith('fmi2') for n in bare) == N_FMI2
            and sum(n.startswith('fmi3') for n in bare) == N_FMI3)


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_archive_holds_binaries_for_the_five_platforms_in_the_standard_s_folders(which):
    fmu = os.path.join(DIST, f'{which}.fmu')
    # fmpy 0.3.32 names FMI 2 platforms by its own three words: both darwin folders are its
    # darwin64, and it knows no aarch64-linux (nor does its FMI 2 loader look there).
    assert fmpy.supported_platforms(fmu) == ['darwin64', 'linux64', 'win64']
    assert fmpy.validation.validate_fmu(fmu) == []
    with zipfile.ZipFile(fmu) as z:
        folders = sorted({n.split('/')[1] for n in z.namelist() if n.startswith('binaries/') and n.count('/') == 2})
        page = z.read('documentation/index.html').decode()
    assert folders == PLATFORMS
    # The documentation names exactly the folders the archive has.
    assert sorted(set(re.findall(r'<code>binaries/([\w-]+)</code>', page))) == PLATFORMS, page
    assert '{{' not in page
    # Each folder's line says how it is tested here: what runs under an emulator, what is only built.
    tested = dict(re.findall(r'<li><code>binaries/([\w-]+)</code>: [^<]*Tested: ([^<]*)</li>', page))
    assert sorted(tested) == PLATFORMS, page
    assert 'qemu-user' in tested['aarch64-linux'] and 'Wine' in tested['win64']
    assert all('not run' in tested[f] for f in ('darwin64', 'aarch64-darwin'))


FMI3_TWINS = {'x86_64-linux': 'linux64', 'aarch64-linux': 'aarch64-linux', 'x86_64-windows': 'win64',
              'aarch64-darwin': 'aarch64-darwin'}


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_fmi3_archive_holds_the_fmi2_archives_libraries_under_the_five_platform_tuples(which, tmp_path):
    fmu3 = os.path.join(DIST, f'{which}-fmi3.fmu')
    with zipfile.ZipFile(fmu3) as z3, zipfile.ZipFile(os.path.join(DIST, f'{which}.fmu')) as z2:
        folders = sorted({n.split('/')[1] for n in z3.namelist() if n.startswith('binaries/') and n.count('/') == 2})
        assert folders == sorted([*FMI3_TWINS, 'x86_64-darwin'])
        ext = {'x86_64-windows': 'dll', 'win64': 'dll', 'x86_64-darwin': 'dylib', 'aarch64-darwin': 'dylib'}
        for tuple_, twin in FMI3_TWINS.items():
            assert z3.read(f'binaries/{tuple_}/{which}.{ext.get(tuple_, "so")}') == \
                z2.read(f'binaries/{twin}/{which}.{ext.get(twin, "so")}'), tuple_
        page = z3.read('documentation/index.html').decode()
        intel = tmp_path / f'{which}.dylib'
        intel.write_bytes(z3.read(f'binaries/x86_64-darwin/{which}.dylib'))
    # FMI 3.0's x86_64-darwin is the Intel library alone; FMI 2.0's darwin64 is universal.
    archs = subprocess.run([llvm('llvm-lipo'), '-archs', intel], capture_output=True, text=True, check=True)
    assert archs.stdout.split() == ['x86_64']
    tested = dict(re.findall(r'<li><code>binaries/([\w-]+)</code>: [^<]*Tested: ([^<]*)</li>', page))
    assert sorted(tested) == folders, page
    assert tested['x86_64-linux'].startswith('run by every test')
    assert 'Wine' in tested['x86_64-windows'] and 'not run' in tested['x86_64-darwin']


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
@pytest.mark.parametrize('folder, arch', [('darwin64', 'x86_64'), ('darwin64', 'arm64'),
                                         ('aarch64-darwin', 'arm64')])
def test_each_darwin_folder_holds_its_architectures_exporting_exactly_the_fmi2_and_fmi3_functions(which, folder, arch,
                                                                                                 tmp_path):
    dylib = extract(f'{which}.fmu', f'binaries/{folder}/{which}.dylib', tmp_path)
    # darwin64 is one universal file of both (fmpy loads darwin64 on any Mac); aarch64-darwin,
    # the standard's folder for Apple silicon, holds the arm64 library alone.
    info = subprocess.run([llvm('llvm-lipo'), '-archs', dylib], capture_output=True, text=True,
                          check=True).stdout.split()
    assert info == (['x86_64', 'arm64'] if folder == 'darwin64' else ['arm64']), info
    dump = subprocess.run([llvm('llvm-objdump'), '--macho', f'--arch={arch}', '--exports-trie', '--dylibs-used',
                           dylib], capture_output=True, text=True, check=True).stdout
    exports = [line.split()[-1] for line in dump.split('Exports trie:', 1)[1].strip().splitlines()]
    assert exports_both_apis(exports) and all(e.startswith('_fmi') for e in exports), exports
    # Only the system library, and the install name is the file's, not a build folder.
    used = [line.split()[0] for line in dump.split('Exports trie:', 1)[0].splitlines()[1:] if line.strip()]
    assert used[0].startswith('@rpath/') and used[1:] == ['/usr/lib/libSystem.B.dylib'], used
    # Apple silicon runs signed code only: the arm64 library carries the linker's ad-hoc signature.
    if arch == 'arm64':
        headers = subprocess.run([llvm('llvm-objdump'), '--macho', f'--arch={arch}', '--private-headers', dylib],
                                 capture_output=True, text=True, check=True).stdout
        assert 'LC_CODE_SIGNATURE' in headers


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_aarch64_linux_library_needs_glibc_2_17_and_exports_exactly_the_fmi2_and_fmi3_functions(which, tmp_path):
    so = extract(f'{which}.fmu', f'binaries/aarch64-linux/{which}.so', tmp_path)
    assert 'ARM aarch64' in subprocess.run(['file', '-b', so], capture_output=True, text=True).stdout
    symbols = subprocess.run([llvm('llvm-nm'), '-D', '--defined-only', so], capture_output=True, text=True,
                             check=True).stdout.split('\n')
    names = [line.split()[-1] for line in symbols if line.strip()]
    assert exports_both_apis(names), names
    needed = subprocess.run([llvm('llvm-readelf'), '--version-info', so], capture_output=True, text=True,
                            check=True).stdout
    versions = {tuple(int(x) for x in v.split('.')) for v in re.findall(r'GLIBC_(\d+\.\d+(?:\.\d+)?)', needed)}
    assert versions and max(versions) <= (2, 17), sorted(versions)


def aarch64_loader(tmp_path):
    """tests/loader/loader.c for aarch64 Linux, built with zig's cc (from cargo-zigbuild's tools)."""
    zig = shutil.which('python-zig') or shutil.which('zig')
    assert zig, 'zig is missing (scripts/setup.sh installs it from PyPI)'
    loader = tmp_path / 'loader'
    subprocess.run([zig, 'cc', '-target', 'aarch64-linux-gnu.2.17', '-O2', '-o', str(loader),
                         os.path.join(ROOT, 'tests', 'loader', 'loader.c')], check=True, cwd=tmp_path)
    return loader


def qemu(loader, *args, cwd):
    run = subprocess.run(['qemu-aarch64', '-L', arm64_sysroot(), str(loader), *map(str, args)], cwd=cwd,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return np.array([[float(x) for x in line.split()] for line in run.stdout.splitlines()])


def value_references(fmu, names):
    md = fmpy.read_model_description(os.path.join(DIST, fmu))
    by = {v.name: v.valueReference for v in md.modelVariables}
    return [by[n] for n in names]


def test_the_aarch64_linux_binaries_run_task3_and_the_task9_2_loop_under_qemu_as_linux64_does(tmp_path):
    loader = aarch64_loader(tmp_path)
    plant = extract('HeliPlant.fmu', 'binaries/aarch64-linux/HeliPlant.so', tmp_path / 'plant')
    controller = extract('HeliController.fmu', 'binaries/aarch64-linux/HeliController.so', tmp_path / 'ctrl')
    task3 = qemu(loader, 'task3', plant, guid('HeliPlant.fmu'),
                 *value_references('HeliPlant.fmu', ['U_R', 'U_S', 'phi_H', 'phi_V']), cwd=tmp_path)
    loop = qemu(loader, 'task9_2', plant, guid('HeliPlant.fmu'), controller, guid('HeliController.fmu'),
                *value_references('HeliPlant.fmu', ['U_R', 'U_S', 'y_H', 'y_V', 'phi_H', 'phi_V', 'phistart_H']),
                *value_references('HeliController.fmu', ['y_H', 'y_V', 'U_R', 'U_S']),
                repr(float(np.deg2rad(10.0))), cwd=tmp_path)
    # The linux64 references of the same scenarios (the harness's runs of linux64's binaries).
    for got, name, columns in [(task3, 'task3_open_loop', ['plantphi_H', 'plantphi_V']),
                               (loop, 'task9_2_nonlinear', ['plantphi_H', 'plantphi_V', 'controllerU_R',
                                                            'controllerU_S'])]:
        ref = np.genfromtxt(os.path.join(ROOT, 'references', f'{name}.csv'), delimiter=',', names=True)
        assert got.shape == (len(ref), len(columns) + 1)
        assert np.allclose(got[:, 0], ref['time'], atol=1e-12, rtol=0)
        for i, c in enumerate(columns):
            worst = np.abs(got[:, i + 1] - ref[c]).max()
            assert worst <= 1e-12, (name, c, worst)


@pytest.mark.parametrize('which', ['HeliPlant', 'HeliController', 'HeliSignal'])
def test_the_win64_dll_exports_exactly_the_fmi2_and_fmi3_functions(which, tmp_path):
    dll = extract(f'{which}.fmu', f'binaries/win64/{which}.dll', tmp_path)
    dump = subprocess.run(['x86_64-w64-mingw32-objdump', '-p', dll], capture_output=True, text=True,
                          check=True).stdout
    table = dump.split('[Ordinal/Name Pointer] Table', 1)[1].split('\n\n', 1)[0]
    names = [line.split()[-1] for line in table.strip().splitlines()]
    assert exports_both_apis(names), names


def test_the_win64_dll_runs_task3_under_wine_with_the_angles_of_linux64(tmp_path):
    loader, stub = tmp_path / 'loader.exe', tmp_path / 'bcryptprimitives.dll'
    subprocess.run(['x86_64-w64-mingw32-gcc', '-O2', '-o', loader, os.path.join(ROOT, 'tests', 'loader', 'loader.c')],
                   check=True)
    subprocess.run(['x86_64-w64-mingw32-gcc', '-shared', '-O2', '-o', stub,
                    os.path.join(ROOT, 'tests', 'win64', 'bcryptprimitives.c'), '-ladvapi32'], check=True)
    dll = extract('HeliPlant.fmu', 'binaries/win64/HeliPlant.dll', tmp_path)
    shutil.copy(dll, tmp_path / 'HeliPlant.dll')
    env = dict(os.environ, WINEDEBUG='-all')
    vrs = [str(v) for v in value_references('HeliPlant.fmu', ['U_R', 'U_S', 'phi_H', 'phi_V'])]
    run = subprocess.run(['wine', str(loader), 'task3', 'HeliPlant.dll', guid('HeliPlant.fmu'), *vrs], cwd=tmp_path,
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
