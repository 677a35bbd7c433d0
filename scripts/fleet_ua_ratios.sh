#!/bin/bash
# The experiments of docs/benchmarks/2026-12-16.md, "A synthetic fleet (issue 18, item 3)":
# TiTe's 1/(Rie+Rea) over each house's true ua_ambient, and their median.
#   scripts/fleet_ua_ratios.sh DIR [fit options]    e.g. after
#   fsid -q fleet excite 20 --out fleet --seed 1
#   scripts/fleet_ua_ratios.sh fleet                              # the table
#   scripts/fleet_ua_ratios.sh fleet --rename Qg_house=gains_house  # gains hidden
#   fsid -q fleet excite 20 --out f28 --seed 1 --days 28
#   scripts/fleet_ua_ratios.sh f28 --train 1814400..2419200 --validate 2419200..
# Prints: house climate floor_m2 ua_ambient ua identified ratio_ambient ratio_all.
set -euo pipefail
FSID=${FSID:-fsid}
d=$1; shift
tmp=$(mktemp -d)
for f in "$d"/house_*.csv; do
  n=$(basename "$f" .csv)
  "$FSID" -q fit "$f" --zone house --structure TiTe --starts 2 -o "$tmp/$n.json" "$@" >/dev/null
  python3 - "$d" "$n" "$tmp" <<'PY'
import json, sys
d, n, tmp = sys.argv[1:]
m = json.load(open(f"{tmp}/{n}.json"))
t = json.load(open(f"{d}/{n}.truth.json"))
p = m["zones"]["house"]["attempts"][0]["parameters"]
ua = 1 / (p["Rie"]["value"] + p["Rea"]["value"])
print(n, t["climate"], round(t["floor_area"]), round(t["ua_ambient"], 1), round(t["ua"], 1),
      round(ua, 1), round(ua / t["ua_ambient"], 3), round(ua / t["ua"], 3))
PY
done | tee "$tmp/ratios.txt"
sort -n -k7 "$tmp/ratios.txt" | awk '{a[NR]=$7} END {print "median", (a[int((NR+1)/2)]+a[int(NR/2)+1])/2, "min", a[1], "max", a[NR]}'
rm -r "$tmp"
