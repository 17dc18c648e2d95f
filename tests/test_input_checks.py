"""Every input is valid or refused by name before the run (issue #9 item 2): the builder's
elements and the magnet parts, the conveyor scenario, the alignment, the irregularity PSDs
and profiles and the analysis PSD. One test per fuzz finding; each asserts that the user's
parameter is named in the message (or that the input is accepted and used)."""

from __future__ import annotations

import json
import re

import maglev
import numpy as np
import pytest
from maglev import (
    Body,
    GapStop,
    InvalidParameterError,
    Magnet,
    Marker,
    ModelBuilder,
    ModelError,
    PdController,
    Rail,
    Sampling,
    Spring,
)
from maglev.control import Reference

LAW = maglev.EmPmLaw()
REF = Reference((0.0,), (3e-3,))


def named(*fragments, exc=InvalidParameterError):
    """pytest.raises matching every fragment literally, in order."""
    return pytest.raises(exc, match=".*".join(re.escape(f) for f in fragments))


def ignored(*fragments):
    """A parameter the configuration ignores: an IgnoredParameterWarning where
    maglev.warnings has one, else refused (InvalidParameterError), naming it."""
    pattern = ".*".join(re.escape(f) for f in fragments)
    try:
        from maglev.warnings import IgnoredParameterWarning
    except ImportError:
        return pytest.raises(InvalidParameterError, match=pattern)
    return pytest.warns(IgnoredParameterWarning, match=pattern)


def car(**kwargs) -> Body:
    return Body("car", kwargs.pop("mass", 10.0), kwargs.pop("inertia", (1.0, 1.0, 1.0)), **kwargs)


def one_magnet(**magnet) -> ModelBuilder:
    """A body under a rail with one magnet (built by the caller)."""
    return ModelBuilder().add(
        car(joint=maglev.FreeJoint(position=(0.0, 0.0, -5e-3))),
        Rail("rail"),
        Magnet("m", "car", "rail", (0.0, 0.0, 0.0), LAW, **magnet),
    )


# ---- builder elements: non-finite, wrong length, wrong type, out of range ------------------
@pytest.mark.parametrize(
    ("make", "fragments"),
    [
        (lambda: car(mass=float("nan")), ("bodies[car].mass = nan", "finite")),
        (lambda: car(inertia=(1.0, float("nan"), 1.0)), ("bodies[car].inertia", "finite")),
        (lambda: car(inertia=np.ones((2, 2))), ("bodies[car].inertia", "3×3")),
        (lambda: car(com=(0.0, 1.0)), ("bodies[car].com", "3 real numbers", "got 2")),
        (lambda: Rail("r", origin=(0.0, float("inf"), 0.0)), ("rails[r].origin[1] = inf",)),
        (lambda: Rail("r", orientation=(1.0, 0.0, 0.0)), ("rails[r].orientation", "4 real")),
        (
            lambda: GapStop("s", "car", "r", (0, 0, 0), landing_gap=float("nan")),
            ("stops[s].landing_gap = nan",),
        ),
        (
            lambda: GapStop("s", "car", "r", (0, 0, 0), landing_gap=5e-3, stiffness=-1.0),
            ("stops[s].stiffness = -1.0", "> 0 N/m"),
        ),
        (
            lambda: Magnet("m", "car", "r", (0, 0, 0), LAW, length=float("nan")),
            ("magnets[m].length = nan",),
        ),
        (
            lambda: Magnet("m", "car", "r", (0, 0, 0), LAW, sensor_position=(0, 0)),
            ("magnets[m].sensor_position", "3 real numbers"),
        ),
        (
            lambda: Spring("s", "a", "b", 1e4, float("nan")),
            ("elements[s].free_length = nan",),
        ),
    ],
)
def test_a_non_finite_or_wrong_length_field_is_named_by_element_and_field(make, fragments):
    with named(*fragments):
        make()


def test_a_nan_that_bypassed_the_element_is_named_by_its_path_not_the_json_reader():
    """Was "cannot read model description: expected value at line 1 column 70"."""
    marker = Marker("hub", "car", (0.0, 0.0, 0.0))
    object.__setattr__(marker, "position", (0.0, float("nan"), 0.0))  # bypass the check
    b = ModelBuilder().add(car(), marker)
    with named("markers[hub].position[1] = nan", "finite"):
        b.build()
    b = ModelBuilder(gravity=(0.0, 0.0, float("nan"))).add(car())
    with named("gravity[2] = nan"):
        b.build()


def test_strings_are_not_converted_to_numbers():
    with named("bodies[car].mass = '10'", "must be a real number", exc=TypeError):
        car(mass="10")
    with named("bodies[car].inertia", "real numbers"):
        car(inertia=("1", "1", "1"))
    with named("elements[s].stiffness = '1e4'", "real number"):
        Spring("s", "a", "b", "1e4", 0.1)
    with named("k_p = '6000'", "real number"):
        PdController("6000", 84.4, 0.0, REF)


def test_a_huge_integer_is_refused_by_name_not_an_overflow_error():
    with named("bodies[car].mass", "must be finite"):
        car(mass=10**400)
    with named("i_pm", "must be finite"):
        maglev.EmPmLaw(i_pm=-(10**400))


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda: car(mass=1e20), "bodies[car].mass = 1e+20"),
        (lambda: car(inertia=(1e12, 1e12, 1e12)), "bodies[car].inertia"),
        (lambda: Spring("s", "a", "b", 1e15, 0.1), "elements[s].stiffness = "),
        (lambda: car(joint=maglev.FreeJoint(velocity=(1e5, 0, 0))), "FreeJoint.velocity[0]"),
        (
            lambda: GapStop("s", "car", "r", (0, 0, 0), landing_gap=5.0),
            "stops[s].landing_gap = 5.0",
        ),
        (lambda: maglev.CurrentDriver(current_limit=1e9), "current_limit = "),
        (lambda: maglev.EmPmLaw(c_pm=2.0), "c_pm = 2.0"),
    ],
)
def test_values_outside_a_physical_range_are_refused_with_the_range(make, fragment):
    with pytest.raises(InvalidParameterError) as info:
        make()
    assert fragment in str(info.value)
    assert "<=" in str(info.value) or "within" in str(info.value)


def test_element_names_must_be_strings():
    with named("Body.name = 3", "non-empty string", exc=TypeError):
        Body(3, 1.0, (1, 1, 1))  # type: ignore[arg-type]
    with named("elements[s].marker_j = None", "non-empty string"):
        Spring("s", "a", None, 1.0, 0.1)  # type: ignore[arg-type]
    with named("FreeJoint.parent = 7"):
        maglev.FreeJoint(parent=7)  # type: ignore[arg-type]


def test_a_model_with_no_bodies_is_refused_by_name():
    with named("ModelBuilder.bodies", "no Body", exc=ModelError):
        ModelBuilder().build()
    with named("ModelBuilder.bodies", "no Body", exc=ModelError):
        ModelBuilder().add(Rail("r")).build()


def test_an_element_of_the_wrong_kind_in_a_list_is_named():
    b = ModelBuilder().add(car())
    b.rails.append("left")  # type: ignore[arg-type]
    with named("ModelBuilder.rails[0]", "str", exc=TypeError):
        b.build()


def test_a_stop_that_never_acts_or_has_its_gaps_reversed_is_refused():
    with named("stops[s].landing_gap = None", "stuck_gap = None"):
        GapStop("s", "car", "r", (0, 0, 0))
    with named("stops[s].stuck_gap = 0.006", "< landing_gap = 0.005"):
        GapStop("s", "car", "r", (0, 0, 0), landing_gap=5e-3, stuck_gap=6e-3)


# ---- segments per magnet: bounded ------------------------------------------------------------
@pytest.mark.parametrize("n", [10**12, 10**5, 1001])
def test_segments_per_magnet_are_bounded_by_name(n):
    """10**12 aborted the process allocating 24 TB; 10**5 ran at an unbounded cost."""
    with named("magnets[m].n_segments", "<= 1000"):
        one_magnet(n_segments=n).build()


def test_numpy_scalars_are_accepted_everywhere_in_the_builder():
    """``n_segments=np.int64(3)`` was refused: "int64 is not JSON serializable"."""
    b = ModelBuilder().add(
        Body(
            "car",
            np.float64(10.0),
            np.array([1.0, 1.0, 1.0]),
            joint=maglev.FreeJoint(position=(0.0, 0.0, np.float32(-5e-3))),
        ),
        Rail("rail"),
        Magnet(
            "m",
            "car",
            "rail",
            np.zeros(3),
            LAW,
            n_segments=np.int64(3),
            length=np.float64(0.15),
        ),
        GapStop("s", "car", "rail", (0, 0, 0), landing_gap=np.float64(5e-3)),
    )
    spec = json.loads(b.to_json())
    assert spec["magnets"][0]["n_segments"] == 3
    assert spec["bodies"][0]["mass"] == 10.0
    assert b.build().magnet_names == ["m"]


def test_a_sensor_position_without_a_sensor_body_is_flagged_as_ignored():
    with ignored("magnets[m].sensor_position", "sensor_body"):
        Magnet("m", "car", "rail", (0, 0, 0), LAW, sensor_position=(0.1, 0.0, 0.0))


# ---- controllers: a float reference is a constant gap ---------------------------------------
def test_a_float_reference_is_a_constant_gap():
    pd = PdController(6000.0, 84.4, -0.0865, 3e-3)
    assert pd.reference == Reference((0.0,), (3e-3,))
    assert pd.spec()["reference"] == {"times": [0.0], "values": [3e-3]}
    sf = maglev.StateFeedbackController(1.0, 1.0, 1.0, 0.0, 0.0, np.float64(4e-3))
    assert sf.reference(10.0) == 4e-3


@pytest.mark.parametrize("bad", [-3e-3, 0.0, float("nan"), 2.0])
def test_a_float_reference_outside_the_gap_range_is_named(bad):
    with named("reference = "):
        PdController(6000.0, 84.4, 0.0, bad)


def test_a_reference_of_the_wrong_type_is_named():
    with named("reference = '3e-3'", exc=TypeError):
        PdController(6000.0, 84.4, 0.0, "3e-3")  # type: ignore[arg-type]


# ---- seeds --------------------------------------------------------------------------------------
def test_a_sampling_seed_of_none_draws_a_fresh_seed_and_keeps_it():
    a, b = Sampling(1e-3, noise_std=1e-6, seed=None), Sampling(1e-3, noise_std=1e-6, seed=None)
    assert isinstance(a.seed, int) and 0 <= a.seed < 2**63
    assert a.seed != b.seed
    assert a.spec()["seed"] == a.seed  # the model's spec records the drawn seed


@pytest.mark.parametrize("bad", ["1", 1.0, True])
def test_a_seed_of_the_wrong_type_is_named(bad):
    with named("seed = ", exc=TypeError):
        Sampling(1e-3, seed=bad)


def test_booleans_must_be_bool():
    for bad in ("no", 0, None):
        with named("delay = ", "bool", exc=TypeError):
            Sampling(1e-3, delay=bad)
    assert Sampling(1e-3, delay=np.bool_(True)).spec()["delay"] is True


# ---- the conveyor scenario ----------------------------------------------------------------------
SHORT = {"t_up": (0.05, 0.15), "t_down": (0.4, 0.5), "t_end": 0.6}


@pytest.mark.parametrize(
    ("schedule", "fragments"),
    [
        ({"t_end": 5.0}, ("t_end = 5 s", "end of the landing ramp (t_down[1] = 8 s)")),
        (
            {"t_up": (1.0, 3.0), "t_down": (2.0, 4.0)},
            ("t_down = (2, 4) s", "after the lift-off ramp ends (t_up[1] = 3 s)"),
        ),
        ({"t_up": (2.0, 1.0)}, ("t_up = (2, 1) s", "lift-off ramp")),
        ({"t_down": (8.0, 7.0)}, ("t_down = (8, 7) s", "end after it starts")),
        ({"t_up": 1.0}, ("t_up = 1.0", "two times")),
        ({"t_up": ("1", "2")}, ("t_up[0] = '1'", "real number")),
    ],
)
def test_an_impossible_lift_off_schedule_is_named_in_the_users_terms(schedule, fragments):
    with named(*fragments):
        maglev.scenarios.conveyor_liftoff(**schedule)
    with named(*fragments):
        maglev.scenarios.liftoff_model(**schedule)


@pytest.mark.parametrize("n", [10**12, 10**5])
def test_conveyor_segments_per_magnet_are_bounded_before_allocating(n):
    """10**12 aborted the interpreter ("memory allocation of 24000000000000 bytes failed")."""
    with named("n_segments = ", "<= 1000"):
        maglev.scenarios.conveyor_liftoff(n_segments=n, **SHORT)


@pytest.mark.parametrize(
    ("override", "fragments"),
    [
        ({"mass": 1e20}, ("mass = 1e+20", "<= 1e+07 kg")),
        ({"mass": "10"}, ("mass = '10'", "must be a real number")),
        ({"mass": 10**400}, ("mass = ", "must be finite")),
        ({"gap_nominal": 1e-300, "gap_stuck": 1e-301}, ("gap_nominal = 1e-300", ">= 1e-06 m")),
        ({"lqr_q": (4e6, float("nan"))}, ("lqr_q[1] = nan",)),
        ({"lqr_q": 4e6}, ("lqr_q = 4000000.0", "2 weights")),
        ({"force_law": "EMPM"}, ("force_law = 'EMPM'", "one of")),
        ({"sample_delay": "no", "sample_period": 1e-3}, ("sample_delay = 'no'", "bool")),
    ],
)
def test_conveyor_numbers_are_real_finite_and_in_range_by_name(override, fragments):
    with named(*fragments):
        maglev.scenarios.conveyor_liftoff(**override, **SHORT)


def test_every_design_field_is_checked_whatever_the_configuration():
    """``magnet_mass=nan`` on a rigid conveyor was accepted (the field is unused there)."""
    for field in ("magnet_mass", "guide_travel", "guide_stop_stiffness", "coil_resistance"):
        with named(f"{field} = nan"):
            maglev.scenarios.ConveyorDesign(**{field: float("nan")})
    with named("magnet_size[1] = -0.02"):
        maglev.scenarios.ConveyorDesign(magnet_size=(0.15, -0.02, 0.06))


@pytest.mark.parametrize(
    ("override", "name"),
    [
        ({"secondary_damping_ratio": 0.5}, "secondary_damping_ratio = 0.5"),
        ({"magnet_mass": 20.0}, "magnet_mass = 20.0"),
        ({"gap_sensor": "car_body"}, "gap_sensor = 'car_body'"),
        ({"coil_resistance": 3.0}, "coil_resistance = 3.0"),
        ({"voltage_control": "pd"}, "voltage_control = 'pd'"),
        ({"force_table": "ems_u_magnet"}, "force_table = 'ems_u_magnet'"),
        ({"coil": "voltage", "lqr_r": 1.0}, "lqr_r = 1.0"),
    ],
)
def test_a_set_parameter_the_configuration_ignores_is_flagged(override, name):
    with ignored(name, "ignored"):
        maglev.scenarios.ConveyorDesign(**override)


def test_defaults_and_used_parameters_are_not_flagged():
    maglev.scenarios.ConveyorDesign(secondary_stiffness=30e3, secondary_damping_ratio=0.5)
    maglev.scenarios.ConveyorDesign(coil="voltage", coil_resistance=3.0, lqr_q=[4e6, 4e2])
    maglev.scenarios.ConveyorDesign(lqr_q=np.array([4e6, 4e2]), secondary_damping_ratio=0.3)


def test_a_design_too_light_for_its_magnets_names_the_users_parameters_not_k_i():
    """Was "k_i = 0.0: must be finite and > 0 N/A" (an internal name)."""
    with pytest.raises(InvalidParameterError) as info:
        maglev.scenarios.ConveyorDesign(mass=1e-30).gains  # noqa: B018
    message = str(info.value)
    assert message.startswith("mass = 1e-30 kg, gap_nominal = 0.003 m")
    assert "no current gain" in message


def test_a_guide_spring_too_soft_is_refused_by_its_stiffness():
    """Was "elements[front_left_guide_stop].upper = 3883433400…" (an internal element)."""
    with named("secondary_stiffness = 1e-300 N/m", "must be >= 388.3 N/m"):
        maglev.scenarios.ConveyorDesign(secondary_stiffness=1e-300)


def test_a_soft_guide_spring_keeps_a_positive_length():
    """2 kN/m deflects the springs 0.19 m, beyond the 0.1 m default free length: the
    springs are made longer, so they push (not pull) the magnets down."""
    design = maglev.scenarios.ConveyorDesign(secondary_stiffness=2e3)
    b = design.builder(REF, on_time=0.0, off_time=None)
    spring = next(e for e in b.elements if e.name == "front_left_spring")
    top = next(m for m in b.markers if m.name == "front_left_spring_top")
    deflection = design.car_mass / 4.0 * 9.80665 / 2e3
    assert spring.free_length == pytest.approx(2.0 * (deflection + design.guide_travel))
    # the spring top sits above the pole at every travel the guide stops allow
    assert top.position[2] + deflection - design.guide_travel > 0.0


def test_a_noise_seed_of_none_draws_a_seed_and_the_result_records_it():
    design = maglev.scenarios.ConveyorDesign(sample_period=1e-3, sensor_noise=1e-6, noise_seed=None)
    assert isinstance(design.noise_seed, int) and 0 <= design.noise_seed < 2**63
    assert design.sampling.seed == design.noise_seed
    assert design.as_meta()["noise_seed"] == design.noise_seed
    r = maglev.scenarios.conveyor_liftoff(
        sample_period=1e-3, sensor_noise=1e-6, noise_seed=None, **SHORT
    )
    seed = r.meta["design"]["noise_seed"]
    assert isinstance(seed, int)
    again = maglev.scenarios.conveyor_liftoff(
        sample_period=1e-3, sensor_noise=1e-6, noise_seed=seed, **SHORT
    )
    np.testing.assert_array_equal(again.gap, r.gap)  # the recorded seed repeats the run


def test_the_sweep_checks_its_arguments_by_name():
    sweep = maglev.scenarios.secondary_stiffness_sweep
    with named("stiffnesses[1] = -1.0"):
        sweep([30e3, -1.0], **SHORT)
    with named("include_rigid = 'yes'"):
        sweep(include_rigid="yes", **SHORT)
    with named("window = (0.4, 0.2) s", "start < end"):
        sweep(window=(0.4, 0.2), **SHORT)
    with named("secondary_stiffness = 30000.0", "set by the sweep"):
        sweep(secondary_stiffness=30e3, **SHORT)


def test_the_sweeps_rigid_row_does_not_flag_the_suspensions_parameters():
    """The rigid row ignores damping_ratio and magnet_mass legitimately: not flagged."""
    sweep = maglev.scenarios.secondary_stiffness_sweep(
        [30e3], damping_ratio=0.5, magnet_mass=25.0, window=(0.2, 0.4), dt=2e-4, **SHORT
    )
    assert list(sweep.table["label"]) == ["rigid", "30 kN/m"]
    assert sweep.cases[1].result.meta["design"]["magnet_mass"] == 25.0
    assert sweep.cases[0].result.meta["design"]["magnet_mass"] == 30.4  # the default


# ---- the alignment: lengths bounded -------------------------------------------------------------
def test_a_curve_too_long_is_refused_by_the_users_length_before_any_evaluation():
    """``curve(100, 10, 10, lead_in=1e12).evaluate(...)`` built one sample per metre."""
    from maglev.guideway import curve

    with named("lead_in = 1e+12 m", "must be <= 100000 m"):
        curve(100.0, 10.0, 10.0, lead_in=1e12)
    with named("arc_length = 200000 m", "200020 m must be <= 100000 m"):
        curve(1000.0, 10.0, 2e5)
    assert curve(100.0, 10.0, 10.0, lead_in=9e4).length == pytest.approx(9e4 + 30.0)


def test_an_alignment_too_long_is_refused_by_name():
    from maglev.guideway import Alignment, Tangent

    with named("Tangent.length = 1000000.0", "<= 100000 m"):
        Tangent(1e6)
    with named("Alignment.sections", "total length = 150000 m", "<= 100000 m"):
        Alignment([Tangent(6e4), Tangent(6e4), Tangent(3e4)])


def test_a_clothoid_turning_too_far_is_named_by_the_curves_parameters():
    from maglev.guideway import curve

    with named("transition_length = 500 m", "radius = 1 m", "<= 100 rad"):
        curve(1.0, 500.0, 10.0)


def test_curve_switches_and_speeds_are_checked():
    from maglev.guideway import curve

    with named("direction = 'up'", "one of 'left', 'right'"):
        curve(800.0, 60.0, 200.0, direction="up")
    with named("speed = 100000.0", "<= 1000 m/s"):
        curve(800.0, 60.0, 200.0, speed=1e5)


# ---- irregularity: PSDs near zero wavenumber, profile costs -----------------------------------
@pytest.mark.parametrize(
    "psd",
    [
        maglev.guideway.PowerLawPsd(),
        maglev.guideway.PowerLawPsd(n=4.0),
        maglev.guideway.RailPsd(),
        maglev.guideway.RailPsd(omega_r=0.0),
    ],
    ids=repr,
)
@pytest.mark.parametrize("w", [1e-300, 5e-324, 1e-100])
def test_the_psds_that_diverge_at_zero_wavenumber_refuse_instead_of_returning_inf(psd, w):
    try:
        value = psd(w)
    except InvalidParameterError as exc:
        assert f"wavenumber = {w!r}" in str(exc)
        assert "diverges" in str(exc)
    else:
        assert np.isfinite(value) and value > 0.0
    with pytest.raises(InvalidParameterError, match="wavenumber"):
        psd(np.array([1.0, 1e-300]))


def test_band_variances_that_overflow_name_the_band():
    with named("band omega_min = 1e-300", "diverges"):
        maglev.guideway.PowerLawPsd(n=3.0).variance((1e-300, 1.0))
    with named("band omega_min = 1e-300", "diverges"):
        maglev.guideway.RailPsd().variance((1e-300, 1.0))


def test_a_profile_too_long_or_too_fine_is_refused_by_its_length_or_spacing():
    from maglev.guideway import RailPsd, synthesise

    with named("length = 1e+06 m", "spacing = 0.01 m", "< 1e+07"):
        synthesise(RailPsd(), 1e6, seed=1)
    with named("length = 5000", "method='ifft'"):
        synthesise(RailPsd(), 5000.0, seed=1)  # 1e5 cosines × 5e5 points
    with named("n_components = 1e+08"):
        synthesise(RailPsd(), 10.0, seed=1, n_components=10**8)
    short = synthesise(RailPsd(), 10.0, seed=1)
    with named("spacing = 1e-09 m", "< 1e+07"):
        short.resampled(1e-9)


def test_synthesis_switches_must_be_of_their_type():
    from maglev.guideway import RailPsd, synthesise

    with named("jitter = 'no'", "bool"):
        synthesise(RailPsd(), 10.0, seed=1, jitter="no")
    with named("method = 'fft'", "one of 'cosines', 'ifft'"):
        synthesise(RailPsd(), 10.0, seed=1, method="fft")
    with named("s", "real numbers", exc=TypeError):
        maglev.guideway.Profile(["0", "1", "2", "3"], [0.0, 0.0, 0.0, 0.0])


# ---- analysis PSD --------------------------------------------------------------------------
def test_the_analysis_psd_refuses_non_finite_samples_and_keeps_large_ones_finite():
    from maglev import analysis

    t = np.arange(1000) * 1e-3
    x = np.sin(2 * np.pi * 50.0 * t)
    with named("x: must be finite", "sample 999"):
        analysis.psd(t, np.r_[x[:-1], np.nan])
    _, p = analysis.psd(t, x)
    _, big = analysis.psd(t, x * 1e152)  # x² overflows; the PSD itself does not
    assert np.all(np.isfinite(big))
    np.testing.assert_allclose(big, p * 1e304, rtol=1e-9, atol=1e-12 * big.max())
    with named("x: its PSD overflows"):
        analysis.psd(t, x * 1e200)


@pytest.mark.parametrize(
    ("override", "fragments"),
    [
        ({"stop_stiffness": 1e-300}, ("stop_stiffness = 1e-300 N/m", "must be >= 686.5 N/m")),
        (
            {"secondary_stiffness": 3e4, "guide_stop_stiffness": 1e-300},
            ("guide_stop_stiffness = 1e-300 N/m", "must be >= 686.5 N/m"),
        ),
        ({"mass": 1e12, "stop_stiffness": 1e-300}, ("mass = 1000000000000.0",)),
    ],
)
def test_stops_too_soft_for_the_weight_are_named_not_an_internal_position(override, fragments):
    """Was "FreeJoint.position[2] = -6.86e+302" (the resting height), and for mass 1e12
    "Failed to converge after 100 iterations" (SciPy's root finder)."""
    with named(*fragments):
        maglev.scenarios.ConveyorDesign(**override).resting_height()


def test_lqr_weights_without_a_solution_are_named_by_the_weights():
    with named("lqr_q = (1e+20, 1e+20), lqr_r = 1e-12", "no PD gains"):
        maglev.scenarios.ConveyorDesign(lqr_q=(1e20, 1e20), lqr_r=1e-12).gains  # noqa: B018


def test_an_ignored_parameter_of_a_run_is_kept_in_the_results_warnings():
    with ignored("secondary_damping_ratio = 0.5", "ignored"):
        r = maglev.scenarios.conveyor_liftoff(secondary_damping_ratio=0.5, **SHORT)
    assert any("secondary_damping_ratio = 0.5: ignored" in w for w in r.warnings)
