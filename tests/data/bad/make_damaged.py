"""The damaged model files and data files of the corpus, made from the good
model.json and data.csv beside this script (see README.md)."""
import copy
import json


def chosen(model):
    zone = model["zones"]["living"]
    return next(a for a in zone["attempts"] if a["structure"] == zone["chosen"])


def save(name, model):
    with open(name, "w") as f:
        json.dump(model, f, indent=1)


def damaged_models(model):
    x = copy.deepcopy(model)
    chosen(x)["state_space"]["a"][0][0] = 0.01
    save("model_unstable.json", x)
    x = copy.deepcopy(model)
    chosen(x)["noise"]["measurement_variance"] = -0.1
    save("model_negative_variance.json", x)
    x = copy.deepcopy(model)
    chosen(x)["noise"]["process_covariance"][0][0] = -1e-5
    save("model_negative_covariance.json", x)
    x = copy.deepcopy(model)
    x["aggregate"]["state_space"]["a"] = [[-1]]
    save("model_aggregate_shape.json", x)
    x = copy.deepcopy(model)
    chosen(x)["state_space"]["a"][0][0] = -1e308
    save("model_huge_entry.json", x)
    x = copy.deepcopy(model)
    chosen(x)["parameters"]["Ci"]["value"] = -1.3e6
    save("model_negative_capacity.json", x)
    x = copy.deepcopy(model)
    x["sampling_time"] = "900"
    save("model_sampling_time_text.json", x)
    x = copy.deepcopy(model)
    x["zones"]["lounge"] = x["zones"].pop("living")
    save("model_zone_renamed.json", x)
    # json.dump cannot repeat a key: the living room written twice by hand,
    # as a merge of two files would.
    x = copy.deepcopy(model)
    living = json.dumps(x["zones"]["living"])
    text = json.dumps(x, indent=1).replace('"zones": {', '"zones": {"living": ' + living + ",", 1)
    with open("model_duplicate_zone.json", "w") as f:
        f.write(text)


def damaged_data(lines):
    header = lines[0]
    j = header.split(",").index("T_living")
    rows = [line.split(",") for line in lines[1:]]
    short = [list(r) for r in rows[:100]]
    short[4][j] = "1e300"
    nan = [list(r) for r in rows]
    for r in nan:
        r[j] = "NaN"
    for name, table in [("data_1e300.csv", short), ("data_living_nan.csv", nan)]:
        with open(name, "w") as f:
            f.write("\n".join([header] + [",".join(r) for r in table]) + "\n")
    # The living room's name lost in an export: a bare `T_`.
    with open("data_bare_T.csv", "w") as f:
        f.write("\n".join([header.replace("T_living,", "T_,", 1)] + lines[1:101]) + "\n")


if __name__ == "__main__":
    with open("model.json") as f:
        damaged_models(json.load(f))
    with open("data.csv") as f:
        damaged_data(f.read().splitlines())
