"""Shared fixtures: the packed FMUs (built by `heli dist` before pytest runs) and a small
driver around fmpy's FMU2Slave that records the FMU's log lines."""

import ctypes
import os
import pathlib
import shutil
import tempfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANT_FMU = ROOT / 'dist' / 'HeliPlant.fmu'
CONTROLLER_FMU = ROOT / 'dist' / 'HeliController.fmu'
HELI = ROOT / 'target' / 'release' / 'heli'


def arm64_sysroot():
    """Debian's arm64 glibc, for qemu-aarch64 -L (scripts/setup.sh installs it)."""
    sysroot = '/usr/aarch64-linux-gnu'
    assert os.path.exists(f'{sysroot}/lib/ld-linux-aarch64.so.1'), \
        'libc6-arm64-cross is missing (scripts/setup.sh installs it)'
    return sysroot


def _built(path):
    if not path.exists():
        pytest.fail(f'{path} is missing: run `cargo run --release -p heli -- dist` first')
    return str(path)


@pytest.fixture(scope='session')
def plant_fmu():
    return _built(PLANT_FMU)


@pytest.fixture(scope='session')
def controller_fmu():
    return _built(CONTROLLER_FMU)


@pytest.fixture(scope='session')
def design_report():
    """`heli design --json`, run once."""
    import json
    import subprocess
    out = subprocess.run([_built(HELI), 'design', '--json', '--plots', str(ROOT / 'out' / 'design')],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


@pytest.fixture(scope='session')
def plant_unzipped(plant_fmu):
    d = extract(plant_fmu, tempfile.mkdtemp())
    yield d
    shutil.rmtree(d, ignore_errors=True)


class Driven:
    """An FMU instance driven step by step, with its log lines in `self.log`."""

    def __init__(self, unzipped, name='plant', guid=None, logging_on=False):
        self.md = read_model_description(unzipped)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = []

        def logger(env, instance, status, category, message):
            self.log.append((status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.fmu = FMU2Slave(guid=guid or self.md.guid, unzipDirectory=unzipped,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        self.t = 0.0

    def set(self, **values):
        for name, value in values.items():
            if isinstance(value, bool):
                self.fmu.setBoolean([self.vr[name]], [value])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])

    def initialize(self, tolerance=None, **start):
        self.fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
        self.set(**start)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h

    def run_to(self, t_end, h):
        while self.t < t_end - 1e-12:
            self.step(min(h, t_end - self.t))

    def messages(self):
        return [m for _, _, m in self.log]



def _factory(unzipped):
    made = []

    def make(**kw):
        d = Driven(unzipped, **kw)
        made.append(d)
        return d

    return make, made


def _free(made):
    for d in made:
        try:
            d.fmu.freeInstance()
        except Exception:
            pass


@pytest.fixture
def plant(plant_unzipped):
    make, made = _factory(plant_unzipped)
    yield make
    _free(made)


@pytest.fixture(scope='session')
def controller_unzipped(controller_fmu):
    d = extract(controller_fmu, tempfile.mkdtemp())
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture
def controller(controller_unzipped):
    make, made = _factory(controller_unzipped)
    yield make
    _free(made)
