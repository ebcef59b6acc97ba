"""landvar._lazy: package faces that import their public names on first use."""

from __future__ import annotations

import importlib

import pytest

from landvar._lazy import lazy_names

FACES = ("landvar.lem", "landvar.variational")


def test_lazy_names_reads_the_type_checking_block_only() -> None:
    source = (
        "from typing import TYPE_CHECKING\n"
        "import typing\n"
        "from landvar.grid import RasterGrid\n"  # eager: not a lazy name
        "if TYPE_CHECKING:\n"
        "    from landvar.pkg.a import A, helper as public_helper\n"
        "    from .b import B\n"
        "    from ..c import C\n"
        "if typing.TYPE_CHECKING:\n"
        "    from .d import D\n"
        "else:\n"
        "    from .e import E\n"
    )
    assert lazy_names(source, "landvar.pkg") == {
        "A": ("landvar.pkg.a", "A"),
        "public_helper": ("landvar.pkg.a", "helper"),
        "B": ("landvar.pkg.b", "B"),
        "C": ("landvar.c", "C"),
        "D": ("landvar.pkg.d", "D"),
    }
    assert lazy_names("from .a import A\n", "landvar.pkg") == {}


@pytest.mark.parametrize("block", ["    import landvar.pkg.a\n", "    from .a import *\n"])
def test_lazy_names_refuses_what_names_no_attribute(block: str) -> None:
    with pytest.raises(ValueError, match="from module import name"):
        lazy_names("if TYPE_CHECKING:\n" + block, "landvar.pkg")


@pytest.mark.parametrize("face", FACES)
def test_a_face_resolves_every_public_name_to_its_module(face: str) -> None:
    package = importlib.import_module(face)
    with open(package.__file__, encoding="utf-8") as f:
        names = lazy_names(f.read(), face)
    assert sorted(names) == package.__all__
    for name, (module, attr) in names.items():
        value = getattr(package, name)
        assert value is getattr(importlib.import_module(module), attr), name
        assert vars(package)[name] is value  # cached: later lookups skip __getattr__
    assert set(package.__all__) <= set(dir(package))
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        package.nope  # noqa: B018
