#!/usr/bin/env python3
"""A BOPTEST client written as BOPTEST's documented Python examples are
(requests, the service API's routes, nothing fsid-specific but the test
case's name), run by tests/cli/serve.rs against `fsid serve`. The web
layer's answers (test cases, select, stop, status) are BOPTEST's bare
ones; the worker's are in its envelope.

It selects the test case, sets the price scenario, initializes, sets the
step, reads the forecast of the comfort bounds every step and runs a
proportional controller on every zone for a number of steps, then asks for
the KPIs and the results (every zone's temperature and heat), and stops
the test. It writes what it sent and
what it got as JSON, for the Rust side to replay in process and compare.

Usage: boptest_client.py URL TESTCASE OUT.json
"""

import json
import sys

import requests

url, testcase, out = sys.argv[1], sys.argv[2], sys.argv[3]
TIMEOUT = 60
START = 10 * 24 * 3600  # 11 January
WARMUP = 24 * 3600
STEP = 3600
STEPS = 48


def check(res):
    res.raise_for_status()
    body = res.json()
    assert body["status"] == 200, body
    return body["payload"]


listed = requests.get(f"{url}/testcases", timeout=TIMEOUT)
listed.raise_for_status()
names = [t["testcaseid"] for t in listed.json()]
assert testcase in names, names
testid = requests.post(f"{url}/testcases/{testcase}/select", timeout=TIMEOUT).json()["testid"]
print("name", check(requests.get(f"{url}/name/{testid}", timeout=TIMEOUT))["name"])
inputs = check(requests.get(f"{url}/inputs/{testid}", timeout=TIMEOUT))
measurements = check(requests.get(f"{url}/measurements/{testid}", timeout=TIMEOUT))
zones = [n[len("reaTZon_"):-len("_y")] for n in measurements if n.startswith("reaTZon_")]
u_max = {z: inputs[f"oveHeaZon_{z}_u"]["Maximum"] for z in zones}

check(requests.put(f"{url}/scenario/{testid}", json={"electricity_price": "dynamic"}, timeout=TIMEOUT))
y = check(requests.put(f"{url}/initialize/{testid}",
                       json={"start_time": START, "warmup_period": WARMUP}, timeout=TIMEOUT))
assert y["time"] == START, y["time"]
check(requests.put(f"{url}/step/{testid}", json={"step": STEP}, timeout=TIMEOUT))
assert check(requests.get(f"{url}/step/{testid}", timeout=TIMEOUT)) == STEP
points = check(requests.get(f"{url}/forecast_points/{testid}", timeout=TIMEOUT))
lower = [f"LowerSetp[{z}]" for z in zones]
assert all(p in points for p in lower), points

sent = []
for k in range(STEPS):
    f = check(requests.put(f"{url}/forecast/{testid}",
                           json={"point_names": lower, "horizon": STEP, "interval": STEP},
                           timeout=TIMEOUT))
    u = {}
    row = []
    for z in zones:
        # Aim 1 K above the lower bound, 1 kW per K, within the input's limits.
        error = f[f"LowerSetp[{z}]"][0] + 1.0 - y[f"reaTZon_{z}_y"]
        q = min(max(1000.0 * error, 0.0), u_max[z])
        u[f"oveHeaZon_{z}_u"] = q
        u[f"oveHeaZon_{z}_activate"] = 1
        row.append(q)
    sent.append(row)
    y = check(requests.post(f"{url}/advance/{testid}", json=u, timeout=TIMEOUT))

kpi = check(requests.get(f"{url}/kpi/{testid}", timeout=TIMEOUT))
results = check(requests.put(f"{url}/results/{testid}",
                             json={"point_names": [f"rea{p}_{z}_y" for z in zones
                                                   for p in ("TZon", "QHea")],
                                   "start_time": START, "final_time": START + STEPS * STEP},
                             timeout=TIMEOUT))
stopped = requests.put(f"{url}/stop/{testid}", timeout=TIMEOUT)
assert stopped.status_code == 200, stopped.text
gone = requests.get(f"{url}/status/{testid}", timeout=TIMEOUT)
assert gone.status_code == 400 and gone.json()["errors"], gone.text

with open(out, "w") as fh:
    json.dump({"zones": zones, "start": START, "warmup": WARMUP, "step": STEP,
               "scenario": "dynamic", "u": sent, "kpi": kpi, "final": y,
               "results": results}, fh)
print("ok", kpi)
