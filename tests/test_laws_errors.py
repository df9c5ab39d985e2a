"""Every bad parameter of a law table is an InputError naming key, value and allowed range."""

import pytest

from fefric.errors import InputError
from fefric.laws import law_from_table, wear_from_table

ELL = {"limit": "elliptic", "c1": 0.4, "c2": 0.2}
ASP = {"limit": "asperity", "mu": 0.3}

# (table, key, value text, fragment of the allowed range)
FRICTION_CASES = [
    ({**ELL, "c1": 0.0}, "friction.c1", "0.0", "must be in [1e-12, 1000]"),
    ({**ELL, "c2": -0.2}, "friction.c2", "-0.2", "must be in [1e-12, 1000]"),
    ({**ELL, "limit": "superelliptic", "n": 0.9}, "friction.n", "0.9", "must be in [1, 50]"),
    ({**ELL, "potential": "elliptic", "p": 1.4}, "friction.p", "1.4", "[0, 1]"),
    ({**ELL, "potential": "elliptic", "p": -0.1}, "friction.p", "-0.1", "[0, 1]"),
    ({**ELL, "potential": "power"}, "friction.p", "missing", "required"),
    ({**ELL, "tehta": 0.1}, "friction.tehta", "0.1", "did you mean 'theta'?"),
    ({**ELL, "c3": 0.1}, "friction.c3", "0.1", "allowed: limit, theta, potential, p, c1, c2"),
    ({**ELL, "limit": "eliptic"}, "friction.limit", "'eliptic'", "'coulomb', 'elliptic'"),
    ({"c1": 0.4, "c2": 0.2}, "friction.limit", "None", "must be one of"),
    (
        {"limit": "fourier", "a": [0.5, 0.0, 0.6]},
        "friction.a",
        "[0.5, 0.0, 0.6]",
        "in [1e-12, 1000] for every α",
    ),
    ({"limit": "fourier", "a": []}, "friction.a", "[]", "list of numbers"),
    ({**ASP, "mu": 2.0, "phi": 0.5}, "friction.mu", "2.0", "mu_cr = cot(phi) = 1.83049"),
    ({**ASP, "phi": 1.6}, "friction.phi", "1.6", "[0, 1.5708)"),
    ({**ASP, "phi1": 1.5707963267948966, "phi2": 0.2}, "friction.phi1", "1.57", "1.5708)"),
    ({**ASP, "phi": 0.3, "phi1": 0.2}, "friction.phi", "0.3", "either phi or phi1 and phi2"),
    ({**ASP, "phi1": 0.3}, "friction.phi2", "missing", "required"),
    ({**ASP, "mu": 0.0, "phi": 0.3}, "friction.mu", "0.0", "must be in [1e-12, 1000]"),
    (
        {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.3},
        "friction.p",
        "0.3",
        "admissible p: [0, 0.1875]",
    ),
    (
        {"limit": "fourier", "a": [2.0, 0.0, 0.5]},
        "friction.potential",
        "'associated'",
        "not convex",
    ),
    (
        {"limit": "elliptic", "c1": 1.0, "c2": 0.05, "potential": "power", "p": 0.5},
        "friction.p",
        "0.5",
        "admissible p: [0, 0.0205",
    ),
    (
        {"limit": "coulomb", "mu": 0.3, "potential": "elliptic", "p": 0.5},
        "friction.potential",
        "'elliptic'",
        "only for limit = 'elliptic' or 'superelliptic'",
    ),
    ({"limit": "coulomb", "mu": -0.3}, "friction.mu", "-0.3", "must be in [1e-12, 1000]"),
    ({"limit": "coulomb", "mu": 0.3, "p": 0.5}, "friction.p", "0.5", "not used"),
    ({"limit": "coulomb", "mu": 0.3, "potential": "x"}, "friction.potential", "'x'", "power"),
    ({"limit": "coulomb", "mu": float("nan")}, "friction.mu", "nan", "finite number"),
    ({"limit": "coulomb", "mu": True}, "friction.mu", "true", "must be a number"),
    ({"limit": "coulomb", "mu": 0.3, "theta": "x"}, "friction.theta", "'x'", "number"),
]


@pytest.mark.parametrize(("table", "key", "value", "allowed"), FRICTION_CASES)
def test_bad_friction_parameter(table, key, value, allowed):
    with pytest.raises(InputError) as info:
        law_from_table(table)
    err = info.value
    assert err.key == key
    assert str(err).startswith(f"{key} = {value}")
    assert allowed in str(err)


WEAR_CASES = [
    ({"gamma": 1e-4, "q": 0}, "wear.q", "0", "must be in (0, 20]"),
    ({"gamma": 1e-4, "q": -1.0}, "wear.q", "-1.0", "must be in (0, 20]"),
    ({"gamma": -1.0}, "wear.gamma", "-1.0", "must be in [0, 1e+30]"),
    ({"q": 1.0}, "wear.gamma", "missing", "required"),
    ({"gamma": 1.0, "qq": 1.0}, "wear.qq", "1.0", "did you mean 'q'?"),
    ({"gamma": 1.0, "counterface_fraction": 1.5}, "wear.counterface_fraction", "1.5", "[0, 1]"),
]


@pytest.mark.parametrize(("table", "key", "value", "allowed"), WEAR_CASES)
def test_bad_wear_parameter(table, key, value, allowed):
    with pytest.raises(InputError) as info:
        wear_from_table(table)
    assert info.value.key == key
    assert str(info.value).startswith(f"{key} = {value}")
    assert allowed in str(info.value)


def test_admissible_tables_load():
    for table in [
        ELL,
        {**ELL, "limit": "superelliptic", "n": 1.0},
        {**ASP, "phi": 0.0},
        {**ASP, "phi1": 0.4, "phi2": 0.2},
        {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.1875},
    ]:
        law_from_table(table)
