"""A flag whose option has no effect with the other settings asked for is said, once, by
name and with the reason (its declaration's ``applies``): ``--outline-taper`` with the hull
outline, which has no strokes to taper."""

from __future__ import annotations

import pytest

from celviewer.cli import main
from celviewer.options import SPECS, Settings, inapplicable, set_checked, spec

BASE = ["--size", "48x36", "--force"]
TAPER_WARNING = "--outline-taper has no effect: the hull outline has no strokes"


@pytest.fixture
def cube(tmp_path):
    import trimesh

    path = tmp_path / "cube.obj"
    trimesh.creation.box().export(path)
    return path


def _render(capsys, tmp_path, meshes, *flags: str) -> list[str]:
    code = main(["render", *map(str, meshes), *BASE, *flags, "-o",
                 str(tmp_path / ("{stem}.png" if len(meshes) > 1 else "out.png"))])
    err = capsys.readouterr().err
    assert code == 0, err
    return err.splitlines()


def test_a_taper_with_the_hull_outline_is_said_once(capsys, tmp_path, cube) -> None:
    said = _render(capsys, tmp_path, [cube], "--outline-method", "hull", "--outline-taper", "6")
    assert [line for line in said if "has no effect" in line] == [
        f"celviewer: {TAPER_WARNING} (only the silhouette outline is drawn as strokes)."]
    # several meshes, the same flags: still once
    other = tmp_path / "other.obj"
    other.write_bytes(cube.read_bytes())
    said = _render(capsys, tmp_path, [cube, other], "--outline-method", "hull",
                   "--outline-taper", "6")
    assert sum(TAPER_WARNING in line for line in said) == 1


def test_a_taper_with_strokes_is_not_warned_about(capsys, tmp_path, cube) -> None:
    said = _render(capsys, tmp_path, [cube], "--outline-method", "silhouette",
                   "--outline-taper", "6")
    assert not [line for line in said if "has no effect" in line]
    # the hull without a taper: nothing either
    said = _render(capsys, tmp_path, [cube], "--outline-method", "hull")
    assert not [line for line in said if "has no effect" in line]


@pytest.mark.parametrize("flags, flag", [
    (["--outline-method", "screen", "--outline-width-by", "distance:6,1"], "--outline-width-by"),
    (["--hull-units", "world"], "--hull-units"),
    (["--outline-method", "hull", "--hull-world-width", "0.02"], "--hull-world-width"),
    (["--screen-normal-threshold", "30"], "--screen-normal-threshold"),
])
def test_each_setting_of_another_method_is_said(capsys, tmp_path, cube, flags, flag) -> None:
    said = _render(capsys, tmp_path, [cube], *flags)
    assert [line.split()[1] for line in said if "has no effect" in line] == [flag]


def test_the_conditions_name_scene_options_and_their_choices() -> None:
    """A condition is on an option of the whole scene (a per-material one could hold in one
    material and not another), with values among its choices, and holds by default for none
    of the options that need another method."""
    conditioned = [name for name, declared in SPECS.items() if declared.applies]
    assert {"outline.taper", "outline.width_by", "outline.hull_units",
            "outline.hull_world_width", "outline.screen_depth"} <= set(conditioned)
    for name in conditioned:
        for condition in spec(name).applies:
            other = spec(condition.option)
            assert "material" not in (other.roles or ()), (name, condition.option)
            assert set(condition.values) <= set(other.choices or ())
    settings = Settings()
    assert inapplicable(settings, "outline.taper") is None  # silhouette, the default
    assert set_checked(settings, "outline.method", "screen") is None
    assert inapplicable(settings, "outline.taper").startswith("the screen outline")
    assert inapplicable(settings, "outline.screen_depth") is None
