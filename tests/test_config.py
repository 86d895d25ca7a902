import pytest

from lorentz.train.config import ConfigError, apply_overrides, from_dict, to_dict
from lorentz.spacetime.regime import SpacetimeRun, btz3d, schwarzschild4d


def test_overrides_by_leaf_and_dotted_names():
    c = apply_overrides(btz3d(), ["epochs=30", "field.clamp.w=0.02", "r_tr=0.2", "grid_shape=8,8,8",
                                  "network_dtype=float64", "frozen_axes=0"])
    assert c.train.epochs == 30 and c.field.clamp.w == 0.02 and c.field.clamp.r_tr == 0.2
    assert c.field.grid_shape == (8, 8, 8) and c.field.network_dtype == "float64" and c.field.frozen_axes == (0,)


@pytest.mark.parametrize("item,msg", [("nokey=1", "unknown"), ("epochs=abc", "cannot read"),
                                      ("epochs", "key=value"),
                                      ("w=-1", "w > 0"), ("epochs=0", "epochs")])
def test_bad_overrides(item, msg):
    with pytest.raises(ConfigError, match=msg):
        apply_overrides(btz3d(), [item])


def test_roundtrip():
    for cfg in (btz3d(), schwarzschild4d()):
        assert from_dict(SpacetimeRun, to_dict(cfg)) == cfg
    with pytest.raises(ConfigError, match="unknown keys"):
        from_dict(SpacetimeRun, {**to_dict(btz3d()), "extra": 1})


def test_ambiguous_leaf_needs_a_dotted_key():
    from dataclasses import dataclass, field

    @dataclass(frozen=True)
    class A:
        x: int = 1

    @dataclass(frozen=True)
    class B:
        a: A = field(default_factory=A)
        b: A = field(default_factory=A)

    with pytest.raises(ConfigError, match="ambiguous"):
        apply_overrides(B(), ["x=2"])
    assert apply_overrides(B(), ["b.x=2"]) == B(b=A(2))
