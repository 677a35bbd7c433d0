#!/usr/bin/env python3
"""`PUT /results` answers the window asked, and a stopped test's memory goes
back to the system (run by tests/cli/serve.rs against `fsid serve`, whose
process id it is given to read its resident memory from /proc).

One test advanced 60 days in one call (86,400 one-minute rows of every
zone), the results of one point over one day of it (BOPTEST's window: the
rows from start_time to final_time, both included), over all of it, then
stop: the server's resident memory after the stop must be back within a
third of what the test had added.

Usage: boptest_results_memory.py URL TESTCASE PID
"""

import sys
import time

import requests

url, testcase, pid = sys.argv[1], sys.argv[2], sys.argv[3]
DAY = 86400


def rss():
    with open(f"/proc/{pid}/status") as f:
        line = next(l for l in f if l.startswith("VmRSS:"))
    return int(line.split()[1]) * 1024


def payload(res):
    res.raise_for_status()
    return res.json()["payload"]


before = rss()
testid = requests.post(f"{url}/testcases/{testcase}/select", timeout=60).json()["testid"]
payload(requests.put(f"{url}/initialize/{testid}",
                     json={"start_time": 0, "warmup_period": 0}, timeout=60))
payload(requests.put(f"{url}/step/{testid}", json={"step": 60 * DAY}, timeout=60))
y = payload(requests.post(f"{url}/advance/{testid}", json={}, timeout=600))
assert y["time"] == 60 * DAY, y["time"]
inputs = payload(requests.get(f"{url}/inputs/{testid}", timeout=60))
point = sorted(p for p in inputs if p.startswith("oveHeaZon_") and p.endswith("_u"))[0]
day = payload(requests.put(f"{url}/results/{testid}",
                           json={"point_names": [point], "start_time": 10 * DAY,
                                 "final_time": 11 * DAY}, timeout=60))
assert sorted(day) == sorted([point, "time"]), sorted(day)
assert len(day["time"]) == 1441 and len(day[point]) == 1441, len(day["time"])
assert day["time"][0] == 10 * DAY and day["time"][-1] == 11 * DAY, (day["time"][0], day["time"][-1])
# `final_time` as Python's json writes numpy.inf: the web layer's Infinity.
whole = requests.put(f"{url}/results/{testid}", data=(
    '{"point_names": ["%s"], "start_time": 0, "final_time": Infinity}' % point),
    headers={"Content-Type": "application/json"}, timeout=60)
whole = payload(whole)
assert len(whole["time"]) == 60 * 1440 + 1, len(whole["time"])
peak = rss()
res = requests.put(f"{url}/stop/{testid}", timeout=60)
assert res.status_code == 200 and res.text == "OK", res.text
time.sleep(0.5)
after = rss()
added = peak - before
print(f"before {before >> 20} MiB, with the test {peak >> 20} MiB, after stop {after >> 20} MiB")
assert added > 20 << 20, f"the test added only {added} bytes: it tests nothing"
assert after - before < added / 3, f"after stop {after - before} of the {added} bytes are kept"
