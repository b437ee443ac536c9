"""The flat module paths of version 0.1 still import, with a deprecation warning."""

from __future__ import annotations

import importlib
import sys

import pytest

from delaystab._legacy import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_every_old_path_warns_and_forwards(old):
    sys.modules.pop(f"delaystab.{old}", None)
    with pytest.warns(DeprecationWarning, match=f"delaystab.{old} is deprecated"):
        module = importlib.import_module(f"delaystab.{old}")
    for target in MOVED[old]:
        new = importlib.import_module(f"delaystab.{target}")
        for name in getattr(new, "__all__", []):
            assert getattr(module, name) is getattr(new, name), (old, name)
    with pytest.raises(AttributeError):
        module.no_such_name  # noqa: B018


def test_the_old_names_are_the_new_objects():
    sys.modules.pop("delaystab.regions", None)
    with pytest.warns(DeprecationWarning):
        from delaystab.regions import exoskeleton_region, tau_e_max
    from delaystab.geometry import exoskeleton_region as new_region
    from delaystab.geometry import tau_e_max as new_tau

    assert exoskeleton_region is new_region and tau_e_max is new_tau
