"""The one table format of results (``table_io``): what a cell holds and that it reads back."""

import math

from smors_drake.table_io import cell, read_table, write_table


def test_a_row_round_trips_with_nan_a_list_a_string_and_no_value(tmp_path):
    """Floats in full precision (nan and inf included), a list as a YAML flow sequence, a string with the
    CSV's own separators and quotes, '' for None or a missing key; reading and writing again gives the
    same bytes."""
    from pydrake.common.yaml import yaml_load_data

    columns = ["name", "x", "nan", "inf", "values", "text", "none", "missing", "count", "flag"]
    row = {"name": "p0000", "x": 0.1 + 0.2, "nan": math.nan, "inf": -math.inf, "values": [0.55, 1.5e-17, 3.0],
           "text": 'a, "quoted"\nsecond line', "none": None, "count": 3, "flag": True}
    path = write_table(tmp_path / "t.csv", columns, [row])
    (back,) = read_table(path)
    assert list(back) == columns
    assert float(back["x"]) == 0.1 + 0.2  # bit for bit
    assert math.isnan(float(back["nan"])) and float(back["inf"]) == -math.inf
    assert back["values"] == "[0.55, 1.5e-17, 3.0]"
    assert yaml_load_data("v: " + back["values"])["v"] == [0.55, 1.5e-17, 3.0]
    assert back["text"] == row["text"]
    assert back["none"] == back["missing"] == ""
    assert (back["count"], back["flag"]) == ("3", "True")
    again = write_table(tmp_path / "again.csv", columns, [back])
    assert again.read_bytes() == path.read_bytes()


def test_a_cell_of_a_numpy_float_is_its_full_precision_float():
    import numpy as np

    assert cell(np.float64(1) / 3) == repr(1 / 3)
    assert cell([np.float64(0.25), 1]) == "[0.25, 1]"
