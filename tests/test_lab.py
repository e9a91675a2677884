"""heli lab in a real browser: Debian's chromium, headless, driven by Playwright. The lab's
Tasks 11-15 on the simulated helicopter, each against `heli lab` and against the static lab
(`heli lab --static`, the simulation in the page's Web Worker, served by a plain file server):
START, Automatic from phi_H = 10 deg, a gain changed while flying, an Over Current Error and
Clear Error, Record and heli_record.csv, refused input. Screenshots go to a temporary folder;
with HELI_SCREENSHOTS=docs/screenshots they renew the README's."""

import csv
import io
import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time

import pytest

from conftest import HELI, ROOT

sync_api = pytest.importorskip('playwright.sync_api')
CHROMIUM = shutil.which('chromium') or shutil.which('chromium-browser')


@pytest.fixture(scope='module')
def shots(tmp_path_factory):
    """Where the screenshots go: HELI_SCREENSHOTS if set, else a temporary folder."""
    folder = os.environ.get('HELI_SCREENSHOTS')
    return pathlib.Path(folder) if folder else tmp_path_factory.mktemp('screenshots')


@pytest.fixture(scope='module')
def lab(plant_fmu, controller_fmu):
    server = subprocess.Popen([str(HELI), 'lab', '--port', '0', '--dist', str(ROOT / 'dist')],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = server.stdout.readline()
    match = re.search(r'http://127\.0\.0\.1:\d+/', line)
    assert match, (line, server.stderr.read() if server.poll() is not None else '')
    yield match.group(0)
    server.terminate()
    server.wait(timeout=10)


@pytest.fixture(scope='module')
def static_lab(plant_fmu, tmp_path_factory):
    """The static lab written by `heli lab --static`, served by Python's plain file server."""
    folder = tmp_path_factory.mktemp('static-lab')
    subprocess.run([str(HELI), 'lab', '--static', str(folder), '--dist', str(ROOT / 'dist')],
                   check=True, capture_output=True, timeout=60)
    server = subprocess.Popen([sys.executable, '-u', '-m', 'http.server', '--bind', '127.0.0.1', '0',
                               '--directory', str(folder)],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    match = re.search(r'port (\d+)', server.stdout.readline())
    assert match
    yield f'http://127.0.0.1:{match.group(1)}/'
    server.terminate()
    server.wait(timeout=10)


@pytest.fixture(scope='module')
def browser():
    assert CHROMIUM, 'chromium is missing (scripts/setup.sh installs Debian\'s chromium)'
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=['--no-sandbox'])
        yield browser
        browser.close()


def open_page(browser, url):
    page = browser.new_page(viewport={'width': 1200, 'height': 860}, accept_downloads=True)
    page.goto(url)
    page.wait_for_function('status !== null')
    return page


@pytest.fixture(scope='module', params=['heli lab', 'static'])
def page(request, browser):
    """The lab's page, from `heli lab` and from the static lab; the tests taking it run in
    order on one page per lab, as a student goes through the tasks."""
    url = request.getfixturevalue('lab' if request.param == 'heli lab' else 'static_lab')
    page = open_page(browser, url)
    yield page
    page.close()


@pytest.fixture(scope='module')
def server_page(browser, lab):
    """A page of `heli lab`, for what only a server has (tabs, requests from elsewhere)."""
    page = open_page(browser, lab)
    yield page
    page.close()


def shot(shots, page, name):
    """The screenshot `lab-NAME.png`, `lab-static-NAME.png` for the static lab."""
    static = page.evaluate("document.querySelector('meta[name=\"heli-transport\"]').content") == 'worker'
    page.screenshot(path=str(shots / f"lab-{'static-' if static else ''}{name}.png"))


def status(page):
    return page.evaluate('status')


def wait_until(page, condition, seconds, what):
    end = time.time() + seconds
    while time.time() < end:
        s = status(page)
        if condition(s):
            return s
        time.sleep(0.1)
    pytest.fail(f'{what} within {seconds} s; status {status(page)}')


def parameter(page, name):
    return dict(status(page)['parameters'])[name]


def apply_parameter(page, name, text):
    page.click('#page-controller')
    page.fill(f'#p-{name}', text)
    page.click('#apply')


def test_the_page_is_the_lab_s_gui_in_the_manual_s_words(page):
    for text in ['Run', 'Controller', 'Settings', 'START', 'STOP', 'Control Mode', 'Automatic', 'Manual',
                 'Reference Tracking', 'Control Variables', 'Record']:
        assert page.get_by_text(text, exact=True).first.count() == 1, text
    s = status(page)
    # Task 12.1: the gains and feed-forward voltages start at zero.
    assert [dict(s['parameters'])[n] for n in ['K_phi', 'K_psi', 'U_FF_phi', 'U_FF_psi']] == [0, 0, 0, 0]
    assert not s['running'] and s['mode'] == 'idle'


def test_automatic_mode_from_10_degrees_settles_as_in_task_9_2(page, shots):
    page.click('#page-settings')
    page.fill('#start-angle', '10')
    page.click('#apply-start')
    page.click('#page-controller')
    page.click('#load-design')
    wait_until(page, lambda s: dict(s['parameters'])['K_phi'] > 0, 5, 'the design loaded')
    page.click('#page-run')
    page.click('#automatic')
    page.click('#start')
    s = wait_until(page, lambda s: s['running'] and s['t'] > 6.0, 15, 'six simulated seconds')
    assert abs(s['now']['phi']) < 1e-3 and abs(s['now']['psi']) < 2e-3, s['now']
    assert s['tripped'] == [False, False]
    assert 0.8 < s['real_time_factor'] < 1.2, s['real_time_factor']
    shot(shots, page, 'run')


def download(page, link, folder):
    with page.expect_download() as d:
        page.click(link)
    path = folder / d.value.suggested_filename
    d.value.save_as(path)
    return path


def test_record_download_and_replay_with_heli_run_equal_the_session(page, tmp_path):
    # Flying in Automatic since START (the test before): Record a second, download the record
    # and the replay, run the replay with heli run where it was downloaded.
    page.click('#record')
    wait_until(page, lambda s: s['recorded_rows'] > 1000, 10, 'a second recorded')
    page.click('#record')
    wait_until(page, lambda s: not s['recording'], 5, 'the recording stopped')
    assert page.inner_text('#replay-verdict') == '(the replay reproduces the session)'
    record = download(page, '#download', tmp_path)
    replay = download(page, '#download-session-toml', tmp_path)
    references = download(page, '#download-session-csv', tmp_path)
    assert (record.name, replay.name, references.name) == \
        ('heli_record.csv', 'session.toml', 'session_references.csv')
    text = replay.read_text()
    assert '# It reproduces the session' in text, text[:400]
    for fmu in ['HeliPlant.fmu', 'HeliController.fmu']:  # the static lab names them beside it
        shutil.copy(ROOT / 'dist' / fmu, tmp_path / fmu)
    downloaded = {p: p.read_bytes() for p in (record, replay, references)}
    r = subprocess.run([str(HELI), 'run', '--quiet', '--out', '.', 'session.toml'], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    recorded = list(csv.reader(io.StringIO(record.read_text())))[1:]
    replayed = {row[4]: row for row in csv.reader(io.StringIO((tmp_path / 'session_record.csv').read_text()))}
    assert len(recorded) > 1000
    for row in recorded:
        again = replayed[row[4]]
        assert all(abs(float(a) - float(b)) <= 1e-12 for a, b in zip(row, again)), (row, again)
    # Nothing downloaded was written over.
    assert all(p.read_bytes() == b for p, b in downloaded.items())
    if page.evaluate("document.querySelector('meta[name=\"heli-transport\"]').content") == 'worker':
        # The static lab replays in the page, to heli run's files byte for byte.
        page.set_input_files('#replay-files', [str(replay), str(references)])
        page.wait_for_function("document.querySelectorAll('#replay-result a').length === 2")
        for name in ['session.csv', 'session_record.csv']:
            again = download(page, f'#replay-result a[download="{name}"]', tmp_path / 'page')
            assert again.read_bytes() == (tmp_path / name).read_bytes(), name
        assert page.is_hidden('#replay-in-page') is False
    else:
        assert page.is_hidden('#replay-in-page')


def test_a_gain_changed_while_flying_is_applied_and_a_malformed_one_is_refused(page, shots):
    k = parameter(page, 'K_phi')
    apply_parameter(page, 'K_phi', str(round(1.2 * k, 6)))
    wait_until(page, lambda s: dict(s['parameters'])['K_phi'] == round(1.2 * k, 6), 5, 'K_phi applied')
    apply_parameter(page, 'K_phi', 'abc')
    assert 'is not a number' in page.inner_text('#message')
    assert 'refused' in page.get_attribute('#p-K_phi', 'class')
    apply_parameter(page, 'K_phi', '31')
    page.wait_for_function("document.getElementById('message').textContent.includes('outside')")
    assert '[0, 30]' in page.inner_text('#message')
    apply_parameter(page, 'alpha_phi', '1.5')
    page.wait_for_function("document.getElementById('message').textContent.includes('alpha_phi')")
    assert parameter(page, 'K_phi') == round(1.2 * k, 6) and parameter(page, 'alpha_phi') < 1
    shot(shots, page, 'controller')
    page.click('#page-run')


def test_an_overcurrent_shows_over_current_error_until_clear_error(page, shots):
    page.keyboard.press('Space')  # STOP, as in the lab
    wait_until(page, lambda s: not s['running'] and s['mode'] == 'idle', 5, 'STOP')
    page.click('#start')
    wait_until(page, lambda s: s['t'] > 2.0, 10, 'the rotors spun down in idle')
    apply_parameter(page, 'U_FF_phi', '6')
    page.click('#page-run')
    page.click('#manual')
    # The pad's top edge at once: 6 V + 10 V on a rotor that turns slowly trips the main motor.
    page.locator('#pad').scroll_into_view_if_needed()
    box = page.locator('#pad').bounding_box()
    page.mouse.move(box['x'] + box['width'] / 2, box['y'] + 1)
    page.mouse.down()
    s = wait_until(page, lambda s: s['tripped'][0], 5, 'Over Current Error')
    # The error says when it tripped: a time of this flight, kept while the motor is off.
    assert s['tripped_at'][0] is not None and 2.0 < s['tripped_at'][0] <= s['t'] and s['tripped_at'][1] is None, s
    # The bridge has the motor off: the voltage asked for stays, the applied one is 0.
    s = wait_until(page, lambda s: s['now']['U_R_applied'] == 0, 2, 'the main motor off')
    assert s['now']['U_R'] > 15, s['now']
    page.wait_for_function("document.getElementById('u-r-applied').textContent === '0.000'")
    page.mouse.up()
    banner = f"Main motor: Over Current Error at t = {s['tripped_at'][0]:.3f} s"
    page.wait_for_function(f"document.getElementById('error-banner').textContent === {banner!r}")
    assert page.is_visible('#error-banner')
    shot(shots, page, 'overcurrent')
    page.click('#page-settings')
    assert page.inner_text('#motor-r') == banner[len('Main motor: '):]
    apply_parameter(page, 'U_FF_phi', '3')
    page.click('#page-settings')
    page.click('#clear-error')
    wait_until(page, lambda s: not s['tripped'][0], 5, 'Clear Error')
    page.wait_for_function("document.getElementById('error-banner').hidden")
    assert page.inner_text('#motor-r') == 'OK'
    page.click('#page-run')
    # Task 12.2's arrow keys are proportional: a held key deflects further the longer it is
    # held, and springs back when released.
    # Task 14.2: Control Variables add to the voltages (here Manual's U_FF,Phi = 3 V, the stick
    # in the middle); beyond the bridge's limit they are refused.
    page.fill('#cv-r', '1.5')
    page.press('#cv-r', 'Enter')
    s = wait_until(page, lambda s: s['control_variables'] == [1.5, 0], 5, 'U_R + 1.5 V')
    s = wait_until(page, lambda s: s['now']['U_R'] == 4.5, 2, 'U_R = 3 + 1.5 V')
    page.fill('#cv-s', '9')
    page.press('#cv-s', 'Enter')
    page.wait_for_function("document.getElementById('message').textContent.includes('within +-8 V')")
    assert 'refused' in page.get_attribute('#cv-s', 'class') and status(page)['control_variables'] == [1.5, 0]
    for field in ['#cv-r', '#cv-s']:
        page.fill(field, '0')
        page.press(field, 'Enter')
    wait_until(page, lambda s: s['control_variables'] == [0, 0], 5, 'Control Variables back at 0')
    page.locator('body').click(position={'x': 5, 'y': 5})  # no field has the keys
    page.keyboard.down('ArrowUp')
    partly = wait_until(page, lambda s: 0 < s['joystick'][1], 2, 'a deflection')['joystick'][1]
    assert partly < 0.9, partly
    wait_until(page, lambda s: s['joystick'][1] == 1, 3, 'full deflection, held')
    page.keyboard.up('ArrowUp')
    wait_until(page, lambda s: s['joystick'] == [0, 0], 2, 'the stick back in the middle')


def test_start_then_automatic_with_the_shipped_design_takes_over_without_a_trip(page):
    # Tasks 10.3 and 13.3 in the manual's order: START, then Automatic.
    page.keyboard.press('Space')
    wait_until(page, lambda s: not s['running'], 5, 'STOP')
    page.click('#page-controller')
    page.click('#load-design')
    wait_until(page, lambda s: dict(s['parameters'])['T_ref'] == 0.3, 5, 'the design with its T_ref')
    page.click('#page-run')
    page.click('#start')
    resting = wait_until(page, lambda s: s['running'] and s['t'] > 3.0, 10, 'three seconds idle')['now']
    page.click('#automatic')
    s = wait_until(page, lambda s: s['mode'] == 'automatic', 5, 'Automatic')
    page.wait_for_function("document.getElementById('ref-phi').value !== '0'")
    assert abs(float(page.input_value('#ref-phi')) - math.degrees(s['reference'][0])) < 0.01
    engaged = s['t']
    s = wait_until(page, lambda s: s['t'] > engaged + 4.0, 10, 'four seconds in Automatic')
    assert s['tripped'] == [False, False], s
    assert abs(s['now']['phi'] - resting['phi']) < math.radians(1), (resting, s['now'])


def test_a_phi_step_shows_its_rise_overshoot_settling_and_error(page):
    # Task 13.3: a step of the reference in Automatic (flying since the test before, from the
    # upper stop), to 0 deg, where U_FF holds the helicopter (the design has no integral action).
    s = status(page)
    assert s['running'] and s['mode'] == 'automatic' and s['reference'][0] > 0.5, s
    target = 0
    page.fill('#ref-phi', str(target))
    page.press('#ref-phi', 'Enter')
    s = wait_until(page, lambda s: s['figures'][0] and s['figures'][0]['target'] == 0
                   and s['figures'][0]['settling_time'] is not None
                   and s['t'] > s['figures'][0]['since'] + 4.0, 10, 'the step settled, 4 s after it')
    # The status and the table as the page drew them from it, read at one moment.
    s, cells = page.evaluate("[status, [...document.querySelectorAll('#fig-phi td')].map((c) => c.textContent)]")
    f = s['figures'][0]
    assert abs(math.degrees(f['target']) - target) < 1e-9, f
    assert cells[0] == 'Phi'
    assert cells[1].startswith(f"{math.degrees(f['initial']):.1f} \u2192 {target:.1f} at "), cells
    assert cells[2] == f"{f['rise_time']:.3f} s", cells
    assert cells[3] == f"{f['overshoot_percent']:.1f} %", cells
    assert cells[4] == f"{f['settling_time'] - f['since']:.3f} s", cells
    assert cells[5] == f"{math.degrees(f['steady_state_error']):.2f} deg", cells
    assert 0.5 < f['rise_time'] < 2 and f['overshoot_percent'] < 5, f
    assert s['tripped'] == [False, False], s


def test_the_charts_have_a_time_axis_round_ticks_a_legend_of_line_styles_and_pause(page):
    # Flying in Automatic since the tests before.
    legend = page.evaluate("""[...document.querySelectorAll('.u-legend .u-series')].map((r) => [
        r.querySelector('.u-label').textContent, (r.querySelector('.u-marker') || {style: {}}).style.borderStyle])""")
    styles = dict(legend)
    assert styles['Phi desired [deg]'] == 'dashed' and styles['Phi actual [deg]'] == 'solid', legend
    assert styles['U_R asked [V]'] == 'dashed' and styles['U_R applied [V]'] == 'solid', legend
    assert styles['\u00b116 V (U_R limit)'] == 'dotted' and styles['\u00b18 V (U_S limit)'] == 'dotted', legend
    axes = page.evaluate("plots.map((p) => p.axes.map((a) => [a.label, a._splits]))")
    for chart in axes:
        (x_label, xs), (_, ys) = chart
        assert x_label == 't [s]'
        for ticks in (xs, ys):
            step = ticks[1] - ticks[0]
            mantissa = step / 10 ** math.floor(math.log10(step))
            assert any(abs(mantissa - m) < 1e-9 for m in (1, 2, 2.5, 5)), ticks
            assert all(abs(t / step - round(t / step)) < 1e-9 for t in ticks), ticks
    # Pause freezes the charts while the simulation goes on; Resume catches up.
    page.click('#pause')
    frozen = page.evaluate('plots[0].data[0].at(-1)')
    time.sleep(0.5)
    assert page.evaluate('plots[0].data[0].at(-1)') == frozen and status(page)['t'] > frozen + 0.3
    page.click('#pause')
    page.wait_for_function(f'plots[0].data[0].at(-1) > {frozen + 0.3}')
    # The charts follow the window's width.
    wide = page.evaluate('plots[0].width')
    page.set_viewport_size({'width': 1024, 'height': 700})
    page.wait_for_function(f'plots[0].width < {wide}')
    assert page.evaluate('document.body.scrollWidth') <= 1024
    page.set_viewport_size({'width': 1200, 'height': 860})


def test_record_gives_heli_record_csv_sampled_at_1_ms(page):
    page.click('#record')
    first = wait_until(page, lambda s: s['recording'], 5, 'recording')
    last = wait_until(page, lambda s: s['recorded_rows'] > 1000, 10, 'a second of recording')
    page.click('#record')
    s = wait_until(page, lambda s: not s['recording'], 5, 'the recording stopped')
    # 1 ms samples: the rows grow by one per simulated millisecond.
    per_ms = (last['recorded_rows'] - first['recorded_rows']) / ((last['t'] - first['t']) * 1000)
    assert abs(per_ms - 1.0) < 0.01, per_ms
    with page.expect_download() as d:
        page.click('#download')
    text = open(d.value.path()).read()
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == ['PHI_desired', 'PHI_actual', 'PSI_desired', 'PSI_actual', 'time']
    assert len(rows) - 1 == s['recorded_rows']
    values = [[float(x) for x in r] for r in rows[1:]]
    assert all(len(r) == 5 for r in values)
    # The time column: 1 ms apart, from where Record was pressed.
    assert all(abs(b[4] - a[4] - 0.001) < 1e-9 for a, b in zip(values, values[1:]))
    page.keyboard.press('Space')


def test_task_15_a_figure_of_eight_traced_on_the_pad_stays_within_the_stops_and_is_recorded(page, shots):
    # Task 15: flying in Automatic with the shipped design, Record, both Joystick buttons, and
    # a figure of eight traced with the pointer at a quarter of the joystick's travel (the
    # shipped design's phi loop is linear only a few degrees about 0).
    page.click('#page-controller')
    page.click('#load-design')
    wait_until(page, lambda s: dict(s['parameters'])['K_phi'] > 0, 5, 'the design loaded')
    page.click('#page-run')
    page.click('#start')
    wait_until(page, lambda s: s['running'] and s['t'] > 3.0, 10, 'resting on the stop')
    page.click('#automatic')
    page.wait_for_function("document.getElementById('ref-phi').value !== '0'")  # taken over
    engaged = status(page)['t']
    wait_until(page, lambda s: s['t'] > engaged + 4.0, 10, 'the rotors up to speed in Automatic')
    # 15.1: the helicopter in its middle position first.
    for axis, field in enumerate(['#ref-phi', '#ref-psi']):
        page.fill(field, '0')
        page.press(field, 'Enter')
        wait_until(page, lambda s: abs(s['now']['phi' if axis == 0 else 'psi']) < math.radians(3), 15,
                   f'{field} at 0')
    page.select_option('#sensitivity', '0.25')
    page.click('#record')
    for b in ['#joy-phi', '#joy-psi']:
        page.click(b)
    wait_until(page, lambda s: s['joystick_tracking'] == [True, True] and s['recording'], 5, 'tracking, recording')
    page.locator('#pad').scroll_into_view_if_needed()
    box = page.locator('#pad').bounding_box()
    cx, cy, r = box['x'] + box['width'] / 2, box['y'] + box['height'] / 2, 0.45 * box['width']
    page.mouse.move(cx, cy)
    page.mouse.down()
    seen = []
    steps = 160
    for k in range(steps + 1):  # two loops of the eight, about 10 s
        a = 2 * math.pi * k / (steps / 2)
        page.mouse.move(cx + r * math.sin(a), cy - r * math.sin(a) * math.cos(a))
        time.sleep(0.06)
        if k % 4 == 0:
            seen.append(status(page))
    page.mouse.up()
    s = wait_until(page, lambda s: s['joystick'] == [0, 0], 5, 'the pad released')
    for b in ['#joy-phi', '#joy-psi', '#record']:
        page.click(b)
    shot(shots, page, 'figure-of-eight')
    phis = [math.degrees(x['now']['phi']) for x in seen]
    psis = [math.degrees(x['now']['psi']) for x in seen]
    track = ' '.join(f"{x['t']:.1f}:{x['tripped']}:{math.degrees(x['now']['phi']):.0f},{math.degrees(x['now']['psi']):.0f}"
                     f":{x['now']['U_R']:.1f},{x['now']['U_S']:.1f}:{x['now']['i_R']:.1f},{x['now']['i_S']:.1f}"
                     for x in seen)
    assert all(x['tripped'] == [False, False] for x in seen + [s]), track
    # Within the stops (+-60, +-170 deg) with room, and the helicopter went where it was led.
    assert max(map(abs, phis)) < 55 and max(map(abs, psis)) < 160, track
    assert max(psis) > 8 and min(psis) < -8 and max(phis) - min(phis) > 5, track
    with page.expect_download() as d:
        page.click('#download')
    rows = list(csv.reader(io.StringIO(open(d.value.path()).read())))
    psi_desired = [float(r[2]) for r in rows[1:]]
    # A quarter: the pad's travel is a quarter of Reference Tracking's +-90 deg of psi.
    assert 15 < math.degrees(max(psi_desired)) <= 22.5 + 1e-9, max(psi_desired)
    page.keyboard.press('Space')


def test_the_static_lab_runs_task_9_2_in_the_browser_bit_for_bit_as_heli_run(browser, static_lab, tmp_path):
    # The harness's master driving the models linked into heli_lab.wasm, in the page's worker,
    # against `heli run` loading the FMUs: the same CSV, byte for byte.
    page = browser.new_page()
    asked = []
    page.on('request', lambda r: asked.append(r.url))
    page.goto(static_lab)
    page.wait_for_function('status !== null')
    scenario = ROOT / 'scenarios' / 'task9_2_nonlinear.toml'
    answer = page.evaluate('(text) => lab.request({ run: text })', scenario.read_text())
    assert 'error' not in answer, answer
    subprocess.run([str(HELI), 'run', str(scenario), '--out', str(tmp_path), '--quiet'], check=True,
                   capture_output=True, timeout=60)
    assert answer['csv'] == (tmp_path / 'task9_2_nonlinear.csv').read_text() and answer['lab_record'] is None
    # What the master cannot run here is refused with why, and the lab goes on.
    other = scenario.read_text().replace('../dist/HeliController.fmu', 'Other.fmu')
    refused = page.evaluate('(text) => lab.request({ run: text })', other)
    assert 'this lab links in HeliPlant.fmu, HeliController.fmu, HeliSignal.fmu' in refused['error'], refused
    refused = page.evaluate('(text) => lab.request({ run: text })', 'stop = "soon"')
    assert 'stop' in refused['error'], refused
    t = status(page)['t']
    assert 'error' not in page.evaluate('lab.command({ action: "start" })')
    wait_until(page, lambda s: s['running'] and s['t'] > t + 0.5, 5, 'START after the refusals')
    # Everything the page loaded came from the folder's own server.
    assert asked and all(url.startswith(static_lab) for url in asked), asked
    page.close()


def test_a_second_tab_sees_the_same_run_and_malformed_requests_are_answered(server_page, lab):
    page = server_page
    import json
    import urllib.error
    import urllib.request
    page.click('#start')
    wait_until(page, lambda s: s['running'], 5, 'START')
    other = page.context.browser.new_page()
    other.goto(lab)
    other.wait_for_function('status !== null && status.running')
    t1, t2 = status(page)['t'], other.evaluate('status.t')
    assert abs(t1 - t2) < 0.5, (t1, t2)
    other.close()

    secret = page.evaluate('SECRET')
    origin = lab.rstrip('/')

    def post(body):
        request = urllib.request.Request(lab + 'command', data=body, method='POST',
                                         headers={'Origin': origin, 'X-Heli-Secret': secret})
        try:
            with urllib.request.urlopen(request, timeout=5) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())
    for body, expected, why in [(b'{"action": "set_parameter", "name": "K_phi"', 400, 'not a command'),
                                (b'\xff\xfe', 400, 'not a command'),
                                (b'{"action": "fly"}', 400, 'unknown variant'),
                                (b'{"action": "set_parameter", "name": "K_phi", "value": "abc"}', 400,
                                 'not a command'),
                                (b'x' * 20000, 413, 'at most 16384 are taken'),
                                (b'{"action": "joystick", "x": 5, "y": 0}', 400, 'outside [-1, 1]')]:
        code, answer = post(body)
        assert code == expected and why in answer['error'], (body[:40], code, answer)
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(lab + 'nothing/here', timeout=5)
    assert e.value.code == 404
    # And the lab still runs.
    before = status(page)['t']
    time.sleep(0.3)
    assert status(page)['t'] > before
    page.keyboard.press('Space')


def secret_of(url):
    """The secret of a running lab, from its page, as the page's script reads it."""
    import urllib.request
    with urllib.request.urlopen(url, timeout=5) as r:
        return re.search(r'name="heli-secret" content="([0-9a-f]{32})"', r.read().decode()).group(1)


def command(url, body, origin=None, secret=None, host=None):
    """POST /command as the lab's own page sends it (its Origin and secret), or with those given."""
    import urllib.request
    headers = {'Origin': url.rstrip('/') if origin is None else origin,
               'X-Heli-Secret': secret_of(url) if secret is None else secret}
    if host:
        headers['Host'] = host
    return urllib.request.urlopen(urllib.request.Request(url + 'command', data=body, method='POST',
                                                         headers={k: v for k, v in headers.items() if v}),
                                  timeout=5)


def test_no_foreign_page_host_or_network_can_drive_the_lab(lab, server_page):
    page = server_page
    import urllib.error
    import urllib.request
    port = lab.rstrip('/').rsplit(':', 1)[1]
    start = b'{"action": "set_mode", "mode": "manual"}'
    # A page served by another name (DNS rebinding): refused, for reading and for commands.
    for path in ['', 'session.toml', 'events']:
        request = urllib.request.Request(lab + path, headers={'Host': f'attacker.example:{port}'})
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(request, timeout=5)
        assert e.value.code == 421 and 'answers to 127.0.0.1' in e.value.read().decode()
    # Commands from a foreign page (a text/plain POST needs no preflight), a null origin, none,
    # or without this start's secret: refused, and nothing changes.
    for origin, secret, why in [('http://evil.example', None, 'not from origin http://evil.example'),
                                ('null', None, 'origin null'),
                                ('', None, 'origin (none)'),
                                (None, '0' * 32, 'needs the X-Heli-Secret'),
                                (None, '', 'needs the X-Heli-Secret')]:
        with pytest.raises(urllib.error.HTTPError) as e:
            command(lab, start, origin=origin, secret=secret)
        assert e.value.code == 403 and why in e.value.read().decode(), why
    assert status(page)['mode'] != 'manual'
    # The page's own commands work (localhost is the same server).
    assert command(lab, b'{"action": "set_reference", "axis": 0, "value": 0.0}').status == 200
    # Beyond loopback only when asked, and then every request needs the secret.
    r = subprocess.run([str(HELI), 'lab', '--port', '0', '--host', '0.0.0.0', '--dist', str(ROOT / 'dist')],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and '--expose' in r.stderr, r.stderr
    server = subprocess.Popen([str(HELI), 'lab', '--port', '0', '--host', '127.0.0.2', '--expose',
                               '--dist', str(ROOT / 'dist')],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = server.stdout.readline()
        url = re.search(r'(http://127\.0\.0\.2:\d+/)\?secret=([0-9a-f]{32})', line)
        assert url, line
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(url.group(1), timeout=5)
        assert e.value.code == 403
        with urllib.request.urlopen(url.group(0), timeout=5) as ok:
            assert url.group(2) in ok.read().decode()
    finally:
        server.terminate()
        server.wait(timeout=10)
    assert 'beyond this machine' in server.stderr.read()


def test_ctrl_c_ends_the_lab_and_leaves_no_extraction_folder(plant_fmu, controller_fmu, tmp_path):
    import os
    import signal
    import urllib.request
    env = dict(os.environ, TMPDIR=str(tmp_path))
    server = subprocess.Popen([str(HELI), 'lab', '--port', '0', '--dist', str(ROOT / 'dist')],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    url = re.search(r'http://127\.0\.0\.1:\d+/', server.stdout.readline()).group(0)
    assert list(tmp_path.iterdir()), 'the FMUs are extracted while the lab runs'
    command(url, b'{"action": "start"}').read()
    server.send_signal(signal.SIGINT)
    assert server.wait(timeout=20) == 0, server.stderr.read()
    assert list(tmp_path.iterdir()) == []


def _raw(url, data, timeout=10):
    """Sends raw bytes to the lab and returns its whole answer."""
    import socket
    import urllib.parse
    u = urllib.parse.urlparse(url)
    with socket.create_connection((u.hostname, u.port), timeout=timeout) as s:
        s.sendall(data)
        chunks = []
        while True:
            try:
                chunk = s.recv(65536)
            except (ConnectionResetError, socket.timeout):
                break
            if not chunk:
                break
            chunks.append(chunk)
    return b''.join(chunks).decode(errors='replace')


def test_the_lab_refuses_a_huge_body_and_a_huge_header_and_goes_on(lab):
    host = lab.split('//')[1].rstrip('/')
    answer = _raw(lab, f'GET / HTTP/1.1\r\nHost: {host}\r\nContent-Length: 999999999999\r\n\r\n'.encode())
    assert answer.startswith('HTTP/1.1 413'), answer[:200]
    answer = _raw(lab, f'GET / HTTP/1.1\r\nHost: {host}\r\nX-Long: {"a" * 100_000}\r\n\r\n'.encode())
    assert answer.startswith('HTTP/1.1 431'), answer[:200]
    answer = _raw(lab, f'GET / HTTP/1.1\r\nHost: {host}\r\n\r\n'.encode())
    assert answer.startswith('HTTP/1.1 200') and 'heli-secret' in answer


def test_the_lab_survives_running_out_of_file_descriptors(plant_fmu, controller_fmu):
    import socket
    import urllib.parse
    server = subprocess.Popen(['prlimit', '--nofile=48:48', str(HELI), 'lab', '--port', '0',
                               '--dist', str(ROOT / 'dist')],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = re.search(r'http://127\.0\.0\.1:\d+/', server.stdout.readline()).group(0)
        u = urllib.parse.urlparse(url)
        # More idle connections than the process has descriptors: its accepts fail for a while.
        idle = [socket.create_connection((u.hostname, u.port), timeout=5) for _ in range(100)]
        time.sleep(1.0)
        assert server.poll() is None, server.stderr.read()
        for s in idle:
            s.close()
        time.sleep(1.0)
        host = f'{u.hostname}:{u.port}'
        answer = _raw(url, f'GET / HTTP/1.1\r\nHost: {host}\r\n\r\n'.encode())
        assert answer.startswith('HTTP/1.1 200'), answer[:300]
        assert server.poll() is None
    finally:
        server.terminate()
        server.wait(timeout=10)


def test_heli_lab_finds_the_fmus_beside_the_program_or_says_to_pass_dist(tmp_path, plant_fmu, controller_fmu):
    # From another folder: the repository's target/release/heli finds dist/ above it.
    server = subprocess.Popen([str(HELI), 'lab', '--port', '0'], cwd=tmp_path,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert re.search(r'http://127\.0\.0\.1:\d+/', server.stdout.readline())
    finally:
        server.terminate()
        server.wait(timeout=10)
    # A heli with no FMUs anywhere near says where it looked and what to pass.
    shutil_copy = __import__('shutil').copy
    shutil_copy(HELI, tmp_path / 'heli')
    r = subprocess.run([str(tmp_path / 'heli'), 'lab', '--port', '0'], cwd=tmp_path, capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 1 and 'no HeliPlant.fmu in dist, ' in r.stderr and 'pass --dist FOLDER' in r.stderr, \
        r.stderr
    r = subprocess.run([str(HELI), 'lab', '--port', '0', '--dist', str(tmp_path / 'none')], capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 1 and r.stderr.count('HeliPlant.fmu') == 1, r.stderr


def test_heli_lab_static_writes_the_static_lab_or_says_what_is_wrong(tmp_path, plant_fmu):
    r = subprocess.run([str(HELI), 'lab', '--static', str(tmp_path / 'site')], capture_output=True, text=True,
                       cwd=tmp_path, timeout=60)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / 'site').iterdir()) == \
        ['app.js', 'heli_lab.wasm', 'index.html', 'style.css', 'uPlot.iife.min.js', 'uPlot.min.css', 'worker.js']
    assert (tmp_path / 'site' / 'heli_lab.wasm').read_bytes() == (ROOT / 'dist' / 'heli_lab.wasm').read_bytes()
    # A folder that is a file, a dist/ without the module, a server option: refused with why.
    (tmp_path / 'file').write_text('x')
    r = subprocess.run([str(HELI), 'lab', '--static', str(tmp_path / 'file')], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 1 and 'file' in r.stderr, r.stderr
    r = subprocess.run([str(HELI), 'lab', '--static', str(tmp_path / 'other'), '--dist', str(tmp_path)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and 'heli_lab.wasm' in r.stderr and 'cannot read' in r.stderr, r.stderr
    assert not (tmp_path / 'other').exists()
    r = subprocess.run([str(HELI), 'lab', '--static', str(tmp_path / 'other'), '--port', '9'],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and 'cannot be used with' in r.stderr, r.stderr
