#!/usr/bin/env python3
"""BOPTEST's two reference clients, replayed call for call against a server
that claims BOPTEST's API (run by tests/cli/serve.rs against `fsid serve`).

Written from BOPTEST's own files, not from fsid's server:
- the web layer, ibpsa/project1-boptest service/web/server/src/routes/
  boptestRoutes.js and lib/boptestLib.js: `GET /testcases` answers a bare
  list of {"testcaseid"}, `POST /testcases/{id}/select` (and
  `select-async`) answers {"testid"} unwrapped, `PUT /stop` a bare 200
  (Express's sendStatus: "OK"), `GET /status` a JSON string, and an unknown
  testid express-validator's 400 {"errors": [{"msg": ...}]};
- the worker, testcase.py: every other call answers
  {"status", "message", "payload"} with the HTTP status in `status`, and
  the payloads' shapes below (the full state after initialize and advance,
  {} once a time period has ended, `set_scenario`'s five keys, ...).

Two clients, each making the calls its original makes in the order it
makes them:
1. examples/python/interface.py (`control_test`): select, name, inputs,
   measurements, scenario with a time period (its initialization), step,
   GET scenario, then advance until the period's end answers {}, with a
   forecast before each control step, then kpi, results of every point,
   stop;
2. BOPTEST-Gym (ibpsa/project1-boptest-gym, boptestGymEnv.py): stop of a
   previous test, select, name, measurements, forecast_points, inputs,
   GET step, GET scenario; reset: initialize, PUT step, its PUT /scenario
   without a testid (a 404 at BOPTEST too); each step: advance with
   `<input>_u` and `<input>_activate` = 1.0, kpi for the reward, results
   for the regressive states and a forecast for the predictive ones; stop.

Every body is checked against BOPTEST's shape. Exits non-zero with the
first difference.

Usage: boptest_reference_clients.py URL TESTCASE
"""

import random
import sys

import requests

url, testcase = sys.argv[1], sys.argv[2]
TIMEOUT = 60
ENVELOPE = {"status", "message", "payload"}
SCENARIO_KEYS = {"electricity_price", "time_period", "temperature_uncertainty",
                 "solar_uncertainty", "seed"}
KPI_KEYS = {"tdis_tot", "idis_tot", "ener_tot", "cost_tot", "emis_tot",
            "pele_tot", "pgas_tot", "pdih_tot", "time_rat"}
METADATA_KEYS = {"Unit", "Description", "Minimum", "Maximum"}


def fail(what, res):
    sys.exit(f"{what}: HTTP {res.status_code}, body {res.text[:500]!r}")


def payload(res, what):
    """The worker's envelope: status 200 in the body as in the header."""
    if res.status_code != 200:
        fail(what, res)
    body = res.json()
    if not isinstance(body, dict) or set(body) != ENVELOPE:
        fail(f"{what}: not the worker's envelope", res)
    if body["status"] != 200 or not isinstance(body["message"], str):
        fail(f"{what}: the envelope's status or message", res)
    return body["payload"]


def is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def check_metadata(points, what):
    for name, meta in points.items():
        if not isinstance(meta, dict) or set(meta) != METADATA_KEYS:
            sys.exit(f"{what}: {name}'s metadata {meta!r} is not {sorted(METADATA_KEYS)}")


def check_state(y, measurements, inputs, what):
    """The full current state (testcase.py's _get_full_current_state)."""
    expected = {"time"} | set(measurements) | set(inputs)
    if not isinstance(y, dict) or set(y) != expected:
        missing = expected - set(y) if isinstance(y, dict) else expected
        extra = set(y) - expected if isinstance(y, dict) else set()
        sys.exit(f"{what}: the state's points: missing {sorted(missing)}, extra {sorted(extra)}")
    bad = [k for k, v in y.items() if not is_number(v)]
    if bad:
        sys.exit(f"{what}: not numbers: {bad}")


def check_series(p, names, length, what):
    if set(p) != set(names) | {"time"}:
        sys.exit(f"{what}: points {sorted(p)}, asked {sorted(names)} and time")
    for k, v in p.items():
        if not isinstance(v, list) or len(v) != length or not all(is_number(x) for x in v):
            sys.exit(f"{what}: {k} is not a list of {length} numbers")


def select():
    res = requests.post(f"{url}/testcases/{testcase}/select", timeout=TIMEOUT)
    body = res.json()
    if res.status_code != 200 or set(body) != {"testid"} or not isinstance(body["testid"], str):
        fail("select: expected {\"testid\": ...} unwrapped", res)
    return body["testid"]


def stop(testid):
    res = requests.put(f"{url}/stop/{testid}", timeout=TIMEOUT)
    if res.status_code != 200 or res.text != "OK":
        fail("stop: expected a bare 200 (OK)", res)
    gone = requests.get(f"{url}/kpi/{testid}", timeout=TIMEOUT)
    body = gone.json()
    if gone.status_code != 400 or "errors" not in body or not body["errors"][0]["msg"]:
        fail("a stopped test: expected express-validator's 400", gone)


def zones_of(inputs):
    return sorted({n[len("oveHeaZon_"):-len("_u")] for n in inputs
                   if n.startswith("oveHeaZon_") and n.endswith("_u")})


def web_layer():
    """The web layer's own answers, before any test runs."""
    res = requests.get(f"{url}/testcases", timeout=TIMEOUT)
    listed = res.json()
    if res.status_code != 200 or not isinstance(listed, list) or \
            not all(isinstance(t, dict) and "testcaseid" in t for t in listed):
        fail("GET /testcases: expected a bare list of {\"testcaseid\"}", res)
    if testcase not in [t["testcaseid"] for t in listed]:
        sys.exit(f"{testcase} not in {listed}")
    version = payload(requests.get(f"{url}/version", timeout=TIMEOUT), "version")
    if not isinstance(version.get("version"), str):
        sys.exit(f"version: {version!r}")
    res = requests.post(f"{url}/testcases/no_such_case/select", timeout=TIMEOUT)
    if res.status_code != 404:
        fail("select of an unknown test case: expected 404", res)
    # The async form answers the same {"testid"}, and the test then runs.
    res = requests.post(f"{url}/testcases/{testcase}/select-async", timeout=TIMEOUT)
    body = res.json()
    if res.status_code != 200 or set(body) != {"testid"}:
        fail("select-async", res)
    status = requests.get(f"{url}/status/{body['testid']}", timeout=TIMEOUT)
    if status.status_code != 200 or status.json() not in ("Queued", "Running"):
        fail("GET /status: expected a JSON string", status)
    stop(body["testid"])


def interface_py():
    """examples/python/interface.py's control_test, with a time period scenario
    (its controller: a proportional heat on each zone, from the forecast's
    lower comfort bound)."""
    testid = select()
    name = payload(requests.get(f"{url}/name/{testid}", timeout=TIMEOUT), "name")
    if set(name) != {"name"}:
        sys.exit(f"name: {name!r}")
    inputs = payload(requests.get(f"{url}/inputs/{testid}", timeout=TIMEOUT), "inputs")
    measurements = payload(requests.get(f"{url}/measurements/{testid}", timeout=TIMEOUT),
                           "measurements")
    check_metadata(inputs, "inputs")
    check_metadata(measurements, "measurements")
    scenario = {"time_period": "peak_heat_day", "electricity_price": "highly_dynamic"}
    set_scenario = payload(requests.put(f"{url}/scenario/{testid}", json=scenario,
                                        timeout=TIMEOUT), "scenario")
    if set(set_scenario) != SCENARIO_KEYS:
        sys.exit(f"PUT /scenario: keys {sorted(set_scenario)}")
    res = set_scenario["time_period"]
    check_state(res, measurements, inputs, "scenario's time_period")
    start_time = int(res["time"])
    final_time = 10e9
    step = 3600
    control_step = payload(requests.put(f"{url}/step/{testid}", json={"step": step},
                                        timeout=TIMEOUT), "step")
    if control_step != {"step": step}:
        sys.exit(f"PUT /step: {control_step!r}")
    got = requests.get(f"{url}/scenario/{testid}", timeout=TIMEOUT).json()
    if set(got) != ENVELOPE or set(got["payload"]) != SCENARIO_KEYS or \
            got["payload"]["time_period"] != "peak_heat_day":
        sys.exit(f"GET /scenario: {got!r}")
    zones = zones_of(inputs)
    u = {}
    y = res
    steps = 0
    total_time_steps = int((365 * 24 * 3600) / step)
    for _ in range(total_time_steps):
        y = payload(requests.post(f"{url}/advance/{testid}", json=u, timeout=TIMEOUT), "advance")
        if not y:
            break
        check_state(y, measurements, inputs, "advance")
        steps += 1
        if y["time"] != start_time + steps * step:
            sys.exit(f"advance {steps}: time {y['time']}, expected {start_time + steps * step}")
        lower = [f"LowerSetp[{z}]" for z in zones]
        forecast = payload(requests.put(f"{url}/forecast/{testid}",
                                        json={"point_names": lower, "horizon": step,
                                              "interval": step}, timeout=TIMEOUT), "forecast")
        check_series(forecast, lower, 2, "forecast")
        u = {}
        for z in zones:
            error = forecast[f"LowerSetp[{z}]"][0] + 1.0 - y[f"reaTZon_{z}_y"]
            u[f"oveHeaZon_{z}_u"] = min(max(1000.0 * error, 0.0),
                                        inputs[f"oveHeaZon_{z}_u"]["Maximum"])
            u[f"oveHeaZon_{z}_activate"] = 1
    if steps != 14 * 24:
        sys.exit(f"the two weeks' time period ran {steps} one-hour steps")
    kpi = payload(requests.get(f"{url}/kpi/{testid}", timeout=TIMEOUT), "kpi")
    if set(kpi) != KPI_KEYS or not (kpi["ener_tot"] > 0 and kpi["cost_tot"] > 0):
        sys.exit(f"kpi: {kpi!r}")
    points = list(measurements.keys()) + list(inputs.keys())
    results = payload(requests.put(f"{url}/results/{testid}",
                                   json={"point_names": points, "start_time": start_time,
                                         "final_time": final_time}, timeout=TIMEOUT), "results")
    # Every stored row from the period's start on: at least one a step.
    check_series(results, points, len(results["time"]), "results")
    if len(results["time"]) < steps + 1 or results["time"][0] != start_time or \
            results["time"][-1] != start_time + steps * step:
        sys.exit(f"results: {len(results['time'])} rows from {results['time'][0]}")
    stop(testid)
    return steps


def gym():
    """BOPTEST-Gym's BoptestGymEnv: its constructor, reset and 192 steps of
    15 minutes, actions drawn at random within the inputs' limits as an
    exploring agent's are, plus one past the maximum (held to it)."""
    # The constructor stops the test of an environment made before it.
    previous = select()
    try:
        requests.put(f"{url}/stop/{previous}", timeout=TIMEOUT)
    except requests.RequestException:
        pass
    testid = select()
    payload(requests.get(f"{url}/name/{testid}", timeout=TIMEOUT), "name")
    measurements = payload(requests.get(f"{url}/measurements/{testid}", timeout=TIMEOUT),
                           "measurements")
    predictive = payload(requests.get(f"{url}/forecast_points/{testid}", timeout=TIMEOUT),
                         "forecast_points")
    inputs = payload(requests.get(f"{url}/inputs/{testid}", timeout=TIMEOUT), "inputs")
    step_def = payload(requests.get(f"{url}/step/{testid}", timeout=TIMEOUT), "step")
    scenario_def = payload(requests.get(f"{url}/scenario/{testid}", timeout=TIMEOUT), "scenario")
    if not is_number(step_def) or set(scenario_def) != SCENARIO_KEYS:
        sys.exit(f"step {step_def!r}, scenario {scenario_def!r}")
    zones = zones_of(inputs)
    actions = [f"oveHeaZon_{z}_u" for z in zones]
    regressive = [f"reaTZon_{zones[0]}_y"]
    forecasted = ["TDryBul", f"LowerSetp[{zones[0]}]"]
    if not all(p in predictive for p in forecasted):
        sys.exit(f"forecast points {sorted(predictive)}")
    start_time, warmup_period, step_period = 20 * 86400, 86400, 900
    predictive_period, regressive_period = 3 * 3600, 3600
    # reset()
    res = payload(requests.put(f"{url}/initialize/{testid}",
                               json={"start_time": int(start_time),
                                     "warmup_period": int(warmup_period)},
                               timeout=TIMEOUT), "initialize")
    check_state(res, measurements, inputs, "initialize")
    if res["time"] != start_time:
        sys.exit(f"initialize: time {res['time']}")
    requests.put(f"{url}/step/{testid}", json={"step": int(step_period)}, timeout=TIMEOUT)
    wrong = requests.put(f"{url}/scenario", json={"electricity_price": "dynamic"},
                         timeout=TIMEOUT)
    if wrong.status_code != 404:
        fail("PUT /scenario without a testid: expected 404", wrong)
    rng = random.Random(3)
    objective = 0.0
    for k in range(192):
        u = {}
        for act in actions:
            low, high = inputs[act]["Minimum"], inputs[act]["Maximum"]
            u[act] = float(high * 1.5 if k == 7 else rng.uniform(low, high))
            u[act.replace("_u", "_activate")] = float(1)
        res = requests.post(f"{url}/advance/{testid}", json=u, timeout=TIMEOUT).json()["payload"]
        check_state(res, measurements, inputs, f"advance {k}")
        if res["time"] != start_time + (k + 1) * step_period:
            sys.exit(f"advance {k}: time {res['time']}")
        for act in actions:
            held = min(u[act], inputs[act]["Maximum"])
            if abs(res[act] - held) > 1e-9 or res[act.replace("_u", "_activate")] != 1:
                sys.exit(f"advance {k}: {act} {res[act]}, sent {u[act]}")
        kpis = requests.get(f"{url}/kpi/{testid}", timeout=TIMEOUT).json()["payload"]
        if set(kpis) != KPI_KEYS:
            sys.exit(f"kpi: {kpis!r}")
        integrand = kpis["cost_tot"] + kpis["tdis_tot"]
        if integrand < objective - 1e-12:
            sys.exit(f"step {k}: the KPIs' sum fell from {objective} to {integrand}")
        objective = integrand
        end_hist = int(res["time"] - step_period)
        start_hist = max(int(res["time"] - regressive_period), 0)
        if start_hist < end_hist:
            r = requests.put(f"{url}/results/{testid}",
                             json={"point_names": regressive, "start_time": start_hist,
                                   "final_time": end_hist}, timeout=20)
            r.raise_for_status()
            past = r.json()["payload"]
            check_series(past, regressive, len(past["time"]), "regressive results")
            if past["time"][0] < start_hist or past["time"][-1] > end_hist:
                sys.exit(f"results outside [{start_hist}, {end_hist}]: {past['time']}")
        f = requests.put(f"{url}/forecast/{testid}",
                         json={"point_names": forecasted, "horizon": int(predictive_period),
                               "interval": int(step_period)}, timeout=20)
        f.raise_for_status()
        check_series(f.json()["payload"], forecasted,
                     int(predictive_period / step_period) + 1, "forecast")
    stop(testid)
    return 192


web_layer()
print("interface.py steps", interface_py())
print("gym steps", gym())
