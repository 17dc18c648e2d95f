"""The figures say what they show: corners told apart, events and early stops marked, the
running study's specification lines, and one unit per axis on the curve-passage plot.

The inputs are small stand-ins (plain namespaces with the fields the plots read) or one
lift-off run, so every check is about the figure, not the simulation.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import maglev
import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest
from maglev.plot import plot_curve_passage, plot_liftoff, plot_running_study
from maglev.result import Event

MAGNETS = ["front_left", "front_right", "rear_left", "rear_right"]


@pytest.fixture(scope="module")
def liftoff():
    return maglev.scenarios.conveyor_liftoff()


def _vline_positions(ax) -> list[float]:
    """x of every vertical event line (LineCollections drawn by vlines) on ``ax``."""
    xs = []
    for collection in ax.collections:
        for segment in collection.get_segments():
            if len(segment) == 2 and segment[0][0] == segment[1][0]:
                xs.append(float(segment[0][0]))
    return xs


def _texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts]


def test_liftoff_corners_are_told_apart(liftoff):
    fig = plot_liftoff(liftoff)
    ax_gap, ax_cur = fig.axes[:2]
    for ax in (ax_gap, ax_cur):
        lines = [line for line in ax.get_lines() if line.get_label() in MAGNETS]
        assert [line.get_label() for line in lines] == MAGNETS
        looks = {
            (mcolors.to_hex(line.get_color()), str(line.get_linestyle()), line.get_marker())
            for line in lines
        }
        assert len(looks) == 4  # colour, style and marker differ
        assert len({line.get_linestyle() for line in lines}) == 4
        assert len({line.get_marker() for line in lines}) == 4
        widths = [line.get_linewidth() for line in lines]
        assert widths == sorted(widths, reverse=True) and widths[0] > widths[-1]
    # The symmetric conveyor's corners coincide: the figure says so.
    assert any("coincide" in text for text in _texts(ax_gap))
    np.testing.assert_allclose(ax_gap.get_lines()[0].get_ydata(), liftoff.gap[:, 0] * 1e3)


def test_liftoff_events_are_marked_with_kind_and_time(liftoff):
    fig = plot_liftoff(liftoff)
    ax_gap, ax_cur = fig.axes[:2]
    times = sorted({round(e.time, 6) for e in liftoff.events})
    assert len(times) == 2  # lift-off and touchdown, four stops each
    for ax in (ax_gap, ax_cur):
        np.testing.assert_allclose(sorted(_vline_positions(ax)), times)
    labels = _texts(ax_gap)
    assert any(text.startswith("liftoff ×4") and "1.284 s" in text for text in labels)
    assert any(text.startswith("touchdown ×4") and "7.741 s" in text for text in labels)


def _fake_run(events=(), status=None, n=201, spread=0.0):
    t = np.linspace(0.0, 2.0, n)
    gap = 3e-3 + 1e-4 * np.sin(t)[:, None] + spread * np.arange(4)[None, :]
    return SimpleNamespace(
        t=t,
        gap=gap,
        current=np.zeros_like(gap) + np.arange(4)[None, :],
        current_ref=np.zeros_like(gap),
        magnet_names=MAGNETS,
        events=list(events),
        meta={"speed": 3.0, "design": {"gap_nominal": 3e-3}},
        status=status,
    )


def test_an_early_stop_is_marked_once():
    stop = SimpleNamespace(kind="collision", time=1.5, element="front_left", completed=False)
    fig = plot_liftoff(_fake_run(status=stop))
    assert _vline_positions(fig.axes[0]) == [1.5]
    assert any(text.startswith("run stopped: collision") for text in _texts(fig.axes[0]))
    # When the stop is also an event, it is marked once, as the event.
    event = Event(time=1.5, kind="collision", element="front_left")
    fig = plot_liftoff(_fake_run(events=[event], status=stop))
    assert _vline_positions(fig.axes[0]) == [1.5]
    assert [t for t in _texts(fig.axes[0]) if "1.5 s" in t] == ["collision (front_left), 1.5 s"]
    # A completed run adds no mark; distinct corners get no "coincide" note.
    done = SimpleNamespace(kind="completed", time=2.0, element="", completed=True)
    fig = plot_liftoff(_fake_run(status=done, spread=1e-4))
    assert _vline_positions(fig.axes[0]) == []
    assert not any("coincide" in text for text in _texts(fig.axes[0]))


def test_many_events_are_capped_and_counted():
    events = [Event(time=0.01 * k, kind="contact", element=f"s{k}") for k in range(30)]
    fig = plot_liftoff(_fake_run(events=events))
    assert len(_vline_positions(fig.axes[0])) == 12
    assert any("18 more events" in text for text in _texts(fig.axes[0]))


def test_running_study_draws_the_specification_lines():
    table = pd.DataFrame(
        {
            "label": ["no spring", "25 kN/m"],
            "gap_std_mm": [0.12, 0.02],
            "gap_peak_dev_mm": [0.44, 1.3],
            "acceleration_std": [0.64, 0.16],
            "acceleration_peak": [2.03, 0.58],
        }
    )
    study = SimpleNamespace(table=table, window=(1.0, math.inf))
    fig = plot_running_study(study, gap_allowance=1e-3, acceleration_spec=1.0)
    ax_gap, ax_acc = fig.axes[:2]
    for ax, unit, peaks in (
        (ax_gap, "[mm]", [0.44, 1.3]),
        (ax_acc, "[m/s²]", [2.03, 0.58]),
    ):
        assert ax.get_ylabel().endswith(unit)
        spec = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
        assert len(spec) == 1
        np.testing.assert_allclose(spec[0].get_ydata(), [1.0, 1.0])
        markers = [line for line in ax.get_lines() if line.get_marker() == "D"]
        np.testing.assert_allclose(markers[0].get_ydata(), peaks)
        assert ax.get_ylim()[1] > max(peaks)  # every peak and the line are on the axis
    assert _texts(ax_gap) == ["pass", "fail"]
    assert _texts(ax_acc) == ["fail", "pass"]
    assert "±1 mm" in ax_gap.get_legend().get_texts()[1].get_text()


def test_curve_passage_has_one_unit_per_axis_and_marks_events():
    curve = maglev.guideway.curve(30.0, 6.0, 10.0, speed=3.0, lead_in=4.0, lead_out=6.0)
    stopped = SimpleNamespace(kind="unstable", time=1.8, element="integrator", completed=False)
    runs = {"rigid": _fake_run(status=stopped), "secondary": _fake_run()}
    fig = plot_curve_passage(curve, runs, start=1.0)
    plan, profile, cant, first, second = fig.axes
    assert plan.get_ylabel() == "y [m]"
    assert profile.get_ylabel() == "curvature [1/km]"
    assert cant.get_ylabel() == "cant [°]"
    np.testing.assert_allclose(
        np.max(np.abs(cant.get_lines()[0].get_ydata())), 1.75, rtol=0.02
    )  # degrees, not tenths
    for ax in (first, second):
        assert ax.get_ylabel() == "gap − 3 mm [mm]"
        assert len({line.get_marker() for line in ax.get_lines()[:4]}) == 4
    # The stop at t = 1.8 s is marked at the car's station 1 + 3 · 1.8 m.
    assert _vline_positions(first) == pytest.approx([1.0 + 3.0 * 1.8])
    assert _vline_positions(second) == []
