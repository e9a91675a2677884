"""Sweeps from Python and on Dask with FMUs that crash, abort, exit or hang: each such run is a
row that says how and in which FMI call, the interpreter and the Dask workers go on, and Ctrl-C
stops the workers at once. The misbehaving FMU is HeliController.fmu with its binary replaced by
a C stub whose fmi2DoStep obeys K_phi."""

import os
import signal
import subprocess
import sys
import textwrap
import time
import zipfile

import pytest

import heli

FUNCTIONS = ['fmi2SetupExperiment', 'fmi2EnterInitializationMode', 'fmi2ExitInitializationMode',
             'fmi2Terminate', 'fmi2GetReal', 'fmi2GetInteger', 'fmi2SetInteger', 'fmi2GetBoolean',
             'fmi2SetBoolean']

STUB = r'''
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>
static double k = 0;
const char* fmi2GetVersion(void) { return "2.0"; }
void* fmi2Instantiate(void) { return (void*)(intptr_t)1; }
void fmi2FreeInstance(void* c) { (void)c; }
int fmi2SetReal(void* c, const unsigned int* vr, size_t n, const double* v) {
    (void)c; for (size_t i = 0; i < n; i++) if (vr[i] == 20) k = v[i]; return 0; }
int fmi2DoStep(void) {
    if (k == 3) { volatile int *p = NULL; *p = 1; }
    if (k == 4) abort();
    if (k == 5) _exit(7);
    if (k == 6) for (;;) {}
    return 0; }
''' + ''.join(f'int {f}(void) {{ return 0; }}\n' for f in FUNCTIONS)


@pytest.fixture(scope='module')
def misbehaving(tmp_path_factory, controller_fmu):
    """A sweep file over K_phi = 1..7 on the stub, and its folder."""
    d = tmp_path_factory.mktemp('misbehaving')
    (d / 'stub.c').write_text(STUB)
    subprocess.run(['cc', '-shared', '-fPIC', '-O0', '-o', str(d / 'stub.so'), str(d / 'stub.c')], check=True)
    fmu = d / 'stub.fmu'
    with zipfile.ZipFile(controller_fmu) as src, zipfile.ZipFile(fmu, 'w') as dst:
        for e in src.infolist():
            if e.filename.startswith('binaries/') and not e.filename.startswith('binaries/linux64/'):
                continue
            data = (d / 'stub.so').read_bytes() if e.filename == 'binaries/linux64/HeliController.so' else src.read(e)
            dst.writestr(e.filename, data)
    (d / 's.toml').write_text(textwrap.dedent(f'''
        stop = 1.0
        step = 0.1
        record = ["c.U_R"]
        [[fmu]]
        name = "c"
        path = "{fmu}"
        [summary]
        axis = [{{ name = "u", output = "c.U_R" }}]
    '''))
    (d / 'k.toml').write_text('scenario = "s.toml"\n[[vary]]\nparameter = "c.K_phi"\n'
                              'values = [1.0, 3.0, 2.0, 4.0, 5.0, 6.0, 7.0]\n')
    return d


def _check_rows(frame):
    by_k = {row['c.K_phi']: row for _, row in frame.iterrows()}
    for k in (1.0, 2.0, 7.0):
        assert by_k[k]['status'] == 'complete', by_k[k]['message']
    assert by_k[3.0]['status'] == 'crashed'
    assert 'memory fault (SIGSEGV) during fmi2DoStep of FMU instance "c"' in by_k[3.0]['message']
    assert 'abort (SIGABRT) during fmi2DoStep' in by_k[4.0]['message']
    assert 'exited with code 7' in by_k[5.0]['message']
    assert by_k[6.0]['status'] == 'timed out'
    assert 'stopped during fmi2DoStep of FMU instance "c"' in by_k[6.0]['message']
    assert list(frame['run']) == list(range(7))


def test_a_python_sweep_gives_a_row_for_each_crash_and_the_interpreter_goes_on(misbehaving):
    tmp = misbehaving / 'tmp'
    tmp.mkdir(exist_ok=True)
    before = os.environ.get('TMPDIR')
    os.environ['TMPDIR'] = str(tmp)
    try:
        sweep = heli.Sweep(misbehaving / 'k.toml', workers=2, timeout=1.0)
        _check_rows(sweep.frame())
        # The pool goes on: the good runs again, on the workers that are left.
        assert set(sweep.frame([0, 2, 6])['status']) == {'complete'}
        del sweep
    finally:
        if before is None:
            del os.environ['TMPDIR']
        else:
            os.environ['TMPDIR'] = before
    assert os.listdir(tmp) == [], 'temporary folders left'


def test_a_dask_sweep_of_crashing_fmus_completes_its_table_without_killing_a_worker(misbehaving):
    distributed = pytest.importorskip('distributed')
    import heli.dask
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        pids = set(client.run(os.getpid).values())
        frame = heli.dask.sweep(misbehaving / 'k.toml', client, chunk=1, timeout=1.0)
        assert set(client.run(os.getpid).values()) == pids, 'a Dask worker was replaced'
    _check_rows(frame)
    statuses = dict(zip(frame['c.K_phi'], frame['status']))
    assert statuses[3.0] == statuses[4.0] == statuses[5.0] == 'crashed', statuses
    assert statuses[1.0] == statuses[2.0] == statuses[7.0] == 'complete', statuses


def _interrupted_after(call):
    """Runs `call` (Python) in a fresh interpreter that sends itself SIGINT after 1 s; how long
    until KeyboardInterrupt came [s]."""
    script = textwrap.dedent('''
        import os, signal, sys, threading, time
        import heli
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        try:
            CALL
        except KeyboardInterrupt:
            print("interrupted after", time.monotonic() - t0)
            sys.exit(0)
        sys.exit(1)
    ''').replace('CALL', call)
    r = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    return float(r.stdout.split()[-1])


def test_ctrl_c_stops_a_python_sweep_at_once_with_keyboard_interrupt(misbehaving):
    # K_phi = 6 hangs.
    seconds = _interrupted_after(f'heli.Sweep({str(misbehaving / "k.toml")!r}, workers=1).frame([5])')
    assert 1.0 <= seconds < 3.0, seconds


def test_heli_run_of_a_crashing_fmu_raises_heli_error_naming_the_call_and_the_interpreter_goes_on(misbehaving):
    scenario = misbehaving / 's.toml'
    for k, says in [(3.0, 'died of signal 11 (SIGSEGV, a memory fault): memory fault (SIGSEGV) during fmi2DoStep of FMU instance "c"'),
                    (4.0, 'died of signal 6 (SIGABRT, an abort): abort (SIGABRT) during fmi2DoStep'),
                    (5.0, 'exited with code 7')]:
        with pytest.raises(heli.HeliError) as e:
            heli.run(scenario, {'c.K_phi': k})
        assert says in str(e.value), str(e.value)
    with pytest.raises(heli.HeliError, match='did not end within timeout = 0.5 s and was stopped: stopped during fmi2DoStep'):
        heli.run(scenario, {'c.K_phi': 6.0}, timeout=0.5)
    assert heli.run(scenario, {'c.K_phi': 1.0}).end == 'complete'


def test_ctrl_c_stops_heli_run_at_once(misbehaving):
    seconds = _interrupted_after(f'heli.run({str(misbehaving / "s.toml")!r}, {{"c.K_phi": 6.0}})')
    assert 1.0 <= seconds < 3.0, seconds


def test_heli_run_peaks_within_twice_the_recording_it_returns(tmp_path, plant_fmu, controller_fmu):
    # Task 9.2 over 600 s recorded at every step: 600,001 rows of 10 numbers, 48 MB.
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    text = (root / 'scenarios' / 'task9_2_nonlinear.toml').read_text()
    text = text.replace('stop = 10.0', 'stop = 600.0').replace('output_interval = 1e-2', 'output_interval = 1e-3')
    text = text.replace('../dist/', str(root / 'dist') + '/')
    (tmp_path / 'long.toml').write_text(text)
    # Two fresh interpreters, the same but for the long run: the second's peak over the first's.
    script = textwrap.dedent('''
        import sys, heli
        heli.run(sys.argv[1]).frame()   # everything imported, one run
        size = 0
        if len(sys.argv) > 2:
            r = heli.run(sys.argv[2])
            size = 8 * (len(r.columns) + 1) * len(r.time)
        # The peak of this process since it started (ru_maxrss would carry its parent's over exec).
        peak = next(int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM:'))
        print(size, peak * 1024)
    ''')
    small = str(root / 'scenarios' / 'task9_2_nonlinear.toml')
    peaks = []
    for extra in ([], [str(tmp_path / 'long.toml')]):
        r = subprocess.run([sys.executable, '-c', script, small, *extra], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        peaks.append(tuple(map(int, r.stdout.split())))
    size, grown = peaks[1][0], peaks[1][1] - peaks[0][1]
    assert size > 40e6, size
    # The recording held (once) and what it took to get it, at the most once more (and the
    # allocator's pages).
    assert size <= grown <= 2.1 * size, (grown / size, peaks)
