"""Tests of saved runs (maglev.io): Result → netCDF → Result loses nothing (channels bit for
bit, names, events, meta with its dataclasses, arrays and complex poles, summary, status,
diagnostics, warnings), the model and seeds are kept so the run can be reproduced, bad files
are refused naming the path, and models pickle (also to worker processes)."""

from __future__ import annotations

import concurrent.futures
import copy
import dataclasses
import json
import math
import multiprocessing
import pickle
import subprocess
import sys

import maglev
import numpy as np
import pytest
import xarray as xr
from maglev import InvalidParameterError, Model
from maglev.control import Reference
from maglev.io import load, load_model, load_spec, save_result
from maglev.result import ARRAY_CHANNELS
from maglev.scenarios import conveyor_liftoff, conveyor_running
from maglev.scenarios.conveyor import liftoff_model

LIFTOFF = {"t_end": 2.0, "t_up": (0.2, 0.5), "t_down": (1.6, 1.8)}
DT = 5e-4  # s: within the core's RK4 step check (StepSizeWarning) of the rigid conveyor
DT_SECONDARY = 2.5e-4  # s: the same for the stiffer modes of the secondary suspension
MAGNET_CHANNELS = ARRAY_CHANNELS


def run(case: str) -> maglev.Result:
    if case == "liftoff":
        return conveyor_liftoff(dt=DT, **LIFTOFF)
    if case == "running":
        return conveyor_running(t_end=0.1, irregularity_seed=7, dt=DT)
    if case == "secondary":
        return conveyor_liftoff(secondary_stiffness=25e3, dt=DT_SECONDARY, **LIFTOFF)
    raise AssertionError(case)


@pytest.fixture(scope="module", params=["liftoff", "running", "secondary"])
def case(request):
    return request.param, run(request.param)


def assert_same(a, b, where="meta"):
    """Deep equality that also checks types, dtypes, read-only flags and NaNs."""
    assert type(a) is type(b), f"{where}: {type(a)} != {type(b)}"
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, where
        assert a.flags.writeable == b.flags.writeable, where
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"), where
    elif isinstance(a, np.generic):
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), where
    elif dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{k}]")
    elif isinstance(a, float):
        assert (math.isnan(a) and math.isnan(b)) or (
            a == b and math.copysign(1, a) == math.copysign(1, b)
        ), where
    elif isinstance(a, complex):
        assert_same(a.real, b.real, where)
        assert_same(a.imag, b.imag, where)
    elif isinstance(a, Model):
        assert a.spec == b.spec, where
    else:
        assert a == b, where


def assert_same_result(r: maglev.Result, back: maglev.Result) -> None:
    for key in MAGNET_CHANNELS:
        a, b = getattr(r, key), getattr(back, key)
        assert a.shape == b.shape and a.dtype == b.dtype, key
        assert np.array_equal(a, b), key
    assert back.body_names == r.body_names
    for body in r.body_names:
        assert list(back.bodies[body]) == list(r.bodies[body]), body
        for key, a in r.bodies[body].items():
            assert np.array_equal(a, back.bodies[body][key]), (body, key)
    for names in ("magnet_names", "stop_names", "element_names", "state_names"):
        assert getattr(back, names) == getattr(r, names), names
    assert back.events == r.events
    assert (back.n_steps, back.n_rejected, back.wall_time) == (r.n_steps, r.n_rejected, r.wall_time)
    assert_same(r.meta, back.meta)
    assert back.summary() == r.summary()
    for extra in ("status", "diagnostics", "warnings"):
        if getattr(r, extra, None) is not None:
            assert_same(getattr(r, extra), getattr(back, extra), extra)


def test_round_trip_loses_nothing(case, tmp_path):
    name, r = case
    path = save_result(r, tmp_path / f"{name}.nc")
    assert path == tmp_path / f"{name}.nc" and path.is_file()
    back = load(path)
    assert_same_result(r, back)
    assert back.t.flags.writeable is False
    assert [p.name for p in tmp_path.iterdir()] == [f"{name}.nc"]  # no temporary file left


def test_the_cases_cover_every_kind_of_channel(case):
    """The round trip above is only as good as its cases: between them they have stops,
    force elements, several bodies, angular accelerations, events and meta arrays."""
    name, r = case
    assert r.t.size > 50 and r.state.shape[1] > 0
    assert "angular_acceleration" in r.bodies[r.body_names[0]]
    assert isinstance(r.meta["reference"], Reference)
    if name == "secondary":
        assert len(r.body_names) == 5 and r.element_force.shape[1] == 8
    if name == "running":
        assert isinstance(r.meta["sensor_acceleration"], np.ndarray)
        assert type(r.meta["profiles"]["left"]).__name__ == "Profile"
    else:
        assert len(r.events) >= 8 and r.stop_force.shape[1] >= 4


def test_status_diagnostics_and_warnings_round_trip(tmp_path):
    from maglev.result import RunStatus

    r = run("liftoff")
    assert r.status.completed and r.status.time == LIFTOFF["t_end"]
    assert r.diagnostics["max_penetration"].shape == (len(r.stop_names),)
    assert r.diagnostics["never_lifted"].dtype == bool
    back = load(save_result(r, tmp_path / "run.nc"))
    assert back.status == r.status
    assert_same(r.diagnostics, back.diagnostics, "diagnostics")
    # a run that stopped early, with warnings: kept as they are
    r.status = RunStatus("unstable", 0.75, "integrator", "state past a divergence bound Ω")
    r.warnings = ["SaturationWarning: front_left saturated 40 % of its on-time", ""]
    back = load(save_result(r, tmp_path / "stopped.nc"))
    assert back.status == r.status and not back.status.completed
    assert back.warnings == r.warnings
    assert back.summary() == r.summary() and "STOPPED EARLY" in back.summary()
    ds = xr.load_dataset(tmp_path / "stopped.nc", engine="h5netcdf")
    assert (ds.attrs["status_kind"], ds.attrs["status_time"]) == ("unstable", 0.75)


def test_file_layout_is_readable_without_maglev(tmp_path):
    r = run("running")
    path = save_result(r, tmp_path / "run.nc")
    ds = xr.load_dataset(path, engine="h5netcdf")
    assert ds.attrs["maglev_format"] == "maglev saved run"
    assert ds.attrs["maglev_version"] == maglev.__version__
    assert ds["gap"].dims == ("time", "magnet")
    assert ds["gap"].attrs["units"] == "m"
    assert ds["position"].dims == ("time", "body", "axis")
    assert list(ds["magnet"].values) == r.magnet_names
    assert list(ds["state_entry"].values) == r.state_names
    np.testing.assert_array_equal(ds["gap"].values, r.gap)
    np.testing.assert_array_equal(
        ds["meta.sensor_acceleration"].values, r.meta["sensor_acceleration"]
    )
    assert ds.attrs["meta_irregularity_seed"] == 7
    assert ds.attrs["meta_design.mass"] == 280.0
    assert ds.attrs["meta_scenario"] == "conveyor_running"
    seeds = json.loads(ds.attrs["seeds_json"])
    assert seeds["meta.irregularity_seed"] == 7
    assert seeds["meta.design.noise_seed"] == 0


def test_meta_of_every_supported_kind_round_trips(tmp_path):
    r = run("liftoff")
    ro = np.arange(6.0).reshape(2, 3)
    ro.setflags(write=False)
    r.meta["extra"] = {
        "floats": [math.nan, math.inf, -math.inf, -0.0, 1e-310, 0.1],
        "complex": [complex(1.5, -2.0), complex(math.nan, math.inf)],
        "containers": ((1, "a"), {3, 1, 2}, frozenset({"x"}), [], (), {}),
        "int_keys": {1: "one", (2, 3): "pair", None: 0},
        "tag_lookalike": {"__maglev__": "float", "value": "nan"},
        "text": "Ωμ café\n",
        "big_int": 2**80,
        "bytes": b"\x00\xff",
        "np_scalars": [np.float32(1.25), np.int64(-3), np.bool_(True), np.uint8(200)],
        "arrays": {
            "float32": np.linspace(0, 1, 5, dtype=np.float32),
            "int64": np.array([-(2**62), 0, 2**62]),
            "bool": np.array([[True, False], [False, True]]),
            "uint8": np.arange(4, dtype=np.uint8),
            "complex": np.array([1 + 2j, math.nan - 1j]),
            "strings": np.array(["a", "Ωb", ""]),
            "zero_d": np.array(4.5),
            "empty": np.zeros((0, 3)),
            "read_only": ro,
            "nan": np.array([math.nan, 1.0]),
            "same name": np.ones(2),
            "same_name": np.zeros(2),  # both become variable meta.extra.arrays.same_name
        },
        "np_str": np.str_("Ω"),
        "reference": Reference((0.0, 1.0), (3e-3, 5e-3)),
        "none": None,
    }
    back = load(save_result(r, tmp_path / "extra.nc"))
    assert_same(r.meta, back.meta)
    assert back.meta["extra"]["containers"][1] == {1, 2, 3}
    assert back.meta["extra"]["int_keys"][(2, 3)] == "pair"


def test_meta_that_is_not_plain_data_is_refused_naming_it(tmp_path):
    r = run("liftoff")
    r.meta["design"] = dict(r.meta["design"], widget=object())
    with pytest.raises(InvalidParameterError, match=r"meta\['design'\]\['widget'\] = <object"):
        save_result(r, tmp_path / "bad.nc")
    r.meta["design"] = {"masked": np.ma.masked_array([1.0, 2.0], mask=[False, True])}
    with pytest.raises(InvalidParameterError, match=r"meta\['design'\]\['masked'\].*MaskedArray"):
        save_result(r, tmp_path / "bad.nc")
    assert list(tmp_path.iterdir()) == []  # nothing written, not even a partial file


def test_a_dataclass_whose_class_is_gone_loads_as_its_fields(tmp_path):
    r = run("liftoff")
    Local = dataclasses.make_dataclass("Local", [("a", float)])
    Local.__module__ = "not_an_imported_module"
    r.meta["local"] = Local(2.5)
    path = save_result(r, tmp_path / "local.nc")
    with pytest.warns(Warning, match="not_an_imported_module:Local kept as a dict"):
        back = load(path)
    assert back.meta["local"] == {"__class__": "not_an_imported_module:Local", "a": 2.5}


def test_load_of_a_missing_path_names_it(tmp_path):
    missing = tmp_path / "nowhere.nc"
    with pytest.raises(InvalidParameterError, match=r"nowhere\.nc.*no such file"):
        load(missing)
    with pytest.raises(InvalidParameterError, match="it is a directory"):
        load(tmp_path)
    with pytest.raises(InvalidParameterError, match=r"path = 3: must be a file path"):
        load(3)
    with pytest.raises(InvalidParameterError, match=r"must be in an existing directory"):
        save_result(run("liftoff"), tmp_path / "no_dir" / "run.nc")


def test_load_of_a_netcdf_file_that_is_not_a_maglev_run_names_it(tmp_path):
    other = tmp_path / "other.nc"
    xr.Dataset({"x": ("t", np.arange(3.0))}).to_netcdf(other, engine="h5netcdf")
    with pytest.raises(InvalidParameterError, match=r"other\.nc.*no maglev_format attribute"):
        load(other)
    text = tmp_path / "notes.nc"
    text.write_text("not a netCDF file")
    with pytest.raises(InvalidParameterError, match=r"notes\.nc.*could not be read as netCDF-4"):
        load(text)


def test_a_newer_layout_is_refused(tmp_path):
    path = save_result(run("liftoff"), tmp_path / "run.nc")
    ds = xr.load_dataset(path, engine="h5netcdf")
    ds.attrs["maglev_format_version"] = np.int32(99)
    ds.to_netcdf(tmp_path / "newer.nc", engine="h5netcdf")
    with pytest.raises(InvalidParameterError, match="layout version 99 is newer"):
        load(tmp_path / "newer.nc")


def test_replotting_a_loaded_run(tmp_path):
    back = load(save_result(run("liftoff"), tmp_path / "run.nc"))
    fig = back.plot(tmp_path / "liftoff.png")
    assert (tmp_path / "liftoff.png").stat().st_size > 10_000
    assert fig._suptitle.get_text() == back.meta["title"]
    # the gap reference drawn from the loaded meta["reference"]
    lines = [line for ax in fig.axes for line in ax.get_lines()]
    assert len(lines) > len(back.magnet_names)


def test_the_model_from_a_builder_is_kept_and_rebuilds(tmp_path):
    model, _, builder = liftoff_model(t_up=LIFTOFF["t_up"], t_down=LIFTOFF["t_down"], t_end=2.0)
    r = run("liftoff")
    path = save_result(r, tmp_path / "run.nc", model=builder)
    assert load_spec(path) == builder.to_json()
    rebuilt = load_model(path)
    assert rebuilt.state_names == model.state_names
    # maglev.simulate records the spec: a run saved without a model keeps it
    assert load_spec(save_result(r, tmp_path / "own.nc")) == r.model_spec == model.spec
    r.model_spec = None
    assert load_spec(save_result(r, tmp_path / "bare.nc")) is None
    with pytest.raises(InvalidParameterError, match="saved without one"):
        load_model(tmp_path / "bare.nc")


def test_a_spec_the_result_or_its_meta_carries_is_kept(tmp_path):
    model, _, builder = liftoff_model(t_up=LIFTOFF["t_up"], t_down=LIFTOFF["t_down"], t_end=2.0)
    r = run("liftoff")
    r.model_spec = model.spec
    back = load(save_result(r, tmp_path / "own.nc"))
    assert back.model_spec == model.spec and load_spec(tmp_path / "own.nc") == model.spec
    r = run("liftoff")
    r.model_spec = None  # as a Result built by hand, not by maglev.simulate
    r.meta["model"] = model
    path = save_result(r, tmp_path / "meta.nc")
    assert load_spec(path) == model.spec
    back = load(path)
    assert isinstance(back.meta["model"], Model) and back.meta["model"].spec == model.spec
    assert back.model_spec is None
    del r.meta["model"]
    r.meta["model_spec"] = builder.to_json()
    path = save_result(r, tmp_path / "meta_spec.nc")
    assert load_spec(path) == builder.to_json()
    assert "meta_model_spec" not in xr.load_dataset(path, engine="h5netcdf").attrs


def test_a_model_of_another_run_is_refused(tmp_path):
    model, *_ = liftoff_model(t_up=LIFTOFF["t_up"], t_down=LIFTOFF["t_down"], t_end=2.0)
    other = run("liftoff")
    other.stop_names = [*other.stop_names[:-1], "another_stop"]  # not this model's stops
    with pytest.raises(InvalidParameterError, match="must be the model of this run"):
        save_result(other, tmp_path / "x.nc", model=model)
    with pytest.raises(InvalidParameterError, match="must be a maglev.Model"):
        save_result(run("liftoff"), tmp_path / "y.nc", model=42)


def test_a_saved_run_reproduces(tmp_path):
    model, _, _ = liftoff_model(t_up=LIFTOFF["t_up"], t_down=LIFTOFF["t_down"], t_end=2.0)
    r = run("liftoff")
    path = save_result(r, tmp_path / "run.nc", model=model)
    back = load(path)
    again = maglev.simulate(
        load_model(path),
        t_end=back.meta["t_end"],
        dt=back.meta["dt"],
        output_rate=1.0 / back.meta["output_dt"],
        method=back.meta["method"],
        y0=back.state[0],
    )
    for key in MAGNET_CHANNELS:
        assert np.array_equal(getattr(again, key), getattr(r, key)), key
    assert again.events == r.events


def raw_without_wall_time(model: Model) -> dict:
    raw = model.simulate(t_end=0.05, dt=DT, output_dt=1e-3)
    raw.pop("wall_time")
    return raw


def test_models_pickle_by_their_description():
    model, *_ = liftoff_model(t_up=(0.01, 0.02), t_down=(0.03, 0.04), t_end=0.05)
    clone = pickle.loads(pickle.dumps(model))
    assert clone is not model and clone.spec == model.spec
    assert_same(raw_without_wall_time(model), raw_without_wall_time(clone), "raw")
    assert copy.deepcopy(model).spec == model.spec


def test_models_go_to_worker_processes():
    model, *_ = liftoff_model(t_up=(0.01, 0.02), t_down=(0.03, 0.04), t_end=0.05)
    here = maglev.simulate(model, t_end=0.05, dt=DT)
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: nothing inherited
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=context) as pool:
        futures = [pool.submit(maglev.simulate, model, t_end=0.05, dt=DT) for _ in range(2)]
        results = [f.result(timeout=300) for f in futures]
    for there in results:
        for key in MAGNET_CHANNELS:
            assert np.array_equal(getattr(there, key), getattr(here, key)), key
        assert there.events == here.events


def test_importing_maglev_io_is_light_and_enough_to_pickle_models():
    """``import maglev.io`` registers the pickling of models without NumPy, xarray or HDF5
    (maglev/__init__ may import it eagerly), and a model pickled there rebuilds here."""
    code = (
        "import pickle, sys\n"
        "import maglev.io\n"
        "heavy = [m for m in ('numpy', 'xarray', 'h5py', 'h5netcdf') if m in sys.modules]\n"
        "model = maglev.Model.from_json(SPEC)\n"
        "sys.stdout.buffer.write(pickle.dumps((heavy, model)))\n"
    )
    model, _, builder = liftoff_model(t_up=(0.01, 0.02), t_down=(0.03, 0.04), t_end=0.05)
    out = subprocess.run(
        [sys.executable, "-c", f"SPEC = {builder.to_json()!r}\n" + code],
        capture_output=True,
        check=True,
        timeout=120,
    ).stdout
    heavy, clone = pickle.loads(out)
    assert heavy == []
    assert clone.spec == builder.to_json()
    assert_same(raw_without_wall_time(model), raw_without_wall_time(clone), "raw")
