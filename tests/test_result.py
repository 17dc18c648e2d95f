"""Tests of maglev.result.Result (from a fake raw dict) and of the lift-off figure."""

from __future__ import annotations

import math

import numpy as np
import pytest
from maglev.control import liftoff_reference
from maglev.plot import plot_liftoff, reference_gap
from maglev.result import Event, Result, quaternion_to_euler

MAGNETS = ["front_left", "front_right", "rear_left", "rear_right"]
BODIES = ["car_body", "magnet_fl"]
N = 6


def qmul(p, q):
    """Hamilton product of quaternions [w, x, y, z]."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ]
    )


def axis_quat(axis, angle):
    q = np.zeros(4)
    q[0] = math.cos(angle / 2)
    q[1 + "xyz".index(axis)] = math.sin(angle / 2)
    return q


def zyx_quat(roll, pitch, yaw):
    """q = q_z(yaw) ⊗ q_y(pitch) ⊗ q_x(roll), i.e. R = Rz Ry Rx."""
    return qmul(axis_quat("z", yaw), qmul(axis_quat("y", pitch), axis_quat("x", roll)))


def quat_matrix(q):
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


ANGLES = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0], [-0.5, 0.4, -2.0]])


def fake_raw(n=N, m=4, b=2, s=4):
    """A raw dict as the binding returns it: n samples, m magnets, b bodies, s stops."""
    t = np.linspace(0.0, 1.0, n)
    k = np.arange(n)[:, None]
    quat = np.zeros((n, b, 4))
    quat[..., 0] = 1.0
    for i in range(n):
        quat[i, 0] = zyx_quat(*ANGLES[i % len(ANGLES)])
    return {
        "t": t,
        "gap": 3e-3 + 1e-4 * k + 1e-5 * np.arange(m),
        "gap_rate": np.full((n, m), 1e-3),
        "current": 0.5 * k + np.arange(m),
        "current_ref": 0.5 * k + np.arange(m) + 0.1,
        "force": np.full((n, m), 686.7),
        "body_position": np.arange(n * b * 3, dtype=float).reshape(n, b, 3),
        "body_quaternion": quat,
        "body_velocity": np.ones((n, b, 3)),
        "body_angular_velocity": np.zeros((n, b, 3)),
        "body_acceleration": np.full((n, b, 3), -9.81),
        "stop_force": np.zeros((n, s)),
        "events": [(0.9, "landed", "rear_left"), (0.25, "control_on", "")],
        "n_steps": 1000,
        "n_rejected": 3,
        "wall_time": 0.004,
    }


@pytest.fixture
def result():
    meta = {"mass": 280.0, "method": "rk4", "reference": liftoff_reference(t_end=10.0)}
    return Result.from_raw(fake_raw(), MAGNETS, BODIES, meta)


def test_shapes_and_views(result):
    raw = fake_raw()
    assert result.t.shape == (N,)
    for key in ("gap", "gap_rate", "current", "current_ref", "force"):
        assert getattr(result, key).shape == (N, 4)
        np.testing.assert_array_equal(getattr(result, key), raw[key])
    for key in ("position", "velocity", "angular_velocity", "acceleration"):
        assert getattr(result, key).shape == (N, 3)
        np.testing.assert_array_equal(getattr(result, key), raw[f"body_{key}"][:, 0])
    assert result.quaternion.shape == (N, 4)
    assert result.euler.shape == (N, 3)
    assert set(result.bodies) == set(BODIES)
    np.testing.assert_array_equal(
        result.bodies["magnet_fl"]["position"], raw["body_position"][:, 1]
    )
    assert result.bodies["magnet_fl"]["euler"].shape == (N, 3)
    assert result.stop_force.shape == (N, 4)
    assert result.stop_names == ["stop0", "stop1", "stop2", "stop3"]
    assert result.magnet_names == MAGNETS
    assert result.n_steps == 1000 and result.n_rejected == 3
    assert result.wall_time == pytest.approx(0.004)
    assert result.real_time_factor == pytest.approx(1.0 / 0.004)
    assert result.meta["mass"] == 280.0


def test_arrays_are_copied_and_read_only():
    raw = fake_raw()
    r = Result.from_raw(raw, MAGNETS, BODIES, {})
    raw["gap"][:] = 0.0
    assert np.all(r.gap > 0)
    with pytest.raises(ValueError):
        r.gap[0, 0] = 1.0


def test_events_sorted_and_typed(result):
    assert result.events == [Event(0.25, "control_on", ""), Event(0.9, "landed", "rear_left")]
    assert "rear_left" in str(result.events[1])


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda raw: raw.pop("gap"), "gap"),
        (lambda raw: raw.__setitem__("current", np.zeros((N, 3))), "current"),
        (lambda raw: raw.__setitem__("body_quaternion", np.zeros((N, 2, 3))), "body_quaternion"),
        (lambda raw: raw.__setitem__("t", np.zeros((N, 1))), "t"),
        (lambda raw: raw.pop("wall_time"), "wall_time"),
        (lambda raw: raw.__setitem__("events", [(1.0, "x")]), "events"),
    ],
)
def test_from_raw_rejects_bad_raw(change, key):
    raw = fake_raw()
    change(raw)
    with pytest.raises(ValueError, match=key):
        Result.from_raw(raw, MAGNETS, BODIES, {})


def test_from_raw_rejects_bad_names():
    with pytest.raises(ValueError, match="magnet_names"):
        Result.from_raw(fake_raw(), ["a", "a", "b", "c"], BODIES, {})
    with pytest.raises(ValueError, match="body_names"):
        Result.from_raw(fake_raw(), MAGNETS, [], {})
    with pytest.raises(ValueError, match="stop_names"):
        Result.from_raw(fake_raw(), MAGNETS, BODIES, {}, stop_names=["only_one"])
    with pytest.raises(TypeError):
        Result()


def test_euler_of_known_quaternions():
    h = math.sqrt(0.5)
    cases = {
        (1.0, 0.0, 0.0, 0.0): (0.0, 0.0, 0.0),
        (h, 0.0, 0.0, h): (0.0, 0.0, math.pi / 2),  # 90° about z: pure yaw
        (h, h, 0.0, 0.0): (math.pi / 2, 0.0, 0.0),  # 90° about x: pure roll
        (math.cos(0.15), 0.0, math.sin(0.15), 0.0): (0.0, 0.3, 0.0),  # 0.3 rad about y
        (0.0, 0.0, 0.0, 1.0): (0.0, 0.0, math.pi),  # half turn about z
        (2.0, 0.0, 0.0, 0.0): (0.0, 0.0, 0.0),  # not normalised
    }
    for q, angles in cases.items():
        np.testing.assert_allclose(quaternion_to_euler(q), angles, atol=1e-12, err_msg=str(q))
    # a composed rotation, built by hand as q_z(yaw) q_y(pitch) q_x(roll)
    for roll, pitch, yaw in ANGLES:
        got = quaternion_to_euler(zyx_quat(roll, pitch, yaw))
        np.testing.assert_allclose(got, [roll, pitch, yaw], atol=1e-12)


def test_euler_rebuilds_the_rotation_matrix():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(200, 4))
    e = quaternion_to_euler(q)
    assert np.all(np.abs(e[:, 1]) <= math.pi / 2)
    for qi, (roll, pitch, yaw) in zip(q, e, strict=True):
        r_euler = rot("z", yaw) @ rot("y", pitch) @ rot("x", roll)
        np.testing.assert_allclose(r_euler, quat_matrix(qi), atol=1e-9)


def test_result_euler_matches_angles(result):
    np.testing.assert_allclose(result.euler[:3], ANGLES, atol=1e-12)
    np.testing.assert_allclose(result.bodies["magnet_fl"]["euler"], 0.0, atol=1e-15)


def test_to_xarray(result):
    ds = result.to_xarray()
    assert ds.sizes["time"] == N
    assert ds.sizes["magnet"] == 4 and ds.sizes["body"] == 2 and ds.sizes["axis"] == 3
    assert ds["gap"].dims == ("time", "magnet")
    assert ds["position"].dims == ("time", "body", "axis")
    assert ds["quaternion"].dims == ("time", "body", "component")
    assert ds["euler"].dims == ("time", "body", "angle")
    assert ds["stop_force"].dims == ("time", "stop")
    assert list(ds["magnet"].values) == MAGNETS
    assert list(ds["body"].values) == BODIES
    assert list(ds["axis"].values) == ["x", "y", "z"]
    units = {
        "gap": "m",
        "gap_rate": "m/s",
        "current": "A",
        "current_ref": "A",
        "force": "N",
        "position": "m",
        "velocity": "m/s",
        "angular_velocity": "rad/s",
        "acceleration": "m/s^2",
        "euler": "rad",
        "stop_force": "N",
    }
    for var, unit in units.items():
        assert ds[var].attrs["units"] == unit, var
    assert ds["time"].attrs["units"] == "s"
    np.testing.assert_array_equal(ds["gap"].sel(magnet="rear_left").values, result.gap[:, 2])
    np.testing.assert_array_equal(
        ds["position"].sel(body="car_body", axis="z").values, result.position[:, 2]
    )
    assert list(ds["event_kind"].values) == ["control_on", "landed"]
    assert ds.attrs["n_steps"] == 1000
    assert ds.attrs["meta_mass"] == 280.0 and ds.attrs["meta_method"] == "rk4"
    assert "meta_reference" not in ds.attrs  # not a scalar


def test_to_dataframe(result):
    df = result.to_dataframe()
    assert df.shape[0] == N
    assert df.index.name == "time"
    np.testing.assert_array_equal(df.index.to_numpy(), result.t)
    for name in MAGNETS:
        for key in ("gap", "gap_rate", "current", "current_ref", "force"):
            assert f"{key}[{name}]" in df.columns
    np.testing.assert_array_equal(df["gap[front_left]"].to_numpy(), result.gap[:, 0])
    np.testing.assert_array_equal(df["position[car_body,y]"].to_numpy(), result.position[:, 1])
    assert "quaternion[magnet_fl,w]" in df.columns
    assert "euler[car_body,yaw]" in df.columns
    assert "stop_force[stop3]" in df.columns
    assert df.attrs["units"]["gap[front_left]"] == "m"
    assert df.attrs["units"]["current[rear_right]"] == "A"
    n_cols = 9 * 4 + 2 * (3 + 4 + 3 + 3 + 3 + 3) + 4
    assert df.shape[1] == n_cols


def test_summary(result):
    text = result.summary()
    for name in MAGNETS:
        assert name in text
    assert "mm" in text and "landed" in text and "real-time factor" in text
    # default window: second half of the run; explicit window changes the mean
    assert result.summary(window=(0.0, 0.1)) != text
    with pytest.raises(ValueError, match="window"):
        result.summary(window=(1.0, 0.0))
    # mean gap in the window, in mm, appears in the front_left row
    sel = result.t >= 0.5
    mean_mm = np.mean(result.gap[sel, 0]) * 1e3
    row = next(line for line in text.splitlines() if line.startswith("front_left"))
    assert f"{mean_mm:.3f}" in row


def test_summary_empty_events():
    raw = fake_raw()
    raw["events"] = []
    assert "events: none" in Result.from_raw(raw, MAGNETS, BODIES, {}).summary()


@pytest.mark.parametrize(
    "reference",
    [
        None,
        liftoff_reference(),
        ([0.0, 0.5, 1.0], [5e-3, 3e-3, 3e-3]),
        {"times": [0.0, 1.0], "values": [5e-3, 3e-3]},
        lambda t: 3e-3 + 0.0 * np.asarray(t),
    ],
)
def test_plot_writes_png(tmp_path, reference):
    meta = {} if reference is None else {"reference": reference}
    r = Result.from_raw(fake_raw(), MAGNETS, BODIES, meta)
    path = tmp_path / "liftoff.png"
    fig = r.plot(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax_gap, ax_cur = fig.axes[:2]
    labels = [line.get_label() for line in ax_gap.get_lines()]
    assert labels[:4] == MAGNETS
    assert ("reference" in labels) == (reference is not None)
    assert "mm" in ax_gap.get_ylabel() and "[A]" in ax_cur.get_ylabel()
    assert "[s]" in ax_cur.get_xlabel()
    np.testing.assert_allclose(ax_gap.get_lines()[0].get_ydata(), r.gap[:, 0] * 1e3)


def test_plot_liftoff_without_path_and_commands(tmp_path):
    r = Result.from_raw(fake_raw(), MAGNETS, BODIES, {"title": "test run"})
    fig = plot_liftoff(r, show_command=True)
    assert len(fig.axes[1].get_lines()) == 8
    assert fig.get_suptitle() == "test run"
    assert not list(tmp_path.iterdir())


def test_reference_gap_forms():
    t = np.linspace(0.0, 3.0, 4)
    ts, c = reference_gap(liftoff_reference(), t)
    assert 1.0 in ts and 2.0 in ts  # knots added
    assert c[np.searchsorted(ts, 2.0)] == pytest.approx(3e-3)
    assert reference_gap("nonsense", t) is None
    assert reference_gap(([0.0, 1.0], [1.0]), t) is None
    ts, c = reference_gap(lambda x: 1.0, t)  # not vectorised: evaluated per sample
    np.testing.assert_array_equal(c, np.ones(4))
