"""The IEA Annex 58 twin house N2 data (tests/data/measured/twinhouse_n2_exp1,
IDEAS BSD-3) as an fsid CSV: the heated rooms' air temperatures and electric
heating powers, ambient temperature and global horizontal irradiance.

Usage: python3 scripts/twinhouse_csv.py tests/data/measured/twinhouse_n2_exp1/validationdataN2Exp1.txt twinhouse.csv
The columns are 1-based as in ValidationDataN2Exp1.columns.tsv; time stays in
seconds since 1 January 2013 (600 s steps, 21 August to 1 October 2013).
"""
import sys

COLUMNS = {  # fsid name: file column
    "Ta": 36,
    "Isol": 37,
    "T_living": 6,  # at 125 cm
    "Q_living": 20,
    "T_bath": 9,
    "Q_bath": 21,
    "T_child": 10,
    "Q_child": 22,
    "T_kitchen": 11,
    "Q_kitchen": 23,
    "T_doorway": 12,
    "Q_doorway": 25,
    "T_bedroom": 13,
    "Q_bedroom": 26,
}

source, target = sys.argv[1], sys.argv[2]
with open(source) as f, open(target, "w") as out:
    out.write("time," + ",".join(COLUMNS) + "\n")
    for line in f:
        line = line.strip()
        if not line or line.startswith("#") or line.startswith("double"):
            continue
        v = line.split()
        out.write(v[0] + "," + ",".join(v[c - 1] for c in COLUMNS.values()) + "\n")
