"""LossMap: the paper's Tables 1 and 2 from Python, and user maps."""

import pytest

import prt_energy as pe

TABLE2_PD_KW = {0.1: 0.0148, 0.5: 0.0493, 1: 0.1506, 1.5: 0.3016, 2: 0.5043, 2.5: 0.7762,
                5: 3.2222, 7.5: 5.5192, 10: 7.8112, 12.5: 10.5112, 15: 13.6770}
TABLE1_SAMPLES_KW = {(1, 3): 0.18, (2, 5): 0.65, (2.5, 5): 1.18, (5, 20): 4.01, (7.5, 40): 6.69, (10, 100): 8.34, (12.5, 150): 10.50}


def test_straight_column_is_table2():
    m = pe.LossMap.preset("eco-mobility")
    for v, kw in TABLE2_PD_KW.items():
        assert m.power_loss_w(v, 0.0) == pytest.approx(kw * 1000, rel=1e-15)


def test_table1_cells_at_grid_points():
    m = pe.LossMap.preset("eco-mobility")
    for (v, r), kw in TABLE1_SAMPLES_KW.items():
        assert m.power_loss_w(v, 1 / r) == pytest.approx(kw * 1000, rel=1e-15)
        assert m.power_loss_w(v, -1 / r) == m.power_loss_w(v, 1 / r)


def test_axes_and_edges():
    m = pe.LossMap.preset("eco-mobility")
    assert m.speeds_mps[0] == 0 and m.speeds_mps[-1] == 15
    assert m.curvatures_per_m[0] == 0 and m.min_radius_m == 3
    with pytest.raises(pe.OutsideLossMapError):
        m.power_loss_w(16, 0)
    with pytest.raises(pe.OutsideLossMapError):
        m.power_loss_w(5, 1 / 2.5)
    ext = pe.LossMap.preset("eco-mobility", extrapolate=True)
    assert ext.power_loss_w(16, 0) > m.power_loss_w(15, 0)


def test_user_map_from_csv(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text("# my vehicle\nspeed_mps,inf,20,10\n5,100,200,-\n10,400,600,-\n")
    m = pe.LossMap.from_csv(p)
    assert m.power_loss_w(5, 0.05) == 200
    assert m.power_loss_w(5, 0.1) == 300  # '-' filled along its row
    bad = tmp_path / "bad.csv"
    bad.write_text("speed_mps,inf,10\n1,2,x\n")
    with pytest.raises(pe.InputError, match=r'line 2, column 3: "x" is not a power loss in W'):
        pe.LossMap.from_csv(bad)
    with pytest.raises(pe.InputError, match="cannot read"):
        pe.LossMap.from_csv(tmp_path / "missing.csv")
