#!/usr/bin/env python3
"""Two model.json files of `fsid fit` on the same data, zone by zone and
structure by structure: every lnL that moved by more than 1e-6, every zone
whose chosen structure or nesting flag changed, and the optimizer's
iterations over every start of every structure (work that does not depend
on the machine's load).

    python3 scripts/compare_models.py before.json after.json
"""
import json
import sys


def main(before_path, after_path):
    before = json.load(open(before_path))
    after = json.load(open(after_path))
    worst = 0.0
    iterations = [0, 0]
    for zone, za in before["zones"].items():
        zb = after["zones"][zone]
        if za["chosen"] != zb["chosen"]:
            print(f"{zone}: chosen {za['chosen']} -> {zb['chosen']}")
        if za.get("nesting_ok") != zb.get("nesting_ok"):
            print(f"{zone}: nesting_ok {za.get('nesting_ok')} -> {zb.get('nesting_ok')}")
        for ca, cb in zip(za["attempts"], zb["attempts"]):
            for k, c in enumerate((ca, cb)):
                iterations[k] += sum(s["iterations"] for s in c.get("starts", []))
            d = cb["log_likelihood"] - ca["log_likelihood"]
            if abs(d) > 1e-6:
                print(f"{zone:9s} {ca['structure']:10s} lnL {ca['log_likelihood']:.4f} -> "
                      f"{cb['log_likelihood']:.4f} ({d:+.4f})")
            worst = min(worst, d)
    print(f"largest fall in lnL {worst:.6f}; iterations {iterations[0]} -> {iterations[1]}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: compare_models.py before.json after.json")
    main(sys.argv[1], sys.argv[2])
