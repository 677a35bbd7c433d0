#!/usr/bin/env python3
"""The Kalman-updated RMSE of `fsid validate` beside the noise actually drawn.

Usage: updated_vs_noise.py DATA.csv VALIDATE.txt [DATA.csv VALIDATE.txt ...]

DATA.csv is `fsid excite` output (it holds `T_<zone>` and the noise-free
`Ttrue_<zone>`); VALIDATE.txt is the table `fsid validate` printed for a
model fitted on its first half. Prints, per zone, the updated RMSE and the
RMS of `T_zone - Ttrue_zone` over the validation (second) half: what a
filter that adds nothing to the measurement scores (docs/benchmarks/2026-12-16.md, "The
emulator's Kalman-updated RMSE").
"""
import csv
import math
import sys


def realized_noise(path):
    rows = list(csv.DictReader(open(path)))
    half = rows[len(rows) // 2:]
    zones = [c[len("Ttrue_"):] for c in rows[0] if c.startswith("Ttrue_")]
    rms = lambda e: math.sqrt(sum(v * v for v in e) / len(e))
    return {z: rms([float(r["T_" + z]) - float(r["Ttrue_" + z]) for r in half]) for z in zones}


def updated(path):
    scores = {}
    for line in open(path):
        cells = line.split()
        if len(cells) == 8 and cells[0] != "zone":
            scores[cells[0]] = (cells[1], float(cells[5]))
    return scores


def main(args):
    if len(args) < 2 or len(args) % 2:
        sys.exit(__doc__)
    print(f"{'run':<24} {'zone':<10} {'structure':<10} {'updated':>8} {'noise':>8}")
    for data, table in zip(args[::2], args[1::2]):
        noise, scores = realized_noise(data), updated(table)
        for zone, (structure, rmse) in sorted(scores.items()):
            print(f"{table:<24} {zone:<10} {structure:<10} {rmse:8.4f} {noise[zone]:8.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
