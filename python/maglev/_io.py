"""Implementation of the saved runs of :mod:`maglev.io` (imported on first save or load, so
that ``import maglev.io``, which registers the pickling of models, stays light)."""

from __future__ import annotations

import base64
import dataclasses
import importlib
import json
import math
import os
import re
import sys
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from maglev._maglev import InvalidParameterError, Model, __version__
from maglev.io import FORMAT, FORMAT_VERSION, _model_spec
from maglev.result import MAGNET_CHANNELS as _MAGNET_CHANNELS

_ENGINE = "h5netcdf"
#: Key marking a tagged value in the JSON of ``meta`` (see :func:`_Encoder.encode`).
_TAG = "__maglev__"

_BODY_CHANNELS = (
    "position",
    "quaternion",
    "velocity",
    "angular_velocity",
    "acceleration",
    "angular_acceleration",
    "euler",
)
_BODY_LAST_DIM = {"quaternion": "component", "euler": "angle"}
_AXES = ("x", "y", "z")
_QUAT = ("w", "x", "y", "z")
_ANGLES = ("roll", "pitch", "yaw")
#: Fields of :class:`maglev.result.RunStatus`, in the order of the core's raw status tuple.
_STATUS_FIELDS = ("kind", "time", "element", "message")
_COMPRESS = {"zlib": True, "complevel": 4, "shuffle": True}
_EXTRA_UNITS = {
    "element_force": ("N", "world force of each force element on its marker i"),
    "element_moment": ("N m", "world moment of each force element on its marker i"),
    "state": ("SI", "state vector [q | v | x] (unit of each entry by its kind)"),
}


# ---- tagged JSON of meta ---------------------------------------------------------------------
def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")


def _float(x: float) -> Any:
    if math.isfinite(x):
        return x
    return {_TAG: "float", "value": repr(x)}  # 'nan', 'inf', '-inf'


class _Encoder:
    """Plain data → JSON-able data; real numeric arrays go to ``arrays`` (netCDF variables).

    Supported: None, bool, int, float (non-finite tagged), complex, str, bytes, list, tuple,
    set, frozenset, dict (non-str keys tagged), NumPy arrays and scalars, dataclass instances
    (by their class path and all their fields) and :class:`maglev.Model` (by its spec).
    Anything else is refused, naming where it sits, so that nothing is lost silently.
    """

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.arrays: dict[str, np.ndarray] = {}

    def _variable_name(self, path: list[str]) -> str:
        stem = ".".join(re.sub(r"[^A-Za-z0-9_\-]+", "_", p) or "_" for p in path)
        name = f"{self.prefix}.{stem}" if stem else self.prefix
        base, k = name, 1
        while name in self.arrays:
            name, k = f"{base}~{k}", k + 1
        return name

    def encode(self, value: Any, path: list[str]) -> Any:
        if value is None or type(value) in (bool, str):
            return value
        if type(value) is np.ndarray:  # not subclasses (a masked array would lose its mask)
            return self._array(value, path)
        if isinstance(value, np.generic):
            return {
                _TAG: "scalar",
                "dtype": value.dtype.str,
                "data": _b64(np.asarray(value).tobytes()),
            }
        kind = type(value)
        if kind is int:
            return value
        if kind is float:
            return _float(value)
        if kind is complex:
            return {_TAG: "complex", "real": _float(value.real), "imag": _float(value.imag)}
        if kind is bytes:
            return {_TAG: "bytes", "data": _b64(value)}
        if kind is list:
            return [self.encode(v, [*path, str(k)]) for k, v in enumerate(value)]
        if kind in (tuple, set, frozenset):
            items = value if kind is tuple else sorted(value, key=repr)
            return {
                _TAG: kind.__name__,
                "items": [self.encode(v, [*path, str(k)]) for k, v in enumerate(items)],
            }
        if kind is dict:
            if all(type(k) is str for k in value) and _TAG not in value:
                return {k: self.encode(v, [*path, k]) for k, v in value.items()}
            return {
                _TAG: "dict",
                "items": [
                    [self.encode(k, [*path, f"key{j}"]), self.encode(v, [*path, str(k)])]
                    for j, (k, v) in enumerate(value.items())
                ],
            }
        if isinstance(value, Model):
            return {_TAG: "model", "spec": _model_spec(value)}
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return {
                _TAG: "dataclass",
                "class": f"{kind.__module__}:{kind.__qualname__}",
                "fields": {
                    f.name: self.encode(getattr(value, f.name), [*path, f.name])
                    for f in dataclasses.fields(value)
                },
            }
        where = "".join(f"[{p!r}]" for p in path)
        text = " ".join(repr(value).split())
        text = text if len(text) <= 80 else text[:77] + "..."
        raise InvalidParameterError(
            f"{self.prefix}{where} = {text}: must be plain data to be saved (None, bool, int, "
            "float, complex, str, bytes, list, tuple, set, dict, NumPy array or scalar, "
            f"dataclass or maglev.Model), got {kind.__module__}.{kind.__qualname__}"
        )

    def _array(self, a: np.ndarray, path: list[str]) -> dict:
        out: dict[str, Any] = {
            _TAG: "ndarray",
            "dtype": a.dtype.str,
            "shape": list(a.shape),
            "writeable": bool(a.flags.writeable),
        }
        if a.dtype.kind in "biuf" and a.dtype.isnative:
            name = self._variable_name(path)
            self.arrays[name] = a
            out["variable"] = name
        elif a.dtype.kind == "O":
            raise InvalidParameterError(
                f"{self.prefix}{''.join(f'[{p!r}]' for p in path)} = array of dtype object: "
                "must be an array of numbers, booleans or strings to be saved"
            )
        else:  # complex, strings, bytes, dates, non-native byte order: exact bytes inline
            out["data"] = _b64(np.ascontiguousarray(a).tobytes())
        return out


def _warn(message: str) -> None:
    try:
        from maglev.warnings import MaglevWarning as category
    except ImportError:  # pragma: no cover - the warnings module is newer than this file
        category = UserWarning
    warnings.warn(message, category, stacklevel=4)


def _dataclass_class(path: str) -> type | None:
    """The dataclass named ``module:qualname``: maglev's own are imported, others are used only
    if their module is already imported (a saved file never makes Python import a module)."""
    module_name, _, qualname = path.partition(":")
    if module_name == "maglev" or module_name.startswith("maglev."):
        try:
            module = importlib.import_module(module_name)
        except ImportError:
            return None
    else:
        module = sys.modules.get(module_name)
    obj: Any = module
    for part in qualname.split("."):
        obj = getattr(obj, part, None)
    return obj if isinstance(obj, type) and dataclasses.is_dataclass(obj) else None


def _decode(obj: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    if isinstance(obj, list):
        return [_decode(v, arrays) for v in obj]
    if not isinstance(obj, dict):
        return obj
    tag = obj.get(_TAG)
    if tag is None:
        return {k: _decode(v, arrays) for k, v in obj.items()}
    if tag == "float":
        return float(obj["value"])
    if tag == "complex":
        return complex(_decode(obj["real"], arrays), _decode(obj["imag"], arrays))
    if tag == "bytes":
        return base64.b64decode(obj["data"])
    if tag in ("tuple", "set", "frozenset"):
        kind = {"tuple": tuple, "set": set, "frozenset": frozenset}[tag]
        return kind(_decode(v, arrays) for v in obj["items"])
    if tag == "dict":
        return {_decode(k, arrays): _decode(v, arrays) for k, v in obj["items"]}
    if tag == "scalar":
        data = np.frombuffer(base64.b64decode(obj["data"]), dtype=np.dtype(obj["dtype"]))
        return data[0]
    if tag == "ndarray":
        dtype = np.dtype(obj["dtype"])
        if "variable" in obj:
            a = np.array(arrays[obj["variable"]], dtype=dtype)
        else:
            a = np.frombuffer(base64.b64decode(obj["data"]), dtype=dtype).copy()
        a = a.reshape(obj["shape"])
        a.setflags(write=bool(obj.get("writeable", True)))
        return a
    if tag == "model":
        return Model.from_json(obj["spec"])
    if tag == "dataclass":
        fields = {k: _decode(v, arrays) for k, v in obj["fields"].items()}
        cls = _dataclass_class(obj["class"])
        if cls is not None:
            try:
                init = {f.name for f in dataclasses.fields(cls) if f.init}
                value = cls(**{k: v for k, v in fields.items() if k in init})
                for k, v in fields.items():
                    if k not in init:
                        object.__setattr__(value, k, v)
                return value
            except Exception as exc:  # noqa: BLE001 - any failure: keep the fields
                reason = f"rebuilding it failed ({type(exc).__name__}: {exc})"
        else:
            reason = "its class is not available (import its module first)"
        _warn(f"saved {obj['class']} kept as a dict of its fields: {reason}")
        return {"__class__": obj["class"], **fields}
    raise ValueError(f"unknown tag {tag!r} in a saved maglev run")


def _dumps(obj: Any) -> str:
    return json.dumps(obj, allow_nan=False, ensure_ascii=False)


# ---- what to record -------------------------------------------------------------------------
def _seeds(obj: Any, path: str, out: dict[str, Any]) -> None:
    """Every ``*seed*`` entry (int or None) found in nested dicts, lists and dataclasses."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        obj = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            sub = f"{path}.{k}" if path else str(k)
            if "seed" in str(k).lower() and (
                v is None or (isinstance(v, int | np.integer) and not isinstance(v, bool))
            ):
                out[sub] = None if v is None else int(v)
            else:
                _seeds(v, sub, out)
    elif isinstance(obj, list | tuple):
        for k, v in enumerate(obj):
            _seeds(v, f"{path}[{k}]", out)


def _scalar_attrs(obj: Mapping[str, Any], prefix: str, out: dict[str, Any]) -> None:
    """Readable copies of the scalar entries of ``meta`` (nested dicts flattened with dots)."""
    for k, v in obj.items():
        name = f"{prefix}{k}"
        if type(k) is not str or name == "meta_model_spec":  # the spec is the model_spec variable
            continue
        if isinstance(v, bool | np.bool_):
            out[name] = np.int8(v)
        elif isinstance(v, str):
            out[name] = str(v)  # also numpy.str_
        elif isinstance(v, int) and not -(2**63) <= v < 2**63:
            out[name] = str(v)  # beyond netCDF's 64-bit integers (exact in meta_json)
        elif isinstance(v, int | float | np.integer | np.floating):
            out[name] = v
        elif type(v) is dict:
            _scalar_attrs(v, f"{name}.", out)


def _spec_of(model: Any) -> str:
    """The JSON description of ``model``: a Model (its spec), a ModelBuilder or a JSON str."""
    if isinstance(model, Model):
        return _model_spec(model)
    if isinstance(model, str):
        text = model
    elif hasattr(model, "to_json") and callable(model.to_json):
        text = model.to_json()
    else:
        raise InvalidParameterError(
            f"model = {model!r:.80}: must be a maglev.Model, a maglev.ModelBuilder or its JSON "
            "description (str)"
        )
    try:
        json.loads(text)
    except ValueError as exc:
        raise InvalidParameterError(
            f"model = {text[:60]!r}...: must be a JSON model description ({exc})"
        ) from None
    return text


def _check_model(model: Any, result: Any) -> None:
    if not isinstance(model, Model):
        return
    for what in ("magnet_names", "stop_names"):
        mine, theirs = list(getattr(model, what)), list(getattr(result, what))
        if mine != theirs:
            raise InvalidParameterError(
                f"model = <maglev.Model>: must be the model of this run, but its {what} "
                f"{mine} differ from the result's {theirs}"
            )


# ---- save ------------------------------------------------------------------------------------
def _check_path(path: Any) -> Path:
    if not isinstance(path, str | os.PathLike):
        raise InvalidParameterError(f"path = {path!r}: must be a file path (str or os.PathLike)")
    return Path(path)


def _str_array(names: list[str]) -> np.ndarray:
    return np.array(names, dtype=str) if names else np.zeros(0, dtype="<U1")


def _dataset(result: Any, model: Any = None):
    """The :class:`xarray.Dataset` written by :func:`save_result`."""
    import platform

    import xarray as xr

    from maglev.result import _DESCRIPTIONS, UNITS

    def attrs(key: str) -> dict[str, str]:
        if key in _EXTRA_UNITS:
            unit, text = _EXTRA_UNITS[key]
            return {"units": unit, "long_name": text}
        return {"units": UNITS[key], "long_name": _DESCRIPTIONS[key]}

    n = result.t.shape[0]
    data: dict[str, Any] = {}
    for key in _MAGNET_CHANNELS:
        data[key] = (("time", "magnet"), np.asarray(getattr(result, key)), attrs(key))
    first = result.bodies[result.body_names[0]]
    for key in _BODY_CHANNELS:
        if key not in first:
            continue
        width = 4 if key == "quaternion" else 3
        stacked = np.stack([result.bodies[b][key] for b in result.body_names], axis=1)
        stacked = stacked.reshape(n, len(result.body_names), width)
        data[key] = (("time", "body", _BODY_LAST_DIM.get(key, "axis")), stacked, attrs(key))
    data["euler"][2]["note"] = "derived from quaternion (recomputed on load)"
    data["stop_force"] = (("time", "stop"), np.asarray(result.stop_force), attrs("stop_force"))
    data["state"] = (("time", "state_entry"), np.asarray(result.state), attrs("state"))
    for key in ("element_force", "element_moment"):
        data[key] = (("time", "element", "axis"), np.asarray(getattr(result, key)), attrs(key))
    data["event_time"] = (
        ("event",),
        np.array([e.time for e in result.events], dtype=float),
        {"units": "s", "long_name": "time of the event"},
    )
    data["event_kind"] = (("event",), _str_array([e.kind for e in result.events]))
    data["event_element"] = (("event",), _str_array([e.element for e in result.events]))

    run_warnings = getattr(result, "warnings", None)
    if run_warnings is not None:
        data["warnings"] = (
            ("warning",),
            _str_array([str(w) for w in run_warnings]),
            {"long_name": "warnings issued for the run"},
        )

    meta_enc = _Encoder("meta")
    meta_json = _dumps(meta_enc.encode(dict(result.meta), []))
    data["meta_json"] = (
        (),
        meta_json,
        {"long_name": "Result.meta as tagged JSON (see docs/saved_runs.md)"},
    )
    arrays = dict(meta_enc.arrays)

    spec = None
    own_spec = getattr(result, "model_spec", None)  # a Result that carries its model's spec
    if model is not None:
        spec = _spec_of(model)
    elif isinstance(own_spec, str):
        spec = own_spec
    elif isinstance(result.meta.get("model"), Model):
        spec = _model_spec(result.meta["model"])
    elif isinstance(result.meta.get("model_spec"), str):
        spec = result.meta["model_spec"]
    if spec is not None:
        data["model_spec"] = (
            (),
            spec,
            {"long_name": "JSON description of the model (maglev.Model.from_json)"},
        )

    ds_attrs: dict[str, Any] = {
        "maglev_format": FORMAT,
        "maglev_format_version": np.int32(FORMAT_VERSION),
        "maglev_version": __version__,
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "title": str(result.meta.get("title", "maglev run")),
        "n_steps": np.int64(result.n_steps),
        "n_rejected": np.int64(result.n_rejected),
        "wall_time": float(result.wall_time),
        "wall_time_units": "s",
        "real_time_factor": float(result.real_time_factor),
        "frames": "world frame: x along the track, y to the left, z up",
        "state_names_given": np.int8(len(result.state_names) == result.state.shape[1]),
        "has_model_spec": np.int8(spec is not None),
        "result_model_spec": np.int8(isinstance(own_spec, str)),
    }
    status = getattr(result, "status", None)
    if status is not None:
        fields = {f: getattr(status, f) for f in _STATUS_FIELDS}
        ds_attrs["status_json"] = _dumps(_Encoder("status").encode(fields, []))
        ds_attrs.update({f"status_{k}": v for k, v in fields.items()})
    diagnostics = getattr(result, "diagnostics", None)
    if diagnostics is not None:
        diag_enc = _Encoder("diagnostics")
        ds_attrs["diagnostics_json"] = _dumps(diag_enc.encode(diagnostics, []))
        arrays.update(diag_enc.arrays)
    seeds: dict[str, Any] = {}
    _seeds(result.meta, "meta", seeds)
    if spec is not None:
        try:
            _seeds(json.loads(spec), "model", seeds)
        except ValueError:  # pragma: no cover - _spec_of checked it
            pass
    ds_attrs["seeds_json"] = _dumps(seeds)
    _scalar_attrs(result.meta, "meta_", ds_attrs)

    encoding: dict[str, dict[str, Any]] = {}
    for name, a in arrays.items():
        dims = tuple(f"{name}_dim{k}" for k in range(a.ndim))
        data[name] = (dims, a, {"long_name": f"array of {name.split('.')[0]} (see meta_json)"})
    for name, var in data.items():
        value = np.asarray(var[1])
        if value.dtype.kind == "f":
            encoding[name] = {"_FillValue": None}
            if value.size > 0 and value.ndim > 0:
                encoding[name].update(_COMPRESS)
    coords = {
        "time": ("time", np.asarray(result.t), {"units": "s", "long_name": "time"}),
        "magnet": ("magnet", _str_array(result.magnet_names)),
        "body": ("body", _str_array(result.body_names)),
        "axis": ("axis", np.array(_AXES)),
        "component": ("component", np.array(_QUAT)),
        "angle": ("angle", np.array(_ANGLES)),
        "stop": ("stop", _str_array(result.stop_names)),
        "element": ("element", _str_array(result.element_names)),
    }
    if ds_attrs["state_names_given"]:
        coords["state_entry"] = ("state_entry", _str_array(result.state_names))
    encoding["time"] = {"_FillValue": None}
    ds = xr.Dataset(data_vars=data, coords=coords, attrs=ds_attrs)
    return ds, encoding


def save_result(result: Any, path: str | os.PathLike, model: Any = None) -> Path:
    """See :func:`maglev.io.save_result`."""
    import tempfile

    path = _check_path(path)
    directory = path.parent
    if not directory.is_dir():
        raise InvalidParameterError(
            f"path = {str(path)!r}: must be in an existing directory ({str(directory)!r} is not)"
        )
    _check_model(model, result)
    ds, encoding = _dataset(result, model)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine=_ENGINE, encoding=encoding)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# ---- load ------------------------------------------------------------------------------------
def _open(path: Any):
    import xarray as xr

    path = _check_path(path)
    if not path.is_file():
        raise InvalidParameterError(
            f"path = {str(path)!r}: must be an existing maglev saved run (.nc file); "
            + ("it is a directory" if path.exists() else "no such file")
        )
    try:
        ds = xr.load_dataset(path, engine=_ENGINE, decode_times=False, decode_timedelta=False)
    except (OSError, ValueError) as exc:
        raise InvalidParameterError(
            f"path = {str(path)!r}: must be a maglev saved run (a netCDF-4 file written by "
            f"Result.save); it could not be read as netCDF-4 ({exc})"
        ) from None
    if ds.attrs.get("maglev_format") != FORMAT:
        raise InvalidParameterError(
            f"path = {str(path)!r}: must be a maglev saved run (written by Result.save); this "
            "netCDF file has no maglev_format attribute"
        )
    version = int(ds.attrs.get("maglev_format_version", 0))
    if version > FORMAT_VERSION:
        raise InvalidParameterError(
            f"path = {str(path)!r}: saved-run layout version {version} is newer than this "
            f"maglev ({__version__}) reads (<= {FORMAT_VERSION}); upgrade maglev"
        )
    return path, ds


def _variables(ds, prefix: str) -> dict[str, np.ndarray]:
    return {
        str(name): ds[name].values
        for name in ds.data_vars
        if str(name).startswith(prefix + ".") or str(name) == prefix
    }


def _names(ds, dim: str) -> list[str]:
    return [str(x) for x in ds[dim].values] if dim in ds.coords else []


def load(path: str | os.PathLike):
    """See :func:`maglev.io.load`."""
    from maglev.result import Result

    path, ds = _open(path)
    raw: dict[str, Any] = {"t": ds["time"].values}
    for key in _MAGNET_CHANNELS:
        raw[key] = ds[key].values
    for key in _BODY_CHANNELS:
        if key != "euler" and key in ds:
            raw[f"body_{key}"] = ds[key].values
    for key in ("stop_force", "state", "element_force", "element_moment"):
        raw[key] = ds[key].values
    raw["events"] = [
        (float(t), str(k), str(e))
        for t, k, e in zip(
            ds["event_time"].values,
            ds["event_kind"].values,
            ds["event_element"].values,
            strict=True,
        )
    ]
    raw["n_steps"] = int(ds.attrs["n_steps"])
    raw["n_rejected"] = int(ds.attrs["n_rejected"])
    raw["wall_time"] = float(ds.attrs["wall_time"])
    # Status, diagnostics and warnings go through from_raw like the core's, so that they are
    # built the same way (RunStatus, read-only diagnostic arrays).
    if "status_json" in ds.attrs:
        status = _decode(json.loads(ds.attrs["status_json"]), {})
        raw["status"] = tuple(status[f] for f in _STATUS_FIELDS)
    if "diagnostics_json" in ds.attrs:
        raw["diagnostics"] = _decode(
            json.loads(ds.attrs["diagnostics_json"]), _variables(ds, "diagnostics")
        )
    if "warnings" in ds:
        raw["warnings"] = [str(w) for w in ds["warnings"].values]
    meta = _decode(json.loads(str(ds["meta_json"].values.item())), _variables(ds, "meta"))
    result = Result.from_raw(
        raw,
        _names(ds, "magnet"),
        _names(ds, "body"),
        meta,
        stop_names=_names(ds, "stop"),
        element_names=_names(ds, "element"),
        state_names=_names(ds, "state_entry") if int(ds.attrs["state_names_given"]) else None,
    )
    if int(ds.attrs.get("result_model_spec", 0)):
        result.model_spec = str(ds["model_spec"].values.item())
    return result


def load_spec(path: str | os.PathLike) -> str | None:
    """See :func:`maglev.io.load_spec`."""
    _, ds = _open(path)
    return str(ds["model_spec"].values.item()) if "model_spec" in ds else None


def load_model(path: str | os.PathLike) -> Model:
    """See :func:`maglev.io.load_model`."""
    spec = load_spec(path)
    if spec is None:
        raise InvalidParameterError(
            f"path = {str(path)!r}: must hold the model's description to rebuild it, but the "
            "run was saved without one (save it with model=...)"
        )
    return Model.from_json(spec)
