"""The diagram CSV contract (ERRATA §4) and the picture."""

import csv

import numpy as np
import pytest

from fefric.laws import law_from_table, point_rule
from fefric.laws.diagrams import (
    COLUMNS,
    diagram_comparison,
    diagram_figure,
    diagram_table,
    law_title,
    write_diagrams,
)

LAWS = [
    {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.3, "theta": 0.4},
    {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.15},
    {"limit": "asperity", "mu": 0.3, "phi": 0.5},
    {"limit": "asperity", "mu": 0.3, "phi1": 0.5, "phi2": 0.2, "theta": -0.2},
]


@pytest.mark.parametrize("table", LAWS)
def test_columns_follow_the_contract(table):
    law = law_from_table(table)
    t = diagram_table(law, (0.5, 1, 2), n_beta=73)
    assert list(t) == [*COLUMNS, "j_0.5", "j_1", "j_2"]
    np.testing.assert_array_equal(t["beta"], np.linspace(0, 2 * np.pi, 73))
    assert t["beta"][0] == 0.0 and t["beta"][-1] == 2 * np.pi
    np.testing.assert_allclose(t["delta"], t["alpha"] - t["beta"], atol=1e-15)
    assert np.all(np.abs(t["delta"]) < 0.5 * np.pi)
    np.testing.assert_array_equal(t["d"], t["t_n"])
    np.testing.assert_allclose(t["vbar"], 1 / t["d"], rtol=1e-15)
    np.testing.assert_allclose(t["f"], law.f(t["alpha"]), rtol=1e-10)
    np.testing.assert_allclose(t["g"], law.g(t["alpha"]), rtol=1e-10)
    np.testing.assert_allclose(t["j_2"], t["d"] ** 2, rtol=1e-15)
    np.testing.assert_allclose(t["j_0.5"], np.sqrt(t["d"]), rtol=1e-15)


def test_g_scales_as_documented():
    ell = law_from_table(
        {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.5}
    )
    t = diagram_table(ell, (1,), beta=[0.0, np.pi / 2])
    assert t["g"][0] == pytest.approx(0.4, rel=1e-15)  # d1 = c1
    assert t["g"][1] == pytest.approx(0.4 * 0.5**0.5, rel=1e-15)  # d2 = c1 m^p
    pw = law_from_table({"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.1})
    t = diagram_table(pw, (1,), beta=[0.0, 0.3])
    np.testing.assert_allclose(t["g"], t["f"] ** 0.1, rtol=1e-14)  # g = f^p literally
    asp = law_from_table({"limit": "asperity", "mu": 0.3, "phi": 0.5})
    t = diagram_table(asp, (1,), beta=[0.0, np.pi / 2])
    mu1 = 0.3 / (1 - 1.09 * np.sin(0.5) ** 2)
    np.testing.assert_allclose(t["g"], [mu1, mu1 * np.cos(0.5)], rtol=1e-13)  # d1 = μ1


def test_csv_roundtrip_is_exact(tmp_path):
    law = law_from_table(LAWS[0])
    beta = [0.0, 0.1, np.pi / 2, 3.0, 7.0, -1.0]
    table = write_diagrams(law, tmp_path / "out", (0.5, 1.0, 2.0), beta=beta)
    with (tmp_path / "out" / "diagrams.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == [*COLUMNS, "j_0.5", "j_1", "j_2"]
    data = np.array(rows[1:], dtype=float)
    for i, name in enumerate(rows[0]):
        np.testing.assert_array_equal(data[:, i], table[name])
    np.testing.assert_array_equal(data[:, 0], beta)
    # α on β's own 2π branch (β = 7, β = −1)
    assert abs(data[4, 1] - 7.0) < 0.5 * np.pi and abs(data[5, 1] + 1.0) < 0.5 * np.pi
    assert (tmp_path / "out" / "diagrams.png").stat().st_size > 10_000


def test_table_matches_point_rule():
    law = law_from_table(LAWS[1])
    beta = np.linspace(0, 2 * np.pi, 11)
    r, t = point_rule(law, beta), diagram_table(law, (1,), beta=beta)
    for name in COLUMNS:
        np.testing.assert_array_equal(t[name], getattr(r, name))


def test_comparison_plot(tmp_path):
    laws = [
        law_from_table({"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": p})
        for p in (0.0, 1.0)
    ]
    tables = diagram_comparison(laws, ["p = 0", "p = 1"], tmp_path / "cmp.png", n_beta=37)
    assert len(tables) == 2 and (tmp_path / "cmp.png").exists()
    np.testing.assert_array_equal(tables[0]["delta"], 0.0)  # p = 0: α = β


def _overlaps(a, b):
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_figure_legends_cover_no_tick_label_and_angles_are_in_degrees():
    laws = [law_from_table(LAWS[0]), law_from_table(LAWS[1])]
    fig, axes, _ = diagram_figure(laws, ["first", "second"], n_beta=37, title="two laws")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)  # no display
    canvas.draw()
    renderer = canvas.get_renderer()
    legends = [ax.get_legend() for ax in axes.values() if ax.get_legend()] + fig.legends
    assert len(legends) == 4  # f/g, t_n/t_t, the q values, the laws
    labels = []
    for ax in axes.values():
        for label in ax.get_xticklabels() + ax.get_yticklabels():
            if label.get_visible() and label.get_text():
                labels.append(label.get_window_extent(renderer))
    assert len(labels) > 40
    for legend in legends:
        box = legend.get_window_extent(renderer)
        assert not any(_overlaps(box, label) for label in labels)
    # degrees everywhere: the polar panels' angle labels and the axes of (c), (d)
    polar_labels = [t.get_text() for t in axes["a"].get_xticklabels()]
    assert "90°" in polar_labels and "180°" in polar_labels
    assert "[°]" in axes["c"].get_xlabel() and "[°]" in axes["d"].get_xlabel()
    assert "[°]" in axes["d"].get_ylabel()
    line = axes["d"].get_lines()[-1]  # δ of the Fourier law: within ±90°, over 0..360°
    assert np.ptp(line.get_xdata()) > 350 and np.abs(line.get_ydata()).max() < 90
    assert np.abs(line.get_ydata()).max() > 1  # not radians
    assert axes["c"].get_ylabel()
    assert fig.get_suptitle() == "two laws"


def test_law_title_names_the_law_and_its_parameters():
    assert law_title(LAWS[0]) == (
        "elliptic limit (c1 = 0.4, c2 = 0.2), elliptic potential (p = 0.3), θ = 0.4 rad"
    )
    assert law_title(LAWS[2]) == "asperity limit (mu = 0.3, phi = 0.5), asperity potential"
