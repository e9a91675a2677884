"""What a user without Rust installs: scripts/release.sh's release/ (scripts/test.sh writes it
for x86_64-linux and x86_64-windows before pytest runs). The linux x86_64 wheel installs into a
fresh venv from its file, offline, with no cargo or rustc on PATH, and there the README's fmpy
example runs on heli.fmu("HeliPlant"), heli.run(heli.scenario(...)) gives `heli run`'s CSV bit
for bit, and the wheel's `heli` command writes the reference; auditwheel calls it manylinux2014.
The Windows archive holds heli.exe with the FMUs and scenarios, and runs under Wine as unpacked."""

import csv
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile

import numpy as np
import pytest

from conftest import HELI, ROOT, arm64_sysroot

RELEASE = ROOT / 'release'
WHEELHOUSE = os.environ.get('WHEELHOUSE', os.path.expanduser('~/.cache/heli-fmu/wheelhouse'))


def _one(pattern):
    found = sorted(RELEASE.glob(pattern))
    if len(found) != 1:
        pytest.fail(f'release/{pattern}: {len(found)} files; scripts/test.sh runs scripts/release.sh first')
    return found[0]


def _without_rust():
    """PATH without cargo, rustc or any Rust toolchain's folder."""
    rust = {os.path.dirname(p) for p in (shutil.which('cargo'), shutil.which('rustc')) if p}
    path = os.pathsep.join(d for d in os.environ['PATH'].split(os.pathsep)
                           if d not in rust and '.cargo' not in d and 'rustup' not in d)
    env = {k: v for k, v in os.environ.items() if not k.startswith(('CARGO', 'RUSTUP', 'VIRTUAL_ENV', 'PYTHON'))}
    env['PATH'] = path
    return env


@pytest.fixture(scope='module')
def fresh(tmp_path_factory):
    """A venv of the machine's own Python (not .venv) with the linux x86_64 wheel installed from
    its file, and numpy, pandas and fmpy from the wheelhouse scripts/setup.sh downloads."""
    wheel = _one('heli-*-cp39-abi3-manylinux2014_x86_64.manylinux_2_17_x86_64.whl')
    venv = tmp_path_factory.mktemp('fresh') / 'venv'
    env = _without_rust()
    assert shutil.which('cargo', path=env['PATH']) is None and shutil.which('rustc', path=env['PATH']) is None
    base = getattr(sys, '_base_executable', None) or sys.executable
    subprocess.run([base, '-m', 'venv', str(venv)], check=True, env=env)
    python = venv / 'bin' / 'python'
    r = subprocess.run([str(python), '-m', 'pip', 'install', '-q', '--disable-pip-version-check', '--no-index',
                        '--find-links', WHEELHOUSE, str(wheel), 'fmpy'],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    return python, env


def _python(fresh, code, cwd):
    python, env = fresh
    r = subprocess.run([str(python), '-c', code], capture_output=True, text=True, env=env, cwd=cwd)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_the_wheel_installed_without_rust_imports_its_own_copy_with_the_shipped_files(fresh, tmp_path):
    out = _python(fresh, 'import heli, os; print(heli.__file__); print(heli.fmu("HeliPlant")); '
                         'print(heli.scenario("task9_2_nonlinear")); print(heli.scenario("sweeps/task7_robustness"))',
                  tmp_path)
    package, plant, scenario, sweep = out.split('\n')[:4]
    venv = str(fresh[0].parent.parent)
    assert all(p.startswith(venv) for p in (package, plant, scenario, sweep)), out
    assert plant.endswith('heli/_data/dist/HeliPlant.fmu') and os.path.isfile(plant)
    # The shipped FMU is the release's, byte for byte.
    assert open(plant, 'rb').read() == (RELEASE / 'HeliPlant.fmu').read_bytes()


def test_a_misspelled_shipped_name_is_refused_with_the_names_there_are(fresh, tmp_path):
    out = _python(fresh, 'import heli\n'
                         'try:\n    heli.scenario("task9_2_nonlinar")\nexcept heli.HeliError as e:\n    print(e)\n'
                         'try:\n    heli.fmu("HeliPlnt")\nexcept heli.HeliError as e:\n    print(e)', tmp_path)
    assert "no scenario named 'task9_2_nonlinar'; did you mean 'task9_2_nonlinear'?" in out, out
    assert "no FMU named 'HeliPlnt'; did you mean 'HeliPlant'?" in out and 'HeliController, HeliController-fmi3, HeliPlant' in out, out


def test_the_readme_s_fmpy_example_runs_on_the_installed_fmu(fresh, tmp_path):
    readme = (ROOT / 'README.md').read_text()
    example = readme.split('## HeliPlant.fmu in fmpy', 1)[1].split('```python', 1)[1].split('```', 1)[0]
    assert "simulate_fmu('dist/HeliPlant.fmu'" in example
    code = 'import heli\n' + example.replace("'dist/HeliPlant.fmu'", 'heli.fmu("HeliPlant")') + \
        '\nprint(repr(float(result["phi_H"][-1])), repr(float(result["phi_V"][-1])))'
    phi_H, phi_V = map(float, _python(fresh, code, tmp_path).splitlines()[-1].split())
    # The same example on the repository's dist/ in this interpreter's fmpy gives the same angles.
    from fmpy import simulate_fmu
    mine = {}
    exec(example.replace("'dist/HeliPlant.fmu'", repr(str(RELEASE / 'HeliPlant.fmu'))),
         {'simulate_fmu': simulate_fmu}, mine)
    assert (phi_H, phi_V) == (float(mine['result']['phi_H'][-1]), float(mine['result']['phi_V'][-1]))
    assert abs(phi_H) < 1.1 and phi_V != 0


def test_heli_run_of_a_shipped_scenario_equals_heli_run_s_csv_bit_for_bit(fresh, tmp_path):
    r = subprocess.run([str(HELI), 'run', '--quiet', '--out', str(tmp_path), 'scenarios/task9_2_nonlinear.toml'],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / 'task9_2_nonlinear.csv') as f:
        rows = list(csv.reader(f))
    expected = np.array([[float(x) for x in row] for row in rows[1:]])
    np.save(tmp_path / 'expected.npy', expected)
    code = ('import heli, numpy as np\n'
            'r = heli.run(heli.scenario("task9_2_nonlinear"))\n'
            'got = np.column_stack([r.time] + [r[c] for c in r.columns])\n'
            f'expected = np.load({str(tmp_path / "expected.npy")!r})\n'
            f'assert ["time", *r.columns] == {rows[0]!r}, r.columns\n'
            'assert got.shape == expected.shape and np.array_equal(got, expected), abs(got - expected).max()\n'
            'print(r.end)')
    assert _python(fresh, code, tmp_path).strip() == 'complete'


def test_the_wheel_s_heli_command_writes_the_reference(fresh, tmp_path):
    python, env = fresh
    heli = python.parent / 'heli'
    scenario = _python(fresh, 'import heli; print(heli.scenario("task9_2_nonlinear"))', tmp_path).strip()
    r = subprocess.run([str(heli), 'run', '--quiet', '--out', str(tmp_path), scenario],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / 'task9_2_nonlinear.csv').read_bytes() == \
        (ROOT / 'references' / 'task9_2_nonlinear.csv').read_bytes()
    r = subprocess.run([str(heli), 'check', str(tmp_path / 'task9_2_nonlinear.csv'),
                        str(ROOT / 'references' / 'task9_2_nonlinear.csv')], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr


def test_auditwheel_finds_the_linux_wheel_manylinux2014():
    wheel = _one('heli-*-cp39-abi3-manylinux2014_x86_64.manylinux_2_17_x86_64.whl')
    auditwheel = os.path.join(os.path.dirname(sys.executable), 'auditwheel')
    r = subprocess.run([auditwheel, 'show', str(wheel)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    text = ' '.join(r.stdout.split())
    assert 'is consistent with the following platform tag: "manylinux_2_17_x86_64"' in text, r.stdout


def test_sha256sums_lists_every_file_of_the_release_with_its_digest():
    lines = (RELEASE / 'SHA256SUMS').read_text().splitlines()
    listed = {}
    for line in lines:
        digest, name = re.fullmatch(r'([0-9a-f]{64})  (\S+)', line).groups()
        listed[name] = digest
    files = sorted(p.name for p in RELEASE.iterdir() if p.name != 'SHA256SUMS')
    assert sorted(listed) == files
    for name, digest in listed.items():
        assert hashlib.sha256((RELEASE / name).read_bytes()).hexdigest() == digest, name


def test_the_linux_archive_unpacked_runs_a_shipped_scenario_to_the_reference(tmp_path):
    archive = _one('heli-*-x86_64-linux.tar.gz')
    with tarfile.open(archive) as t:
        t.extractall(tmp_path, filter='data')
    (folder,) = tmp_path.iterdir()
    assert folder.name == archive.name[:-len('.tar.gz')]
    r = subprocess.run(['./heli', 'run', '--quiet', '--out', 'out', 'scenarios/task9_2_nonlinear.toml'],
                       capture_output=True, text=True, cwd=folder, env=_without_rust())
    assert r.returncode == 0, r.stderr
    assert (folder / 'out' / 'task9_2_nonlinear.csv').read_bytes() == \
        (ROOT / 'references' / 'task9_2_nonlinear.csv').read_bytes()
    # And the static lab, from the module in its dist/.
    r = subprocess.run(['./heli', 'lab', '--static', 'site'], capture_output=True, text=True, cwd=folder,
                       env=_without_rust())
    assert r.returncode == 0, r.stderr
    assert (folder / 'site' / 'heli_lab.wasm').read_bytes() == (folder / 'dist' / 'heli_lab.wasm').read_bytes()
    assert 'python3 -m http.server -d site' in r.stderr, r.stderr


def test_the_static_lab_s_zip_is_the_page_its_worker_and_dist_s_module(tmp_path):
    archive = _one('heli-lab-static-*.zip')
    top = archive.name[:-len('.zip')]
    with zipfile.ZipFile(archive) as z:
        assert sorted(n for n in z.namelist() if not n.endswith('/')) == sorted(f'{top}/{n}' for n in
                                              ['index.html', 'app.js', 'style.css', 'worker.js', 'uPlot.iife.min.js',
                                               'uPlot.min.css', 'heli_lab.wasm'])
        assert z.read(f'{top}/heli_lab.wasm') == (ROOT / 'dist' / 'heli_lab.wasm').read_bytes()
        page = z.read(f'{top}/index.html').decode()
    # The page of the static lab: its simulation in the worker, no server's secret.
    assert '<meta name="heli-transport" content="worker">' in page and '{{' not in page
    assert '<meta name="heli-secret" content="">' in page


def test_the_windows_archive_holds_heli_exe_the_fmus_and_the_scenarios_and_runs_under_wine(tmp_path):
    archive = _one('heli-*-x86_64-windows.zip')
    with zipfile.ZipFile(archive) as z:
        names = z.namelist()
        z.extractall(tmp_path)
    top = archive.name[:-len('.zip')]
    for member in ('heli.exe', 'dist/HeliPlant.fmu', 'dist/HeliController.fmu', 'dist/HeliSignal.fmu',
                   'scenarios/task9_2_nonlinear.toml', 'README.md', 'LICENSE'):
        assert f'{top}/{member}' in names, member
    folder = tmp_path / top
    # The stub of bcryptprimitives.dll that this Wine lacks (as tests/test_windows.py does).
    subprocess.run(['x86_64-w64-mingw32-gcc', '-shared', '-O2', '-o', str(folder / 'bcryptprimitives.dll'),
                    str(ROOT / 'tests' / 'win64' / 'bcryptprimitives.c'), '-ladvapi32'], check=True)
    wine = shutil.which('wine') or shutil.which('wine64')
    assert wine, 'wine is missing (scripts/setup.sh installs it)'
    r = subprocess.run([wine, 'heli.exe', 'run', '--quiet', '--out', 'out', 'scenarios/step_phi.toml'],
                       capture_output=True, text=True, cwd=folder,
                       env={**os.environ, 'WINEDEBUG': '-all'}, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (folder / 'out' / 'step_phi.csv').read_bytes() == (ROOT / 'references' / 'step_phi.csv').read_bytes()


def _qemu(args, cwd, tmp):
    return subprocess.run(['qemu-aarch64', '-L', arm64_sysroot(), './heli', *args], capture_output=True, text=True,
                          cwd=cwd, env={**_without_rust(), 'TMPDIR': str(tmp)}, timeout=600)


@pytest.fixture(scope='module')
def aarch64(tmp_path_factory):
    """The aarch64-linux archive unpacked, with a sweep of 8 of Task 7's runs beside the shipped."""
    archive = _one('heli-*-aarch64-linux.tar.gz')
    where = tmp_path_factory.mktemp('aarch64')
    with tarfile.open(archive) as t:
        t.extractall(where, filter='data')
    folder = where / archive.name[:-len('.tar.gz')]
    sweep = (folder / 'scenarios' / 'sweeps' / 'task7_robustness.toml').read_text()
    assert 'samples = 1000\n' in sweep
    (folder / 'scenarios' / 'sweeps' / 'eight.toml').write_text(sweep.replace('samples = 1000\n', 'samples = 8\n'))
    tmp = where / 'tmp'
    tmp.mkdir()
    return folder, tmp


def test_the_aarch64_heli_runs_a_shipped_scenario_under_qemu_to_the_reference_bit_for_bit(aarch64):
    folder, tmp = aarch64
    r = _qemu(['run', '--in-process', '--quiet', '--out', 'out', 'scenarios/task9_2_nonlinear.toml'], folder, tmp)
    assert r.returncode == 0, r.stderr
    # heli for aarch64 loading the FMUs' aarch64-linux binaries gives linux64's reference.
    assert (folder / 'out' / 'task9_2_nonlinear.csv').read_bytes() == \
        (ROOT / 'references' / 'task9_2_nonlinear.csv').read_bytes()


def test_the_aarch64_heli_runs_task9_2_on_the_fmi3_fmus_under_qemu_to_the_reference_bit_for_bit(aarch64):
    folder, tmp = aarch64
    # The FMI 3.0 archives' aarch64-linux libraries, through their fmi3* functions.
    text = (folder / 'scenarios' / 'task9_2_nonlinear.toml').read_text()
    text = text.replace('HeliPlant.fmu', 'HeliPlant-fmi3.fmu').replace('HeliController.fmu', 'HeliController-fmi3.fmu')
    (folder / 'scenarios' / 'task9_2_fmi3.toml').write_text(text)
    r = _qemu(['run', '--in-process', '--quiet', '--out', 'out3', 'scenarios/task9_2_fmi3.toml'], folder, tmp)
    assert r.returncode == 0, r.stderr
    assert (folder / 'out3' / 'task9_2_fmi3.csv').read_bytes() == \
        (ROOT / 'references' / 'task9_2_nonlinear.csv').read_bytes()


def test_where_heli_cannot_start_itself_again_a_run_and_a_sweep_say_so_and_leave_nothing_behind(aarch64):
    # qemu-user without binfmt_misc: the supervised child cannot be started.
    folder, tmp = aarch64
    r = _qemu(['run', '--out', 'out2', 'scenarios/task9_2_nonlinear.toml'], folder, tmp)
    assert r.returncode == 1 and 'heli could not start itself again' in r.stderr \
        and '`heli run --in-process`' in r.stderr, r.stderr
    r = _qemu(['sweep', '--quiet', '--out', 'sweep', 'scenarios/sweeps/eight.toml'], folder, tmp)
    assert r.returncode == 1 and 'exited with status 127 before its first answer' in r.stderr \
        and '`heli sweep --threads`' in r.stderr, r.stderr
    assert not (folder / 'out2').exists() and not (folder / 'sweep' / 'eight.csv').exists()
    assert list(tmp.iterdir()) == []


def test_the_aarch64_heli_sweeps_in_threads_under_qemu_to_the_x86_64_table(aarch64, tmp_path):
    folder, tmp = aarch64
    r = _qemu(['sweep', '--threads', '--quiet', '--out', 'sweep', 'scenarios/sweeps/eight.toml'], folder, tmp)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(HELI), 'sweep', '--threads', '--quiet', '--out', str(tmp_path),
                        str(folder / 'scenarios' / 'sweeps' / 'eight.toml')], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (folder / 'sweep' / 'eight.csv').read_bytes() == (tmp_path / 'eight.csv').read_bytes()


def test_the_aarch64_wheel_s_extension_runs_task9_2_under_qemu_to_the_reference_bit_for_bit(tmp_path):
    # Debian's arm64 CPython (scripts/setup.sh unpacks it), without numpy: the extension alone,
    # loaded from the wheel, runs the wheel's scenario on the wheel's FMUs (aarch64-linux).
    wheel = _one('heli-*-cp39-abi3-manylinux2014_aarch64.manylinux_2_17_aarch64.whl')
    root = os.environ.get('ARM64_PYTHON', os.path.expanduser('~/.cache/heli-fmu/arm64-python'))
    python = os.path.join(root, 'usr', 'bin', 'python3.11')
    assert os.path.exists(python), f'{python} is missing (scripts/setup.sh unpacks it)'
    with zipfile.ZipFile(wheel) as z:
        z.extractall(tmp_path)
    libraries = ':'.join(os.path.join(root, d, 'aarch64-linux-gnu') for d in ('usr/lib', 'lib'))
    code = ('import importlib.util, platform, sys\n'
            'spec = importlib.util.spec_from_file_location("heli._native", "heli/_native.abi3.so")\n'
            'native = importlib.util.module_from_spec(spec)\n'
            'spec.loader.exec_module(native)\n'
            'columns, data, texts, end, message, summary = native.run('
            '"heli/_data/scenarios/task9_2_nonlinear.toml", None, False)\n'
            'print(platform.machine(), end, ",".join(columns), file=sys.stderr)\n'
            'sys.stdout.buffer.write(bytes(data))\n')
    r = subprocess.run(['qemu-aarch64', '-L', arm64_sysroot(), '-E', f'LD_LIBRARY_PATH={libraries}',
                        '-E', f'PYTHONHOME={root}/usr', python, '-c', code],
                       capture_output=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr.decode()
    machine, end, columns = r.stderr.decode().split()
    assert (machine, end) == ('aarch64', 'complete')
    with open(ROOT / 'references' / 'task9_2_nonlinear.csv') as f:
        rows = list(csv.reader(f))
    assert rows[0] == ['time', *columns.split(',')]
    expected = np.array([[float(x) for x in row] for row in rows[1:]])
    got = np.frombuffer(r.stdout, dtype='<f8').reshape(expected.shape)
    assert np.array_equal(got, expected), abs(got - expected).max()
