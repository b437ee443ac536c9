"""Specs: plain data for Snakemake, the typed dataclass back for the job."""

from __future__ import annotations

import dataclasses

import pytest

from delaystab.workflow.plan import Plan
from delaystab.workflow.specs import FigureSpec, from_params, to_params

from .test_config import BASE


@pytest.fixture(scope="module")
def plan():
    import copy

    from delaystab.workflow.config import validate_config

    config = copy.deepcopy(BASE)
    validate_config(config)
    return Plan(config)


def _plain(value) -> bool:
    if isinstance(value, dict):
        return all(isinstance(k, str) and _plain(v) for k, v in value.items())
    if isinstance(value, list):
        return all(_plain(v) for v in value)
    return isinstance(value, (str, int, float, bool))


def _all_specs(plan):
    specs = [plan.chunk_spec("P1", 2), plan.aggregate_spec(), plan.convergence_spec()]
    specs += [plan.chart_spec(c) for c in plan.charts]
    specs += [plan.tau_e_max_spec("P3")]
    specs += [job.spec for job in plan.figures()]
    return specs


def test_every_spec_round_trips_through_plain_data(plan):
    for spec in _all_specs(plan):
        params = to_params(spec)
        assert _plain(params), spec
        back = from_params(type(spec), params)
        assert back == spec
        # Snakemake's params trigger compares repr: it must be deterministic
        assert repr(params) == repr(to_params(back))


def test_specs_are_frozen(plan):
    spec = plan.chunk_spec("P0", 0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.modes = 10  # type: ignore[misc]


def test_figure_options_are_keyword_arguments():
    spec = FigureSpec("fig3", 80, {"points": {"P0": [2.13, 0.69]}})
    back = from_params(FigureSpec, to_params(spec))
    assert back.options == {"points": {"P0": [2.13, 0.69]}}
