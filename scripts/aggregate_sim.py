"""Joint pure simulation of a model.json aggregate over a window of a data file:
the fair test of a coupled model, whose neighbour inputs are then the other
zones' simulated (not measured) temperatures. Every state starts at its zone's
measured temperature.

Usage: python3 scripts/aggregate_sim.py model.json data.csv FROM TO
"""
import csv
import json
import sys

import numpy as np

model = json.load(open(sys.argv[1]))
t0, t1 = float(sys.argv[3]), float(sys.argv[4])
rows = [r for r in csv.DictReader(open(sys.argv[2])) if t0 <= float(r["time"]) < t1]
agg = model["aggregate"]
a, b = np.array(agg["discrete"]["a"]), np.array(agg["discrete"]["b"])
ss = agg["state_space"]
c = np.array(ss["c"])
u = np.array([[float(r[name]) for name in ss["inputs"]] for r in rows]).T
y = np.array([[float(r[name]) for name in ss["outputs"]] for r in rows]).T
zone_of_state = [s.split("_", 1)[1] for s in ss["states"]]
x = np.array([float(rows[0]["T_" + z]) for z in zone_of_state])
sim = np.zeros_like(y)
for k in range(y.shape[1]):
    sim[:, k] = c @ x
    x = a @ x + b @ u[:, k]
for name, e in zip(ss["outputs"], y - sim):
    print(f"{name:12s} {np.sqrt(np.mean(e ** 2)):.3f}")
print(f"{'all zones':12s} {np.sqrt(np.mean((y - sim) ** 2)):.3f}")
