"""The Parquet files of the corpus, made from data.csv beside this script with
pyarrow (`python3 make_parquet.py` here): each holds one column of a type that
fsid's reader does not take, or an extra column of such a type that nobody
asks for."""
import decimal

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv
import pyarrow.parquet as pq

data = pyarrow.csv.read_csv("data.csv")


def replaced(name, column):
    i = data.schema.get_field_index(name)
    return data.set_column(i, name, column)


def save(name, table):
    pq.write_table(table, name, compression="zstd")


q = data["Q_living"].to_pylist()
save(
    "data_q_decimal.parquet",
    replaced("Q_living", pa.array([decimal.Decimal(f"{v:.2f}") for v in q], pa.decimal128(9, 2))),
)
save("data_q_uint16.parquet", replaced("Q_living", pc.cast(pc.round(data["Q_living"]), pa.uint16())))
save("data_ta_int8.parquet", replaced("Ta", pc.cast(pc.round(data["Ta"]), pa.int8())))
t = data["T_living"].to_pylist()
save("data_t_struct.parquet", replaced("T_living", pa.array([{"value": v} for v in t])))
note = pa.array([{"by": "a logger", "ok": True}] * len(data))
save("data_note_struct.parquet", data.append_column("note", note))
