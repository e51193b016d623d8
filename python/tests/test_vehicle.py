"""Vehicle and Limits."""

import pytest

import prt_energy as pe


def test_preset_is_the_papers_vehicle():
    v = pe.Vehicle.preset("eco-mobility")
    assert v.mass_kg == 1332.0
    assert v.rotating_mass_factor == 1.062
    assert (v.frontal_area_m2, v.drag_coefficient, v.air_density_kgpm3) == (2.70, 0.37, 1.226)
    assert v == pe.Vehicle()


def test_keywords_override_the_preset():
    v = pe.Vehicle(mass_kg=1500, drag_coefficient=0.3)
    assert v.mass_kg == 1500 and v.drag_coefficient == 0.3
    assert v.yaw_inertia_kgm2 == pe.Vehicle().yaw_inertia_kgm2
    assert "mass_kg=1500" in repr(v)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"mass_kg": -1}, "vehicle: mass_kg = -1 must be finite and positive"),
        ({"rotating_mass_factor": 0.5}, "vehicle: rotating_mass_factor = 0.5 must be finite and at least 1"),
        ({"wheelbase_m": float("nan")}, "vehicle: wheelbase_m = NaN must be finite and positive"),
        ({"preset": "tesla"}, 'unknown vehicle preset "tesla"; known: eco-mobility'),
    ],
)
def test_bad_vehicles_raise_input_error(kwargs, message):
    with pytest.raises(pe.InputError, match="^" + message.replace("(", r"\(").replace(")", r"\)") + "$"):
        pe.Vehicle(**kwargs)


def test_vehicle_fields_are_keyword_only():
    with pytest.raises(TypeError):
        pe.Vehicle(1500)  # type: ignore[misc]


def test_limits_defaults_and_errors():
    lim = pe.Limits()
    assert (lim.max_speed_mps, lim.max_lateral_accel_mps2, lim.max_accel_mps2, lim.max_decel_mps2) == (10, 1.5, 1, 1)
    with pytest.raises(pe.InputError, match="limits: max_accel_mps2 = 0 must be finite and positive"):
        pe.Limits(max_accel_mps2=0)
    with pytest.raises(ValueError):  # InputError is a ValueError
        pe.Limits(max_speed_mps=float("inf"))
