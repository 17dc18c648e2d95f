"""The EMS urban car's parameter file and its loader (maglev.vehicles.params): the packaged
defaults against the reference data sheet for the seed-000 car, round trips, overrides, and a
refusal naming the file and the key for each kind of bad input."""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
import tomllib
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from maglev import InvalidParameterError
from maglev.vehicles import DEFAULT_VEHICLE_FILE, VehicleParams, load_vehicle
from maglev.vehicles.params import OPTIONAL_DEFAULTS, parameter_keys, parameter_unit

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "vehicle_parameters.md"


@cache
def _defaults() -> VehicleParams:
    return load_vehicle()


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)  # nan, inf and -inf are TOML floats too


def _write(path: Path, data: dict) -> Path:
    """``data`` ({section: {key: value}}, any values) as a TOML file."""
    lines = []
    for section, table in data.items():
        if isinstance(table, dict):
            lines.append(f"[{section}]")
            lines += [f"{k} = {_toml(v)}" for k, v in table.items()]
        else:
            lines.insert(0, f"{section} = {_toml(table)}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


# ---- the defaults --------------------------------------------------------------------------------
def test_defaults_match_the_data_sheet():
    p = _defaults()
    assert p.total_mass == pytest.approx(26_000.0, abs=1.0)
    assert p.side_frame_mass == pytest.approx(900.0)
    assert p.car.body_mass == pytest.approx(18_800.0)
    assert (p.n_bogies, p.n_side_frames, p.n_magnets, p.n_segments) == (4, 8, 16, 48)
    assert (p.n_air_springs, p.n_anti_roll_beams, p.n_traction_rods) == (16, 16, 8)
    assert p.magnet_load == pytest.approx(15.94e3, rel=1e-3)
    bounce = math.sqrt(16 * 8.0e4 / 18_800.0) / (2 * math.pi)
    assert p.body_bounce_frequency == pytest.approx(bounce)
    assert p.body_bounce_frequency == pytest.approx(1.3, rel=0.02)
    assert p.side_frame.track_gauge == 1.85
    assert p.magnet.nominal_gap == 0.010
    assert p.magnet.current_limit == 55.0
    assert p.anti_roll_beam.count == 4 and p.traction_rod.count == 2
    assert p.control.q == (1e8, 1e3, 1.0) and p.control.r == 1e-3


def test_defaults_of_the_optional_keys_and_the_source():
    p = _defaults()
    assert p.car.name == "ems_urban" and p.magnet.table == "ems_u_magnet"
    assert p.car.body_inertia is None and p.control.sample_period is None
    assert Path(p.source).name == "ems_urban_car.toml"
    assert load_vehicle(str(DEFAULT_VEHICLE_FILE)) == p


def test_layout_and_inertia_of_the_defaults():
    p = _defaults()
    assert p.bogie_positions == pytest.approx((4.5, 1.5, -1.5, -4.5))
    assert p.magnet_positions == pytest.approx((0.7, -0.7))
    assert p.segment_positions == pytest.approx((1.3 / 3, 0.0, -1.3 / 3))
    assert p.lateral_positions == pytest.approx((0.925, -0.925))
    m, (a, b, c) = 18_800.0, (12.0, 2.7, 2.5)
    box = (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)
    assert p.body_inertia_diag == pytest.approx(box)
    given_inertia = p.replace({"car.body_inertia": np.array([2.0e4, 2.3e5, 2.4e5])})
    assert given_inertia.body_inertia_diag == (2.0e4, 2.3e5, 2.4e5)
    assert given_inertia.replace({"car.body_inertia": None}) == p  # back to the box
    assert p.side_frame_inertia_diag[1] == pytest.approx(900.0 * (2.8**2 + 0.4**2) / 12)


# ---- round trips ---------------------------------------------------------------------------------
def test_round_trip_through_a_dict_and_through_toml(tmp_path):
    p = _defaults()
    data = p.to_dict()
    assert "body_inertia" not in data["car"] and "sample_period" not in data["control"]
    again = VehicleParams.from_dict(data)
    assert again == p and again.source == "<dict>"
    assert VehicleParams.from_dict(tomllib.loads(p.to_toml())) == p
    changed = p.replace({"control.sample_period": 2e-4, "car.body_inertia": [1.0, 1.0, 1.5]})
    path = tmp_path / "saved.toml"
    path.write_text(changed.to_toml(), encoding="utf-8")
    assert load_vehicle(path) == changed != p


# ---- overrides -----------------------------------------------------------------------------------
def test_overrides_change_the_counts_and_the_layout():
    p = load_vehicle(
        overrides={"car.n_bogies": 5, "side_frame.magnets": 3, "magnet.pole_length": 0.9}
    )
    assert (p.n_bogies, p.n_side_frames, p.n_magnets) == (5, 10, 30)
    assert p.bogie_positions == pytest.approx((6.0, 3.0, 0.0, -3.0, -6.0))
    xs = p.magnet_positions
    assert len(xs) == 3 and sum(xs) == pytest.approx(0.0, abs=1e-12)
    assert xs == pytest.approx(tuple(-x for x in reversed(xs)))  # symmetric
    assert all(abs(x) + 0.9 / 2 <= 2.8 / 2 + 1e-12 for x in xs)  # inside the frame
    assert xs[0] - xs[1] == pytest.approx(2.8 / 3) and xs[1] - xs[2] == pytest.approx(2.8 / 3)
    assert p.magnet_load == pytest.approx(p.total_mass * 9.80665 / 30)
    assert (
        _defaults().replace({"car.n_bogies": 5, "side_frame.magnets": 3, "magnet.pole_length": 0.9})
        == p
    )


def test_an_override_of_one_magnet_more_needs_shorter_magnets():
    with pytest.raises(InvalidParameterError, match=r"magnet\.pole_length = 1\.3: must be <="):
        load_vehicle(overrides={"side_frame.magnets": 3})


def test_an_override_names_itself_in_the_message():
    with pytest.raises(
        InvalidParameterError,
        match=r"^ems_urban_car\.toml \(override\): magnet\.segments = 0: must be an integer >= 1",
    ):
        load_vehicle(overrides={"magnet.segments": 0})


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        ({"n_bogies": 5}, r"overrides key 'n_bogies': must be 'section\.key'"),
        ({"car.n_bogies.x": 5}, r"overrides key 'car\.n_bogies\.x'"),
        ({"car.n_bogie": 5}, r"car\.n_bogie is not a parameter .*did you mean car\.n_bogies\?"),
        ({"guidance.stiffness": 1.0}, r"\[guidance\] is not a section"),
        ({"car.body_mass": None}, r"car\.body_mass = None: a required key has no default"),
        ({"car.n_bogies": 6}, r"car\.n_bogies = 6: must be such that"),
    ],
)
def test_bad_overrides_are_refused_by_key(overrides, expected):
    with pytest.raises(InvalidParameterError, match=expected):
        load_vehicle(overrides=overrides)


STIFFNESSES = [
    "anti_roll_beam.stiffness",
    "air_spring.vertical_stiffness",
    "air_spring.lateral_stiffness",
    "traction_rod.stiffness",
]


@settings(max_examples=60, deadline=None)
@given(
    key=st.sampled_from(STIFFNESSES),
    value=st.floats(min_value=1e-6, max_value=1e12, allow_nan=False, allow_infinity=False),
)
def test_any_positive_stiffness_round_trips(key, value):
    p = _defaults().replace({key: value})
    section, name = key.split(".")
    assert getattr(getattr(p, section), name) == value
    assert VehicleParams.from_dict(p.to_dict()) == p
    assert VehicleParams.from_dict(tomllib.loads(p.to_toml())) == p
    assert (p == _defaults()) == (value == getattr(getattr(_defaults(), section), name))


# ---- bad files -----------------------------------------------------------------------------------
def _set(key: str, value):
    def change(data):
        if "." not in key:  # a whole section
            data[key] = value
            return
        section, name = key.split(".")
        data.setdefault(section, {})[name] = value

    return change


def _drop(key: str):
    def change(data):
        if "." in key:
            section, name = key.split(".")
            del data[section][name]
        else:
            del data[key]

    return change


BAD = {
    "missing key": (_drop("car.body_mass"), r"car\.body_mass is missing \(required, kg\)"),
    "missing count": (
        _drop("side_frame.magnets"),
        r"side_frame\.magnets is missing \(required, an integer\)",
    ),
    "missing section": (_drop("propulsion"), r"\[propulsion\] is missing"),
    "unknown key": (
        _set("air_spring.stiffnes", 1.0),
        r"air_spring\.stiffnes is not a parameter \(known: count, vertical_stiffness.*"
        r"did you mean air_spring\.\w+_stiffness\?",
    ),
    "key of another section": (
        _set("air_spring.pole_width", 0.03),
        r"air_spring\.pole_width is not a parameter .*pole_width is a parameter of \[magnet\]",
    ),
    "unknown section": (_set("guidance.stiffness", 1.0), r"\[guidance\] is not a section"),
    "section not a table": (_set("car", 5), r"car = 5: must be a table"),
    "string for a number": (
        _set("magnet.resistance", "1.0"),
        r"magnet\.resistance = '1\.0': must be a real number \[Ω\]",
    ),
    "float for a count": (
        _set("side_frame.magnets", 2.0),
        r"side_frame\.magnets = 2\.0: must be an integer >= 1",
    ),
    "bool for a count": (_set("car.n_bogies", True), r"car\.n_bogies = True: must be an integer"),
    "bool for a number": (
        _set("air_spring.height", True),
        r"air_spring\.height = True: must be a real number",
    ),
    "negative stiffness": (
        _set("air_spring.vertical_stiffness", -1.0),
        r"air_spring\.vertical_stiffness = -1\.0: must be finite and > 0 N/m",
    ),
    "zero mass": (
        _set("side_frame.structure_mass", 0.0),
        r"side_frame\.structure_mass = 0\.0: must be finite and > 0 kg",
    ),
    "negative damping": (
        _set("traction_rod.damping", -5.0),
        r"traction_rod\.damping = -5\.0: must be finite and >= 0",
    ),
    "negative count": (
        _set("anti_roll_beam.count", -1),
        r"anti_roll_beam\.count = -1: must be an integer >= 0",
    ),
    "no air springs": (
        _set("air_spring.count", 0),
        r"air_spring\.count = 0: must be an integer >= 1",
    ),
    "nan": (_set("magnet.nominal_gap", math.nan), r"magnet\.nominal_gap = nan: must be finite"),
    "inf": (_set("car.body_mass", math.inf), r"car\.body_mass = inf: must be finite"),
    "-inf cg": (
        _set("side_frame.cg_height", -math.inf),
        r"side_frame\.cg_height = -inf: must be finite",
    ),
    "gap out of range": (
        _set("magnet.nominal_gap", 0.06),
        r"magnet\.nominal_gap = 0\.06: must be .*<= 0\.05 m",
    ),
    "short array": (
        _set("car.body_size", [12.0, 2.7]),
        r"car\.body_size = \[12\.0, 2\.7\]: must be an array of 3",
    ),
    "bad element": (
        _set("car.body_size", [12.0, -2.7, 2.5]),
        r"car\.body_size\[1\] = -2\.7: must be finite and > 0 m",
    ),
    "number for an array": (
        _set("side_frame.size", 2.8),
        r"side_frame\.size = 2\.8: must be an array of 3",
    ),
    "zero gap weight": (
        _set("control.q", [0.0, 4e2, 1.0]),
        r"control\.q\[0\] = 0\.0: must be finite and > 0 1/m²",
    ),
    "negative rate weight": (
        _set("control.q", [4e6, -1.0, 1.0]),
        r"control\.q\[1\] = -1\.0: must be .*>= 0 s²/m²",
    ),
    "zero sample period": (
        _set("control.sample_period", 0.0),
        r"control\.sample_period = 0\.0: must be finite and > 0 s",
    ),
    "empty name": (_set("car.name", ""), r"car\.name = '': must be a non-empty string"),
    "number for the table": (
        _set("magnet.table", 3),
        r"magnet\.table = 3: must be a non-empty string",
    ),
    "magnets too long": (
        _set("magnet.pole_length", 1.5),
        r"magnet\.pole_length = 1\.5: must be <= side_frame\.length / side_frame\.magnets = 1\.4 m",
    ),
    "modules overlap": (
        _set("car.bogie_pitch", 2.5),
        r"car\.bogie_pitch = 2\.5: must be >= side_frame\.length = 2\.8 m",
    ),
    "bogies beyond the car": (
        _set("car.n_bogies", 6),
        r"car\.bogie_pitch = 3\.0: must be such that \(car\.n_bogies - 1\) × car\.bogie_pitch"
        r" <= car\.body_size\[0\] = 12 m",
    ),
    "gauge too narrow": (
        _set("side_frame.track_gauge", 0.05),
        r"side_frame\.track_gauge = 0\.05: must be > 2 × magnet\.pole_width",
    ),
    "supply too weak": (
        _set("magnet.current_limit", 400.0),
        r"magnet\.current_limit = 400\.0: must be < magnet\.supply_voltage"
        r" / magnet\.resistance = 330 A",
    ),
    "impossible inertia": (
        _set("car.body_inertia", [1.0, 1.0, 5.0]),
        r"car\.body_inertia = \[1\.0, 1\.0, 5\.0\]: must satisfy the triangle",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_each_bad_file_is_refused_naming_the_file_and_the_key(tmp_path, case):
    change, expected = BAD[case]
    data = copy.deepcopy(_defaults().to_dict())
    change(data)
    path = _write(tmp_path / "bad_vehicle.toml", data)
    with pytest.raises(InvalidParameterError) as info:
        load_vehicle(path)
    message = str(info.value)
    assert message.startswith("bad_vehicle.toml: "), message
    assert re.search(expected, message), message
    # the same data as a dict is refused alike, named "<dict>"
    with pytest.raises(InvalidParameterError, match=r"^<dict>: " + expected):
        VehicleParams.from_dict(tomllib.loads(path.read_text(encoding="utf-8")))


def test_the_written_files_are_valid_when_unchanged(tmp_path):
    path = _write(tmp_path / "good.toml", copy.deepcopy(_defaults().to_dict()))
    assert load_vehicle(path) == _defaults()


def test_a_toml_syntax_error_names_the_file_and_the_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[car]\nname = 'x'\nbody_mass = = 3\n", encoding="utf-8")
    with pytest.raises(
        InvalidParameterError, match=r"^broken\.toml: not valid TOML: .*line 3"
    ) as info:
        load_vehicle(path)
    assert isinstance(info.value.__cause__, tomllib.TOMLDecodeError)


def test_a_missing_file_is_named(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(FileNotFoundError, match="nowhere.toml"):
        load_vehicle(path)


# ---- the file and the docs list every parameter ------------------------------------------------
def _lines_by_key(text: str) -> dict[str, str]:
    """``section.key`` → its line in the file (commented-out optional keys included)."""
    found, section = {}, None
    for line in text.splitlines():
        head = re.match(r"^\[(\w+)\]", line)
        if head:
            section = head.group(1)
            continue
        item = re.match(r"^#?\s*(\w+)\s*=", line)
        if item and section is not None:
            found.setdefault(f"{section}.{item.group(1)}", line)
    return found


def test_every_value_in_the_packaged_file_states_its_unit_and_origin():
    lines = _lines_by_key(DEFAULT_VEHICLE_FILE.read_text(encoding="utf-8"))
    for key in parameter_keys():
        assert key in lines, f"{key} is not in the packaged file"
        comment = lines[key].split("#", 2)[-1]
        unit = parameter_unit(key).split(",")[0]
        assert unit in comment, f"{key}: no unit {unit!r} in {lines[key]!r}"
        if key in OPTIONAL_DEFAULTS:
            assert "optional" in comment, f"{key} is optional: say so in {lines[key]!r}"
        else:
            assert re.search(r"\[[spda]\]", comment), f"{key}: no origin tag in {lines[key]!r}"
    assert set(lines) <= set(parameter_keys())


def test_every_parameter_is_in_the_docs_table():
    text = DOC.read_text(encoding="utf-8")
    for key in parameter_keys():
        assert re.search(rf"^\| `{re.escape(key)}` \|", text, re.M), f"{key} not tabled in docs"


def test_the_package_imports_its_names_lazily():
    code = (
        "import sys, maglev.vehicles as v\n"
        "assert 'maglev.vehicles.params' not in sys.modules\n"
        "assert v.load_vehicle().n_magnets == 16\n"
        "assert 'maglev.vehicles.params' in sys.modules\n"
        "try:\n    v.nothing\nexcept AttributeError:\n    pass\nelse:\n    raise SystemExit(1)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
