"""heli.exe, built for x86_64-pc-windows-gnu, run under Wine on the FMUs' win64 binaries: the
shipped scenarios give linux64's references, a sweep its table, a crash and a hang are reported
and leave no temporary folder. (scripts/test.sh builds heli.exe before the tests.)"""

import csv
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from conftest import HELI, ROOT

HELI_EXE = ROOT / 'target' / 'x86_64-pc-windows-gnu' / 'release' / 'heli.exe'
WINE_TEMP = os.path.expanduser('~/.wine/drive_c/users/root/Temp')


@pytest.fixture(scope='module')
def heli_exe(tmp_path_factory):
    """heli.exe with the stub bcryptprimitives.dll that this Wine lacks (docs: platforms)."""
    if not HELI_EXE.exists():
        pytest.fail(f'{HELI_EXE} is missing: cargo zigbuild --release --target x86_64-pc-windows-gnu -p heli')
    d = tmp_path_factory.mktemp('win')
    shutil.copy(HELI_EXE, d / 'heli.exe')
    subprocess.run(['x86_64-w64-mingw32-gcc', '-shared', '-O2', '-o', str(d / 'bcryptprimitives.dll'),
                    str(ROOT / 'tests' / 'win64' / 'bcryptprimitives.c'), '-ladvapi32'], check=True)
    return d / 'heli.exe'


def wine(exe, *args, timeout=600):
    env = dict(os.environ, WINEDEBUG='-all')
    return subprocess.run(['wine', str(exe), *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=timeout, cwd=ROOT)


def _temp_folders():
    return sorted(os.listdir(WINE_TEMP)) if os.path.isdir(WINE_TEMP) else []


@pytest.mark.parametrize('name', sorted(p.stem for p in (ROOT / 'scenarios').glob('*.toml')))
def test_every_shipped_scenario_under_wine_gives_linux64_s_reference_bit_for_bit(heli_exe, tmp_path, name,
                                                                                 plant_fmu, controller_fmu):
    r = wine(heli_exe, 'run', '--quiet', '--out', tmp_path, ROOT / 'scenarios' / f'{name}.toml')
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / f'{name}.csv').read_text().splitlines(keepends=True)
    if name == 'joystick':   # its reference keeps every tenth row
        rows = rows[:1] + rows[1::10]
    assert ''.join(rows) == (ROOT / 'references' / f'{name}.csv').read_text()
    check = wine(heli_exe, 'check', tmp_path / f'{name}.csv', ROOT / 'references' / f'{name}.csv')
    assert check.returncode == 0 and 'agree' in check.stdout, check.stdout + check.stderr


def test_the_fmi3_fmus_x86_64_windows_libraries_run_task9_2_under_wine_to_the_reference(heli_exe, tmp_path,
                                                                                        plant_fmu, controller_fmu):
    # The FMI 3.0 archives' x86_64-windows libraries, through their fmi3* functions.
    text = (ROOT / 'scenarios' / 'task9_2_nonlinear.toml').read_text()
    for model in ['HeliPlant', 'HeliController']:
        text = text.replace(f'../dist/{model}.fmu', str(ROOT / 'dist' / f'{model}-fmi3.fmu'))
    assert text.count('-fmi3.fmu') == 2
    (tmp_path / 'task9_2_nonlinear.toml').write_text(text)
    r = wine(heli_exe, 'run', '--quiet', '--out', tmp_path / 'out', tmp_path / 'task9_2_nonlinear.toml')
    assert r.returncode == 0, r.stderr
    assert (tmp_path / 'out' / 'task9_2_nonlinear.csv').read_text() == \
        (ROOT / 'references' / 'task9_2_nonlinear.csv').read_text()


def test_the_task7_sweep_under_wine_gives_linux64_s_table_within_2e_12(heli_exe, tmp_path, plant_fmu,
                                                                       controller_fmu):
    sweep = ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml'
    r = wine(heli_exe, 'sweep', '--quiet', '--workers', '2', '--out', tmp_path / 'win', sweep)
    assert r.returncode == 0, r.stderr
    subprocess.run([str(HELI), 'sweep', '--quiet', '--workers', '2', '--out', str(tmp_path / 'linux'), str(sweep)],
                   check=True, capture_output=True)
    win = list(csv.reader(open(tmp_path / 'win' / 'task7_robustness.csv')))
    linux = list(csv.reader(open(tmp_path / 'linux' / 'task7_robustness.csv')))
    assert win[0] == linux[0] and len(win) == len(linux) == 1001
    worst = 0.0
    for a, b in zip(win[1:], linux[1:]):
        for x, y in zip(a, b):
            if x != y:   # the drawn values and statuses are equal; figures may differ in the last bits
                worst = max(worst, abs(float(x) - float(y)) / max(abs(float(y)), 1e-300))
    # Windows' libm rounds a few transcendental results differently from glibc's.
    assert worst < 2e-12, worst


def test_a_crashing_and_a_hanging_fmu_dll_are_reported_under_wine_and_leave_no_folder(heli_exe, tmp_path,
                                                                                      controller_fmu):
    sys.path.insert(0, str(ROOT / 'tests'))
    from test_supervised import STUB
    (tmp_path / 'stub.c').write_text(STUB)
    subprocess.run(['x86_64-w64-mingw32-gcc', '-shared', '-O0', '-o', str(tmp_path / 'stub.dll'),
                    str(tmp_path / 'stub.c')], check=True)
    with zipfile.ZipFile(controller_fmu) as src, zipfile.ZipFile(tmp_path / 'stub.fmu', 'w') as dst:
        for e in src.infolist():
            if e.filename.startswith('binaries/') and not e.filename.startswith('binaries/win64/'):
                continue
            data = (tmp_path / 'stub.dll').read_bytes() if e.filename == 'binaries/win64/HeliController.dll' \
                else src.read(e)
            dst.writestr(e.filename, data)
    before = _temp_folders()
    for k, extra, says in [(3.0, [], 'the run died of an access violation (exception 0xC0000005)'),
                           (6.0, ['--timeout', '2'], 'did not end within --timeout 2 s')]:
        (tmp_path / 's.toml').write_text(f'stop = 1.0\nstep = 0.1\nrecord = ["c.U_R"]\n[[fmu]]\nname = "c"\n'
                                         f'path = "stub.fmu"\nparameters = {{ K_phi = {k} }}\n')
        r = wine(heli_exe, 'run', '--quiet', *extra, '--out', tmp_path / 'out', tmp_path / 's.toml', timeout=120)
        assert r.returncode == 1 and says in r.stderr, r.stderr
        if k == 3.0:
            assert 'memory fault (SIGSEGV) during fmi2DoStep of FMU instance "c"' in r.stderr, r.stderr
    assert _temp_folders() == before, 'temporary folders left'


def test_heli_lab_under_wine_flies_task_9_2_in_chromium(heli_exe, plant_fmu, controller_fmu):
    import re
    import shutil as sh
    sync_api = pytest.importorskip('playwright.sync_api')
    chromium = sh.which('chromium') or sh.which('chromium-browser')
    before = _temp_folders()
    server = subprocess.Popen(['wine', str(heli_exe), 'lab', '--port', '0', '--dist', str(ROOT / 'dist')],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=dict(os.environ, WINEDEBUG='-all'), cwd=ROOT)
    try:
        url = re.search(r'http://127\.0\.0\.1:\d+/', server.stdout.readline()).group(0)
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=['--no-sandbox'])
            page = browser.new_page(viewport={'width': 1200, 'height': 860})
            page.goto(url)
            page.wait_for_function('status !== null')
            page.click('#page-settings')
            page.fill('#start-angle', '10')
            page.click('#apply-start')
            page.click('#page-controller')
            page.click('#load-design')
            page.wait_for_function("status.parameters.find(p => p[0] === 'K_phi')[1] > 0")
            page.click('#page-run')
            page.click('#automatic')
            page.click('#start')
            page.wait_for_function('status.running && status.t > 6.0', timeout=30000)
            s = page.evaluate('status')
            browser.close()
        # Task 9.2 from 10 deg: settled, no trip, in real time.
        assert abs(s['now']['phi']) < 1e-3 and abs(s['now']['psi']) < 2e-3, s['now']
        assert s['tripped'] == [False, False]
        assert 0.8 < s['real_time_factor'] < 1.2, s['real_time_factor']
    finally:
        server.kill()
        server.wait(timeout=10)
        # Killed, the lab could not remove its FMUs' extraction folders (Ctrl-C would have).
        for name in set(_temp_folders()) - set(before):
            path = os.path.join(WINE_TEMP, name)
            sh.rmtree(path, ignore_errors=True) if os.path.isdir(path) else os.remove(path)
