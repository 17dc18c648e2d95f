"""Saved runs: a :class:`maglev.Result` to a netCDF-4 file and back (:func:`save_result`,
:func:`load`), with everything needed to re-plot and to reproduce the run; and pickling of
:class:`maglev.Model` by its JSON description, so that models can go to worker processes.

The file layout is described in ``docs/saved_runs.md``. In short: every channel of the
result is a variable along the dimensions ``time`` [s], ``magnet``, ``body``, ``axis``,
``component``, ``angle``, ``stop``, ``element``, ``state_entry``, ``event`` and ``warning``;
``meta`` is kept whole as tagged JSON (the variable ``meta_json``; its real, integer and
boolean arrays as variables ``meta.<path>``), the model's JSON description as the variable
``model_spec``, and the status, diagnostics, package version and seeds as attributes.

The engine is h5netcdf (netCDF-4/HDF5): unlike netCDF-3 (xarray's scipy engine) it keeps
several empty dimensions at once (a run without force elements or events), 64-bit and
unsigned integers, booleans and Unicode names, and it compresses the channels.

Importing this module is light (the standard library's ``copyreg`` and the core): it
registers the pickling of models; NumPy, xarray and h5netcdf load on the first save or load
(the implementation is in ``maglev._io``).
"""

from __future__ import annotations

import copyreg
from typing import TYPE_CHECKING, Any

from maglev._maglev import Model

if TYPE_CHECKING:  # pragma: no cover
    import os
    from pathlib import Path

    from maglev.result import Result

__all__ = ["FORMAT", "FORMAT_VERSION", "load", "load_model", "load_spec", "save_result"]

#: Value of the file attribute ``maglev_format`` that marks a maglev saved run.
FORMAT = "maglev saved run"
#: Layout version of the files written here (attribute ``maglev_format_version``).
FORMAT_VERSION = 1


# ---- Model pickling --------------------------------------------------------------------------
def _model_from_spec(spec: str) -> Model:
    """Rebuilds a pickled :class:`maglev.Model` from its JSON description."""
    return Model.from_json(spec)


def _model_spec(model: Model) -> str:
    """``model.spec``, or a :class:`pickle.PicklingError` saying why there is none."""
    spec = getattr(model, "spec", None)
    if not isinstance(spec, str):
        import pickle

        raise pickle.PicklingError(
            "this maglev core's Model has no JSON description (Model.spec): rebuild the "
            "extension, or send the ModelBuilder's to_json() to the worker instead"
        )
    return spec


def _reduce_model(model: Model):
    return (_model_from_spec, (_model_spec(model),))


copyreg.pickle(Model, _reduce_model)


# ---- saved runs ------------------------------------------------------------------------------
def save_result(result: Result, path: str | os.PathLike, model: Any = None) -> Path:
    """Writes ``result`` to the netCDF-4 file ``path`` (layout: ``docs/saved_runs.md``).

    Everything of the result is kept: every channel, the names, events and solver
    statistics, its status, diagnostics and warnings (when the result has them), ``meta``
    whole (nested dicts, tuples, arrays, dataclasses such as the gap reference, complex
    poles, non-finite floats), the model's JSON description, the package version and the
    seeds found in ``meta`` and in the model. :func:`load` gives back an equal result.

    Parameters
    ----------
    result : maglev.Result
        The run to save.
    path : str or os.PathLike
        File to write (conventionally ``*.nc``), in an existing directory; an existing file
        is replaced. The file is written beside it first and then moved into place, so a
        failed save leaves no partial file.
    model : maglev.Model, maglev.ModelBuilder or str, optional
        The model of the run (or its JSON description), kept so that the run can be
        reproduced (:func:`load_model`). Default None: ``result.model_spec`` (a str) if the
        result carries one, else ``meta["model"]`` (a Model) or ``meta["model_spec"]`` (a
        str) if the run's meta has one, else no model.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    maglev.InvalidParameterError
        If ``path`` is not a path or its directory does not exist, ``model`` is not a model
        of this run, or ``meta`` holds something other than plain data (naming the entry).
    """
    from maglev import _io

    return _io.save_result(result, path, model)


def load(path: str | os.PathLike) -> Result:
    """Reads a run saved by :func:`save_result` (``Result.save``) back into a Result.

    Parameters
    ----------
    path : str or os.PathLike
        The saved run (a netCDF-4 file).

    Returns
    -------
    maglev.Result
        Equal to the saved one: the same channels (bit for bit), names, events, solver
        statistics, ``meta``, and status, diagnostics and warnings when they were saved.

    Raises
    ------
    maglev.InvalidParameterError
        Naming ``path`` when it does not exist, is not a netCDF-4 file, is not a maglev saved
        run, or was written by a newer maglev in a layout this one cannot read.
    """
    from maglev import _io

    return _io.load(path)


def load_spec(path: str | os.PathLike) -> str | None:
    """The model's JSON description saved with a run, or None if it was saved without one.

    Parameters
    ----------
    path : str or os.PathLike
        The saved run (a netCDF-4 file).
    """
    from maglev import _io

    return _io.load_spec(path)


def load_model(path: str | os.PathLike) -> Model:
    """The compiled model of a saved run (``docs/saved_runs.md`` shows how to rerun it).

    Parameters
    ----------
    path : str or os.PathLike
        The saved run (a netCDF-4 file).

    Raises
    ------
    maglev.InvalidParameterError
        If the run was saved without its model (pass ``model=`` to :func:`save_result`).
    """
    from maglev import _io

    return _io.load_model(path)
