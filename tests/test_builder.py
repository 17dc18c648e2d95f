"""The model builder's joints, markers and force elements against independent truths.

Truths used here, none taken from maglev: the small-oscillation frequency √(k/m) and the
static deflection m g / k of a mass on a spring; conservation of total linear and angular
momentum of two free bodies joined by an internal element (action = reaction, computed here
from the bodies' world poses and velocities and their known masses and inertias);
conservation of energy of an undamped double pendulum; the closed-form trajectory of a free
body under gravity and a constant external force and moment; the composition of a joint
frame with the initial pose. Units: SI (m, s, kg, N, rad).
"""

from __future__ import annotations

import json
import math

import maglev
import numpy as np
import pytest
from maglev import (
    AirSpring,
    Body,
    Bushing,
    EndStop,
    ExternalForce,
    FixedJoint,
    FreeJoint,
    Marker,
    ModelBuilder,
    PrismaticJoint,
    RevoluteJoint,
    Spring,
    TorsionSpring,
)

G = 9.80665  # m/s²


def rotation(q) -> np.ndarray:
    """Body → world rotation of the unit quaternion [w, x, y, z] (written out here)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def axis_angle(axis, angle: float) -> tuple[float, float, float, float]:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return (math.cos(angle / 2), *(math.sin(angle / 2) * a))


# ---- spec -------------------------------------------------------------------------------------
def test_joint_specs_carry_the_joint_spec_keys():
    keys = {"type", "parent", "position", "orientation", "axis", "q0", "v0"}
    joints = [
        FreeJoint(),
        FixedJoint("car", (1.0, 2.0, 3.0)),
        PrismaticJoint((0, 0, 1), "car", initial_position=0.1, initial_velocity=-0.2),
        RevoluteJoint((0, 1, 0), None, (0, 0, 1), initial_angle=0.3, initial_rate=0.4),
    ]
    for j in joints:
        assert set(j.spec()) == keys, j
    assert joints[2].spec()["q0"] == [0.1] and joints[2].spec()["v0"] == [-0.2]
    assert joints[3].spec()["q0"] == [0.3] and joints[3].spec()["v0"] == [0.4]
    assert joints[1].spec()["position"] == [1.0, 2.0, 3.0]
    # FreeJoint: position/orientation are the initial pose, frame_* the joint frame.
    free = FreeJoint(position=(1, 2, 3), frame_position=(4, 5, 6)).spec()
    assert free["q0"][:3] == [1.0, 2.0, 3.0] and free["position"] == [4.0, 5.0, 6.0]


def test_free_joint_frame_composes_with_the_initial_pose():
    """World pose of the body = joint frame ∘ initial pose: p_w = p_f + R_f p, R_w = R_f R."""
    frame_q = axis_angle((1, 2, 0.5), 0.7)
    pose_q = axis_angle((0, -1, 1), 0.4)
    frame_p = np.array([0.3, -0.2, 1.5])
    pose_p = np.array([1.0, 0.5, -0.25])
    b = ModelBuilder(gravity=(0, 0, 0)).add(
        Body(
            "b",
            1.0,
            [1, 1, 1],
            joint=FreeJoint(
                position=pose_p,
                orientation=pose_q,
                frame_position=frame_p,
                frame_orientation=frame_q,
            ),
        )
    )
    r = maglev.simulate(b.build(), t_end=1e-3, dt=1e-3)
    np.testing.assert_allclose(
        r.bodies["b"]["position"][0], frame_p + rotation(frame_q) @ pose_p, atol=1e-14
    )
    np.testing.assert_allclose(
        rotation(r.bodies["b"]["quaternion"][0]), rotation(frame_q) @ rotation(pose_q), atol=1e-14
    )


def test_builder_writes_markers_and_elements():
    b = ModelBuilder().add(
        Body("car", 1.0, [1, 1, 1]),
        Marker("top", "car", (0, 0, 0.5)),
        Marker("ground"),
        Spring("s", "top", "ground", 100.0, 0.5, damping=2.0, preload=3.0),
        TorsionSpring("t", "top", "ground", 10.0),
        EndStop("e", "top", "ground", 1e5, lower=-0.1),
        ExternalForce("f", "top", force=(1, 2, 3)),
    )
    spec = json.loads(b.to_json())
    assert [m["name"] for m in spec["markers"]] == ["top", "ground"]
    assert [(e["type"], e["name"]) for e in spec["elements"]] == [
        ("spring", "s"),
        ("torsion", "t"),
        ("stop", "e"),
        ("force", "f"),
    ]
    model = b.build()
    assert model.element_names == ["s", "t", "e", "f"]


# ---- errors -------------------------------------------------------------------------------------
def _two_markers() -> ModelBuilder:
    return ModelBuilder().add(Body("car", 1.0, [1, 1, 1]), Marker("a", "car"), Marker("g"))


def test_marker_on_unknown_body_is_a_model_error_naming_the_marker():
    b = ModelBuilder().add(Body("car", 1.0, [1, 1, 1]), Marker("wheel_hub", "ghost"))
    with pytest.raises(maglev.ModelError, match=r"markers\[wheel_hub\]") as info:
        b.build()
    assert "ghost" in str(info.value)


def test_negative_spring_stiffness_names_the_element():
    with pytest.raises(maglev.InvalidParameterError, match=r"elements\[front_spring\]\.stiffness"):
        Spring("front_spring", "a", "g", -1.0, 0.5)


def test_core_rejects_negative_stiffness_too():
    """Bypassing the Python check, the core names the same parameter."""
    spec = _two_markers().spec()
    spec["elements"] = [
        {
            "type": "spring",
            "name": "front_spring",
            "marker_i": "a",
            "marker_j": "g",
            "stiffness": -1.0,
            "free_length": 0.5,
        }
    ]
    with pytest.raises(maglev.InvalidParameterError, match=r"elements\[front_spring\]\.stiffness"):
        maglev.Model.from_json(json.dumps(spec))


def test_element_naming_an_unknown_marker_is_a_model_error():
    b = _two_markers().add(Spring("s", "a", "nowhere", 1.0, 0.5))
    with pytest.raises(maglev.ModelError, match=r"elements\[s\]") as info:
        b.build()
    assert "nowhere" in str(info.value)


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: Bushing("b", "a", "g", (1, 1, 1, 1, -1, 1)), r"elements\[b\]\.stiffness\[4\]"),
        (lambda: Bushing("b", "a", "g", (1, 1, 1)), r"elements\[b\]\.stiffness"),
        (lambda: EndStop("e", "a", "g", 1e5, lower=0.1, upper=0.0), r"elements\[e\]\.lower"),
        (lambda: EndStop("e", "a", "g", 0.0, lower=0.0), r"elements\[e\]\.stiffness"),
        (lambda: PrismaticJoint((0, 0, 0)), r"PrismaticJoint\.axis"),
        (lambda: Marker("m", "car", (0, float("nan"), 0)), r"markers\[m\]\.position"),
    ],
)
def test_cheap_python_checks_name_the_parameter(make, name):
    with pytest.raises(maglev.InvalidParameterError, match=name):
        make()


# ---- mass on a spring ---------------------------------------------------------------------
def spring_mass(mass: float, k: float, damping: float = 0.0) -> ModelBuilder:
    """A mass on a vertical guide hanging from a ground anchor 1 m above it; the spring's
    free length is 1 m, so it is unloaded at s = 0 (the free position)."""
    return ModelBuilder(gravity=(0.0, 0.0, -G)).add(
        Body("mass", mass, [0.1, 0.1, 0.1], joint=PrismaticJoint((0.0, 0.0, 1.0))),
        Marker("anchor", None, (0.0, 0.0, 1.0)),
        Marker("hook", "mass"),
        Spring("spring", "hook", "anchor", k, 1.0, damping=damping),
    )


def test_mass_on_spring_oscillates_at_sqrt_k_over_m_about_m_g_over_k():
    mass, k = 2.0, 800.0  # ω = 20 rad/s
    model = spring_mass(mass, k).build()
    r = maglev.simulate(model, t_end=3.0, dt=1e-4)
    s = r.bodies["mass"]["position"][:, 2]
    s_eq = -mass * G / k  # static equilibrium below the free position
    # Released at rest from the free position: s swings between 0 and 2 s_eq.
    assert np.max(s) == pytest.approx(0.0, abs=1e-9)
    assert np.min(s) == pytest.approx(2 * s_eq, rel=1e-6)
    d = s - s_eq
    k_cross = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))
    t_cross = r.t[k_cross] - d[k_cross] * (r.t[k_cross + 1] - r.t[k_cross]) / (
        d[k_cross + 1] - d[k_cross]
    )
    assert t_cross.size >= 15
    half_period = (t_cross[-1] - t_cross[0]) / (t_cross.size - 1)
    omega = math.pi / half_period
    assert omega == pytest.approx(math.sqrt(k / mass), rel=1e-4)


# ---- action = reaction ---------------------------------------------------------------------------
MASS_A, INERTIA_A, COM_A = 3.0, np.diag([0.2, 0.3, 0.4]), np.array([0.05, -0.02, 0.01])
MASS_B, INERTIA_B, COM_B = (
    5.0,
    np.array([[0.5, 0.02, 0.0], [0.02, 0.4, 0.01], [0.0, 0.01, 0.6]]),
    np.zeros(3),
)


def two_bodies(element) -> ModelBuilder:
    return ModelBuilder(gravity=(0.0, 0.0, 0.0)).add(
        Body(
            "a",
            MASS_A,
            INERTIA_A,
            com=tuple(COM_A),
            joint=FreeJoint(velocity=(0.1, 0.2, -0.3), angular_velocity=(0.5, -0.3, 0.8)),
        ),
        Body(
            "b",
            MASS_B,
            INERTIA_B,
            com=tuple(COM_B),
            joint=FreeJoint(
                position=(0.9, 0.2, -0.1),
                orientation=axis_angle((1, 1, 0), 0.3),
                velocity=(-0.2, 0.0, 0.1),
                angular_velocity=(0.1, 0.4, -0.2),
            ),
        ),
        Marker("on_a", "a", (0.1, 0.05, 0.0), axis_angle((0, 0, 1), 0.2)),
        Marker("on_b", "b", (-0.2, 0.0, 0.05), axis_angle((0, 1, 0), -0.1)),
        element,
    )


def momenta(r: maglev.Result) -> tuple[np.ndarray, np.ndarray]:
    """Total linear momentum [kg·m/s] and angular momentum about the world origin [kg·m²/s],
    (n, 3) each, from the bodies' world poses and velocities."""
    p_tot = 0.0
    l_tot = 0.0
    for name, m, inertia, com in (("a", MASS_A, INERTIA_A, COM_A), ("b", MASS_B, INERTIA_B, COM_B)):
        ch = r.bodies[name]
        rot = np.array([rotation(q) for q in ch["quaternion"]])
        c_world = np.einsum("nij,j->ni", rot, com)
        omega = ch["angular_velocity"]
        r_c = ch["position"] + c_world
        v_c = ch["velocity"] + np.cross(omega, c_world)
        spin = np.einsum("nij,jk,nlk,nl->ni", rot, inertia, rot, omega)
        p_tot = p_tot + m * v_c
        l_tot = l_tot + m * np.cross(r_c, v_c) + spin
    return p_tot, l_tot


@pytest.mark.parametrize(
    "element",
    [
        Spring("link", "on_a", "on_b", 300.0, 0.8, damping=3.0, preload=5.0),
        Bushing(
            "link",
            "on_a",
            "on_b",
            stiffness=(300.0, 400.0, 500.0, 20.0, 30.0, 40.0),
            damping=(2.0, 2.0, 2.0, 0.1, 0.1, 0.1),
            offset=(-0.9, 0.1, 0.05, 0.1, -0.05, 0.2),
            preload=(1.0, -2.0, 3.0, 0.1, 0.2, -0.3),
        ),
    ],
    ids=["spring", "bushing"],
)
def test_internal_element_conserves_linear_and_angular_momentum(element):
    r = maglev.simulate(two_bodies(element).build(), t_end=2.0, dt=1e-4)
    p, angular = momenta(r)
    # The element really acts: the relative motion changes a lot over the run.
    sep = np.linalg.norm(r.bodies["a"]["position"] - r.bodies["b"]["position"], axis=1)
    assert np.ptp(sep) > 0.05
    assert np.max(np.linalg.norm(r.element_force[:, 0], axis=1)) > 10.0
    drift_p = np.max(np.linalg.norm(p - p[0], axis=1)) / np.linalg.norm(p[0])
    drift_l = np.max(np.linalg.norm(angular - angular[0], axis=1)) / np.linalg.norm(angular[0])
    assert drift_p < 1e-9, drift_p
    assert drift_l < 1e-9, drift_l


# ---- double pendulum ----------------------------------------------------------------------------
L1, M1 = 1.0, 2.0
L2, M2 = 0.8, 1.0


def rod_inertia(m: float, length: float) -> list[float]:
    return [m * length**2 / 12, m * length**2 / 12, 1e-3]


def test_double_pendulum_conserves_energy():
    b = ModelBuilder(gravity=(0.0, 0.0, -G)).add(
        Body(
            "upper",
            M1,
            rod_inertia(M1, L1),
            com=(0.0, 0.0, -L1 / 2),
            joint=RevoluteJoint((0.0, 1.0, 0.0), initial_angle=1.2),
        ),
        Body(
            "lower",
            M2,
            rod_inertia(M2, L2),
            com=(0.0, 0.0, -L2 / 2),
            joint=RevoluteJoint(
                (0.0, 1.0, 0.0), "upper", (0.0, 0.0, -L1), initial_angle=-0.6, initial_rate=1.0
            ),
        ),
    )
    r = maglev.simulate(b.build(), t_end=10.0, dt=1e-4)
    energy = 0.0
    for name, m, length in (("upper", M1, L1), ("lower", M2, L2)):
        ch = r.bodies[name]
        rot = np.array([rotation(q) for q in ch["quaternion"]])
        c_world = rot @ np.array([0.0, 0.0, -length / 2])
        omega = ch["angular_velocity"]
        v_c = ch["velocity"] + np.cross(omega, c_world)
        z_c = ch["position"][:, 2] + c_world[:, 2]
        inertia = np.diag(rod_inertia(m, length))
        spin = np.einsum("ni,nij,jk,nlk,nl->n", omega, rot, inertia, rot, omega)
        energy = energy + 0.5 * m * np.sum(v_c**2, axis=1) + 0.5 * spin + m * G * z_c
    # The motion is large (the lower link swings through a wide angle).
    assert np.ptp(r.state[:, 1]) > 1.0
    drift = np.max(np.abs(energy - energy[0])) / abs(energy[0])
    assert drift < 1e-8, drift


# ---- free body with an external force ------------------------------------------------------
def test_free_body_under_gravity_and_external_force_follows_closed_form():
    """Isotropic inertia, force and moment at the centre of mass: p = p0 + v0 t + ½ (g + F/m) t²,
    and the body turns about the fixed axis of M by φ = |M| t² / (2 I)."""
    mass, inertia = 2.0, 0.3
    force = np.array([3.0, -1.0, 0.5])
    moment = np.array([0.2, 0.0, 0.6])
    p0, v0 = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 2.0])
    b = ModelBuilder(gravity=(0.0, 0.0, -G)).add(
        Body("puck", mass, [inertia] * 3, joint=FreeJoint(position=p0, velocity=v0)),
        Marker("centre", "puck"),
        ExternalForce("push", "centre", force=force, moment=moment),
    )
    r = maglev.simulate(b.build(), t_end=2.0, dt=1e-3)
    t = r.t[:, None]
    acc = np.array([0.0, 0.0, -G]) + force / mass
    np.testing.assert_allclose(r.position, p0 + v0 * t + 0.5 * acc * t**2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.velocity, v0 + acc * t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.angular_velocity, moment * t / inertia, rtol=0, atol=1e-10)
    phi = np.linalg.norm(moment) * r.t**2 / (2 * inertia)
    axis = moment / np.linalg.norm(moment)
    q = np.column_stack([np.cos(phi / 2), np.sin(phi / 2)[:, None] * axis])
    sign = np.sign(np.sum(q * r.quaternion, axis=1))[:, None]
    np.testing.assert_allclose(r.quaternion * sign, q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(
        r.acceleration, np.broadcast_to(acc, r.acceleration.shape), atol=1e-9
    )


# ---- torsion spring, air spring, end stop: closed-form statics and frequencies ---------------
def test_torsion_spring_twists_to_its_preload_and_rings_at_sqrt_k_over_i():
    i_zz, k, free_angle, preload = 0.5, 50.0, 0.2, 5.0
    model = (
        ModelBuilder()
        .add(
            Body("wheel", 3.0, [1.0, 1.0, i_zz], joint=RevoluteJoint((0.0, 0.0, 1.0))),
            Marker("hub", "wheel"),
            Marker("frame"),
            TorsionSpring("bar", "hub", "frame", k, free_angle=free_angle, preload=preload),
        )
        .build()
    )
    eq = maglev.equilibrium(model, model.initial_state(), 0.0)
    assert eq.y[0] == pytest.approx(free_angle + preload / k, rel=1e-12)
    lam = maglev.linearise(model, eq.y, 0.0).eigenvalues
    np.testing.assert_allclose(sorted(lam.imag), [-math.sqrt(k / i_zz), math.sqrt(k / i_zz)], 1e-7)
    np.testing.assert_allclose(lam.real, 0.0, atol=1e-6)


def air_spring_model(axis, **kwargs) -> maglev.Model:
    return (
        ModelBuilder(gravity=(0.0, 0.0, -G))
        .add(
            Body("bolster", 10.0, [1.0, 1.0, 1.0], joint=PrismaticJoint(axis)),
            Marker("top", "bolster"),
            Marker("bottom", None, (0.0, 0.0, -0.3)),
            AirSpring("bag", "top", "bottom", free_height=0.3, **kwargs),
        )
        .build()
    )


def test_air_spring_carries_its_preload_at_the_free_height():
    mass, k_v, c_v, k_l = 10.0, 2.0e4, 100.0, 4.0e3
    preload = 0.8 * mass * G
    vertical = air_spring_model(
        (0.0, 0.0, 1.0), vertical_stiffness=k_v, vertical_damping=c_v, preload=preload
    )
    eq = maglev.equilibrium(vertical, vertical.initial_state(), 0.0)
    assert eq.y[0] == pytest.approx((preload - mass * G) / k_v, rel=1e-10)
    sigma = c_v / (2 * mass)
    omega_d = math.sqrt(k_v / mass - sigma**2)
    lam = maglev.linearise(vertical, eq.y, 0.0).eigenvalues
    np.testing.assert_allclose(lam, [-sigma - 1j * omega_d, -sigma + 1j * omega_d], rtol=1e-7)
    lateral = air_spring_model((1.0, 0.0, 0.0), vertical_stiffness=k_v, lateral_stiffness=k_l)
    lam = maglev.linearise(lateral, lateral.initial_state(), 0.0).eigenvalues
    np.testing.assert_allclose(lam.imag, [-math.sqrt(k_l / mass), math.sqrt(k_l / mass)], 1e-7)


def test_end_stop_holds_a_mass_with_the_static_deflection():
    mass, k, d = 4.0, 1.0e6, 2.0e3  # ζ = d / (2 √(k m)) = 0.5
    model = (
        ModelBuilder(gravity=(0.0, 0.0, -G))
        .add(
            Body(
                "slider",
                mass,
                [1.0, 1.0, 1.0],
                joint=PrismaticJoint((0.0, 0.0, 1.0), initial_position=-1e-6),
            ),
            Marker("foot", "slider"),
            Marker("floor"),
            EndStop("floor_stop", "foot", "floor", k, lower=0.0, upper=0.05, damping=d),
        )
        .build()
    )
    eq = maglev.equilibrium(model, model.initial_state(), 0.0)
    assert eq.y[0] == pytest.approx(-mass * G / k, rel=1e-10)
    lam = maglev.linearise(model, eq.y, 0.0).eigenvalues
    sigma = d / (2 * mass)
    omega_d = math.sqrt(k / mass - sigma**2)
    np.testing.assert_allclose(lam, [-sigma - 1j * omega_d, -sigma + 1j * omega_d], rtol=1e-7)
    # Dropped from 1 cm it lands and never pulls: the stop force is never negative (upward
    # on the slider only), and it comes to rest on the stop.
    r = maglev.simulate(model, t_end=1.0, dt=1e-5, y0=np.array([0.01, 0.0]))
    up = r.element_force[:, 0, 2]
    assert np.min(up) >= 0.0 and np.max(up) > mass * G
    assert r.state[-1, 0] == pytest.approx(-mass * G / k, rel=1e-3)


def test_a_table_shared_by_magnets_is_written_once_and_unknown_references_are_refused():
    import json

    from maglev.guideway import Alignment, Tangent
    from maglev.vehicles import load_vehicle
    from maglev.vehicles.ems import build_vehicle, rails_for

    p = load_vehicle()
    v = build_vehicle(p, magnet_model="table", start=10.0)
    v.builder.guideway = Alignment([Tangent(50.0)])
    v.builder.add(*rails_for(p))
    spec = v.builder.spec()
    assert list(spec["tables"]) == ["table0"]
    assert {m["law"]["type"] for m in spec["magnets"]} == {"table_ref"}
    model = v.builder.build()
    assert len(model.spec) < 0.2 * 16 * len(json.dumps(spec["tables"]["table0"]))
    bad = json.loads(json.dumps(spec))
    bad["tables"]["spare"] = dict(bad["tables"]["table0"], lift=[1.0, 2.0, 3.0])
    with pytest.raises(maglev.MaglevError, match=r"tables\[spare\]"):
        maglev.Model.from_json(json.dumps(bad))
    spec["magnets"][3]["law"]["name"] = "table9"
    with pytest.raises(maglev.ModelError, match=r'magnets\[bogie1_right_m2\]\.law\.name.*"table9"'):
        maglev.Model.from_json(json.dumps(spec))
