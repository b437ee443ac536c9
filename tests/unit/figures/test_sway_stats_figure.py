"""The sway-map figure draws what the dataset holds, with labelled axes."""

from delaystab.figures import sway_stats as fig_module
from delaystab.model.models import BodyConstants
from delaystab.store.atomic import write_netcdf
from delaystab.study.sway_stats import (
    SwayStatsPanel,
    SwayStatsSettings,
    sway_stats_dataset,
)


def test_figure_has_one_labelled_panel_per_map(tmp_path):
    panels = [
        SwayStatsPanel("fig4a", "P0", (2.13, 0.69), 0.2, 0.1),
        SwayStatsPanel("fig5a", "P1", (1.8, 1.0), 0.2, 0.1),
    ]
    s = SwayStatsSettings(BodyConstants(), 14, 7, 1.0, 0.0, "theta", (0.15, 5.0), 5, 1)
    path = tmp_path / "sway_stats.nc"
    write_netcdf(sway_stats_dataset(panels, s), path)
    fig = fig_module.sway_stats(str(path))
    axes = [a for a in fig.axes if a.get_visible() and a.get_label() != "<colorbar>"]
    maps = [a for a in axes if a.get_xlabel().startswith("$K_{pe}$")]
    assert len(maps) == 2
    assert all("N·m" in a.get_ylabel() for a in maps)
    bars = [a for a in fig.axes if a.get_label() == "<colorbar>"]
    labels = sorted(b.get_ylabel() for b in bars)
    # P0: ratio to the unassisted sway; P1 (unstable alone): the RMS itself
    assert labels == ["RMS sway (rad)", "RMS sway / unassisted RMS sway"]
    # the boundary line is the dataset's
    assert any(len(line.get_xdata()) > 10 for line in maps[0].get_lines())
