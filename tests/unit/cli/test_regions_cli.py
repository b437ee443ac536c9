"""The region commands: ``area``, ``tau-e-max``, ``boundary``."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import shapely
import xarray as xr

from delaystab import cli
from delaystab.cli.regions import area_payload
from delaystab.geometry.regions import exoskeleton_region
from delaystab.model.paper import REFLEX_POINTS

P0 = REFLEX_POINTS["P0"]


def test_cli_area_json(capsys):
    rc = cli.main(
        [*"area --tau-b 0.2 --tau-e 0.1 --kpb 2.13 --kdb 0.69 --json".split()]
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"area", "error_estimate", "window"}
    assert out["window"] == "first-quadrant"
    assert out["area"] == pytest.approx(exoskeleton_region(*P0, 0.2, 0.1).area)


def test_area_says_whether_every_face_was_counted():
    """``verified`` is true only when no face's root count was undecided (such a
    face is classified by its rightmost root instead, and the text says NOT
    verified); the real region's counts are independent root counts."""
    region = exoskeleton_region(*P0, 0.2, 0.1)
    payload, text = area_payload(region)
    assert payload["verified"] is True and payload["undetermined_faces"] == 0
    assert payload["faces"] == region.faces == len(region.unstable_roots)
    assert "NOT verified" not in text
    undecided = dataclasses.replace(region, unstable_roots=(0, -1, 2))
    payload, text = area_payload(undecided)
    assert payload["verified"] is False and payload["undetermined_faces"] == 1
    assert "NOT verified: 1 of" in text


def test_cli_area_empty_and_plane(capsys):
    args = ["area", "--tau-b", "0.2", "--tau-e", "0.1", "--kpb", "3.5", "--kdb", "1.6"]
    assert cli.main([*args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["area"] == 0.0 and out["empty"] is True
    assert cli.main(args) == 0
    assert "area 0" in capsys.readouterr().out
    assert cli.main([*args, "--window", "plane", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["area"] > 0


def test_cli_tau_e_max_json(capsys):
    rc = cli.main(
        "tau-e-max --tau-b 0.2 --kpb 2.13 --kdb 0.69 --json --scan-points 20".split()
    )
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tau_e_max"] is None
    assert out["intervals"] == [[0.0, 1.0]]


def test_cli_boundary_writes_dataset(tmp_path, capsys):
    path = tmp_path / "b.nc"
    rc = cli.main(
        [
            *"boundary --tau-b 0.2 --kpb 2.13 --kdb 0.69 --tau-e 0.1 --out".split(),
            str(path),
        ]
    )
    assert rc == 0 and path.exists()
    assert "wrote" in capsys.readouterr().out
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert int(ds.branch_size.sum()) == ds.sizes["point"]
        assert int(ds.ring_size.sum()) == ds.sizes["vertex"]
        assert ds.Kpe.attrs["units"] == "N m rad-1"
        assert float(ds.line_Kpe) == pytest.approx(60 * 9.81 - 313.6 * 2.13)
        assert ds.attrs["area"] == pytest.approx(exoskeleton_region(*P0, 0.2, 0.1).area)
        ring = np.column_stack([ds.region_Kpe.values, ds.region_Kde.values])
        assert shapely.Polygon(ring).area == pytest.approx(ds.attrs["area"], rel=1e-5)


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        ("area --tau-b 0.2 --tau-e -1 --kpb 2 --kdb 1", "--tau-e"),
        ("area --tau-b 0.2 --tau-e 0.1 --kpb x --kdb 1", "--kpb"),
        ("area --tau-b 0.2 --tau-e 0.1 --kpb 2 --kdb 1 --window quadrant", "--window"),
        ("area --tau-b 0.2 --tau-e 0.1 --kpb 2 --kdb 1 --rtol 2", "--rtol"),
        ("tau-e-max --tau-b 0.2 --kpb 2", "--kdb"),
        (
            "tau-e-max --tau-b 0.2 --kpb 2 --kdb 1 --tau-min 0.5 --tau-max 0.1",
            "--tau-min",
        ),
        ("boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1", "--out"),
    ],
)
def test_cli_bad_arguments_exit_2_naming_the_option(argv, option, capsys):
    with pytest.raises(SystemExit) as exc:
        rc = cli.main(argv.split())
        raise SystemExit(rc)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert option in err
