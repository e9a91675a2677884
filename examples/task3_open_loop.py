"""Task 3 of the lab on HeliPlant.fmu with fmpy: 10 V on the rear rotor, 8 V after 4 s, the main
rotor at its equilibrium voltage. Writes the trajectory as CSV and prints what happened."""

import sys
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import write_csv

fmu, csv = sys.argv[1], Path(sys.argv[2])
md = read_model_description(fmu)
start = {v.name: float(v.start) for v in md.modelVariables if v.name == 'U_R'}
U_R = start['U_R']
signals = np.array([(0.0, U_R, 10.0), (4.0, U_R, 10.0), (4.0, U_R, 8.0), (10.0, U_R, 8.0)],
                   dtype=[('time', float), ('U_R', float), ('U_S', float)])
result = simulate_fmu(fmu, stop_time=10.0, step_size=1e-3, output_interval=1e-2, input=signals,
                      output=['phi_H', 'phi_V', 'omega_R', 'omega_S', 'i_R', 'i_S', 'overcurrent'])
csv.parent.mkdir(parents=True, exist_ok=True)
write_csv(str(csv), result)
deg = 180 / np.pi
t = result['time']
for name, limit in [('phi_H', 60.0), ('phi_V', 170.0)]:
    at_stop = np.abs(np.abs(result[name] * deg) - limit) < 1e-9
    first = t[np.argmax(at_stop)] if at_stop.any() else None
    print(f"{name}: final {result[name][-1] * deg:8.3f} deg, "
          + (f"on its {limit:g} deg stop from t = {first:.2f} s" if first is not None else "never at a stop"))
print(f"peak currents: i_R {np.max(np.abs(result['i_R'])):.2f} A, i_S {np.max(np.abs(result['i_S'])):.2f} A; "
      f"overcurrent for {np.sum(result['overcurrent']) * 1e-2:.2f} s")
print(f"wrote {csv}")
