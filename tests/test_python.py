"""The Python package (python/, PyO3): heli.run and heli.sweep give what the heli command
writes, bit for bit, with heli's errors as heli.HeliError; heli.dask runs the same sweep on a
LocalCluster of two worker processes, each loading the FMUs once, and its table is heli
sweep's, byte for byte."""

import csv
import io
import json
import subprocess

import numpy as np
import pandas as pd
import pytest

import heli
import heli.dask
from conftest import HELI, ROOT

BASE = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'
TASK7 = ROOT / 'scenarios' / 'sweeps' / 'task7_robustness.toml'


def _heli(*args):
    return subprocess.run([str(HELI), *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope='module')
def task7_table(tmp_path_factory, plant_fmu, controller_fmu):
    """heli sweep's table of the Task 7 robustness sweep, as bytes."""
    out = tmp_path_factory.mktemp('task7')
    r = _heli('sweep', '--quiet', '--out', out, TASK7)
    assert r.returncode == 0, r.stderr
    return (out / 'task7_robustness.csv').read_bytes()


def _read_table(text):
    return pd.read_csv(io.StringIO(text), keep_default_na=False,
                       na_values={c: [''] for c in text.splitlines()[0].split(',')
                                  if c not in ('status', 'message')})


def test_run_returns_the_recording_and_summary_heli_run_writes_bit_for_bit(tmp_path, plant_fmu, controller_fmu):
    r = _heli('run', '--quiet', '--json', '--out', tmp_path, BASE)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / 'task9_2_nonlinear.csv') as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array([[float(x) for x in row] for row in rows[1:]])
    result = heli.run(BASE)
    assert result.end == 'complete' and result.message == ''
    assert ['time', *result.columns] == header
    assert np.array_equal(result.time, values[:, 0])
    for j, name in enumerate(result.columns):
        assert np.array_equal(result[name], values[:, j + 1]), name
    assert result.summary == json.loads(r.stdout)
    frame = result.frame()
    assert list(frame.columns) == header and np.array_equal(frame.to_numpy(), values)


def test_parameters_replace_the_scenario_s_own_as_a_scenario_file_would(tmp_path, plant_fmu, controller_fmu):
    k, m = 1.15 * 12.0, 0.93
    dist = str(ROOT / 'dist')
    text = BASE.read_text().replace('../dist/', dist + '/')
    text = text.replace('parameters = { phistart_H = 0.17453292519943295 }',
                        f'parameters = {{ phistart_H = 0.17453292519943295, m_G = {m!r} }}')
    text = text.replace(f'path = "{dist}/HeliController.fmu"',
                        f'path = "{dist}/HeliController.fmu"\nparameters = {{ K_phi = {k!r} }}')
    path = tmp_path / 'varied.toml'
    path.write_text(text)
    alone = json.loads(_heli('run', '--quiet', '--json', '--out', tmp_path, path).stdout)
    varied = heli.run(BASE, {'plant.m_G': m, 'controller.K_phi': k})
    assert varied.summary == alone
    assert varied.summary != heli.run(BASE).summary


def test_errors_are_heli_errors_with_heli_s_messages(plant_fmu, controller_fmu):
    cases = [
        ({'nope.x': 1.0}, 'parameter "nope.x": the scenario has no instance "nope"'),
        ({'plant.nope': 1.0}, '[[fmu]] "plant": HeliPlant has no variable "nope"'),
        ({'plant.m_H': [1.0]}, 'parameter "plant.m_H": [1.0] is not a bool, int, float or str'),
        ({'plant.phistart_H': float('nan')},
         'fmi2SetReal: phistart_H = NaN is not allowed; allowed values are finite numbers'),
        ({'plant.phistart_H': 'ten degrees'}, 'phistart_H'),
    ]
    for parameters, message in cases:
        with pytest.raises(heli.HeliError) as e:
            heli.run(BASE, parameters)
        assert message in str(e.value), (parameters, str(e.value))
        assert not hasattr(e.value, 'partial')
    with pytest.raises(heli.HeliError, match='no_such.toml: cannot read'):
        heli.run(ROOT / 'scenarios' / 'no_such.toml')
    with pytest.raises(heli.HeliError, match='no_such.toml: cannot read'):
        heli.Sweep(ROOT / 'scenarios' / 'no_such.toml')


def test_a_run_an_fmu_discards_raises_with_what_was_computed(plant_fmu, controller_fmu):
    # An inertia of 1e-12 kg m^2 makes the pitch axis so stiff that the plant gives up its
    # first step: fmi2Discard, with the plant's own message, and no earlier run's lines.
    with pytest.raises(heli.HeliError) as e:
        heli.run(BASE, {'plant.theta_H': 1e-12})
    message = str(e.value)
    assert 'plant: fmi2DoStep returned fmi2Discard' in message and 'integrator steps' in message
    assert message.count('[plant]') == 1, message
    assert e.value.partial.end == 'discarded' and len(e.value.partial.time) == 1


def test_a_sweep_s_frame_and_table_are_heli_sweep_s(task7_table):
    sweep = heli.Sweep(TASK7, workers=2)
    assert sweep.runs == 1000 and sweep.builds == 0
    text, frame = sweep.rows(range(0, 400))
    rest = sweep.table(range(400, 1000))
    assert sweep.header + text + rest[len(sweep.header):] == task7_table.decode()
    assert 1 <= sweep.builds <= 2, 'each worker builds once, for both calls'
    expected = _read_table(task7_table.decode())
    assert list(frame.columns) == sweep.columns == list(expected.columns)
    pd.testing.assert_frame_equal(frame, expected.iloc[:400], check_exact=True)
    whole = heli.sweep(TASK7)
    pd.testing.assert_frame_equal(whole, expected, check_exact=True)
    assert whole['converged'].dtype == bool and whole['converged'].sum() == 990
    # Resting is not meeting the specification: 33 runs meet it on phi, 22 on psi (heli sweep's figures).
    assert whole['phi.meets_spec'].dtype == bool and whole['phi.meets_spec'].sum() == 33
    assert whole['psi.meets_spec'].sum() == 22


def test_a_dask_sweep_on_two_worker_processes_equals_heli_sweep_byte_for_byte(task7_table):
    distributed = pytest.importorskip('distributed')
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        table = heli.dask.table(TASK7, client, chunk=25)
        assert table.encode() == task7_table
        frame = heli.dask.sweep(TASK7, client, chunk=100)
        pd.testing.assert_frame_equal(frame, _read_table(task7_table.decode()), check_exact=True)
        builds = heli.dask.builds(client)
        pids = client.run(lambda: __import__('os').getpid())
    # Two worker processes, both did runs, and each loaded the FMUs once for all its parts.
    assert len(builds) == 2 and len(set(pids.values())) == 2, builds
    for worker, sweeps in builds.items():
        assert list(sweeps.values()) == [1], (worker, sweeps)


def test_the_error_is_heli_heli_error_the_result_s_repr_is_short_and_the_summary_has_one_shape(plant_fmu,
                                                                                             controller_fmu):
    assert heli.HeliError.__module__ == 'heli' and heli.HeliError.__qualname__ == 'HeliError'
    with pytest.raises(heli.HeliError) as e:
        heli.run(BASE, {'nope.x': 1.0})
    assert type(e.value).__module__ + '.' + type(e.value).__name__ == 'heli.HeliError'
    r = heli.run(BASE)
    text = repr(r)
    assert text.startswith('<heli.Result complete: 1001 rows, t = 0 to 10, 11 columns (plant.phi_H,') and len(text) < 200, text
    # Every figure of the summary is a dict with names, flags as the axes and limits are.
    s = r.summary
    assert all(isinstance(x, dict) for k in ('axes', 'limits', 'flags') for x in s[k]), s
    assert s['flags'][0]['signal'] == 'plant.overcurrent' and s['flags'][0]['time_true'] >= 0.0


def test_every_python_snippet_of_the_readme_runs_verbatim_and_without_warnings(tmp_path, plant_fmu, controller_fmu):
    import re
    import sys
    readme = (ROOT / 'README.md').read_text()
    snippets = re.findall(r'```python\n(.*?)```', readme, re.S)
    assert len(snippets) >= 2, snippets
    for code in snippets:
        # The Dask snippet's cluster must start in a script's main module.
        script = tmp_path / 'snippet.py'
        script.write_text('if __name__ == "__main__":\n' + ''.join('    ' + line + '\n' for line in code.splitlines()))
        r = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, (code, r.stderr[-3000:])
        # Without hand-holding: fmpy warns of no input left without a signal (clear_error is a
        # tunable parameter, not an input).
        assert 'Warning' not in r.stdout + r.stderr, (code, r.stdout, r.stderr)
