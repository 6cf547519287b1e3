"""``celviewer render``: headless export, flags, precedence, and bad input."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main
from celviewer.core.io.opening import KEEP
from celviewer.options import Settings
from celviewer.session import save_session


@pytest.fixture
def spot(data_dir):
    return data_dir / "meshes" / "spot.obj", data_dir / "meshes" / "spot_texture.png"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_render_the_textured_cow_with_outlines(capsys, tmp_path, spot):
    """The issue's acceptance command."""
    out = tmp_path / "cow.png"
    code, stdout, _ = run(capsys, "render", str(spot[0]), "--texture", str(spot[1]),
                          "--mode", "textured", "-o", str(out), "--size", "320x240",
                          "--msaa", "0")
    assert code == 0 and "wrote" in stdout
    image = np.asarray(Image.open(out).convert("RGB"))
    assert image.shape == (240, 320, 3)
    background = np.all(np.abs(image.astype(int) - 178) <= 1, axis=2)  # 0.7 grey
    black = np.all(image < 10, axis=2)
    assert 0.3 < background.mean() < 0.95
    assert black.sum() > 500  # outlines (and the texture's eyes)
    # The texture shows: more than the ramp's three tones of one colour.
    foreground = image[~background & ~black]
    assert len(np.unique(foreground // 16, axis=0)) > 20


def test_default_scene_renders_without_a_mesh_argument(capsys, tmp_path):
    out = tmp_path / "default.png"
    code, stdout, _ = run(capsys, "render", "-o", str(out), "--size", "160x120", "--msaa", "0")
    assert code == 0
    assert "5856 triangles" in stdout


def test_existing_output_is_not_overwritten_without_force(capsys, tmp_path, data_dir):
    out = tmp_path / "out.png"
    out.write_bytes(b"precious")
    mesh = str(data_dir / "meshes" / "suzanne.obj")
    code, _, err = run(capsys, "render", mesh, "-o", str(out), "--size", "64x48")
    assert code == 2
    assert err.strip() == "celviewer: out.png: already exists; use --force to overwrite it."
    assert out.read_bytes() == b"precious"
    code, _, _ = run(capsys, "render", mesh, "-o", str(out), "--size", "64x48", "--force")
    assert code == 0 and out.read_bytes().startswith(b"\x89PNG")


def test_flags_override_the_session(capsys, tmp_path, data_dir):
    session = Settings()
    session.mesh.path = str(data_dir / "meshes" / "suzanne.obj")
    session.view.background = (1.0, 0.0, 0.0, 1.0)
    session.outline.enabled = False
    save_session(session, tmp_path / "s.json")
    from_session = tmp_path / "a.png"
    overridden = tmp_path / "b.png"
    run(capsys, "render", "--session", str(tmp_path / "s.json"), "-o", str(from_session),
        "--size", "64x48")
    run(capsys, "render", "--session", str(tmp_path / "s.json"), "-o", str(overridden),
        "--size", "64x48", "--background", "#0000ff")
    assert tuple(np.asarray(Image.open(from_session))[0, 0][:3]) == (255, 0, 0)
    assert tuple(np.asarray(Image.open(overridden))[0, 0][:3]) == (0, 0, 255)


def test_outline_zero_turns_it_off_and_lights_and_view_apply(capsys, tmp_path, data_dir):
    mesh = str(data_dir / "meshes" / "suzanne.obj")
    images = {}
    for name, extra in {"plain": [], "no-outline": ["--outline", "0"],
                        "point": ["--light", "point:0,0,1.5,0.8"],
                        "turned": ["--view", "90,0"]}.items():
        out = tmp_path / f"{name}.png"
        assert run(capsys, "render", mesh, "-o", str(out), "--size", "96x72", "--msaa", "0",
                   "--outline-color", "#ff0000", *extra)[0] == 0
        images[name] = np.asarray(Image.open(out).convert("RGB")).astype(int)
    red = lambda image: np.sum((image[..., 0] > 200) & (image[..., 1] < 50))  # noqa: E731
    assert red(images["plain"]) > 50 and red(images["no-outline"]) == 0
    assert np.any(images["point"] != images["plain"])
    assert np.any(images["turned"] != images["plain"])


def test_transparent_background_writes_alpha(capsys, tmp_path, data_dir):
    out = tmp_path / "t.png"
    run(capsys, "render", str(data_dir / "meshes" / "suzanne.obj"), "-o", str(out),
        "--size", "64x48", "--transparent")
    image = np.asarray(Image.open(out))
    assert image.shape[2] == 4 and image[0, 0, 3] == 0 and image[24, 32, 3] == 255


@pytest.mark.parametrize(("argv", "message"), [
    (["render", "missing.obj", "-o", "{out}"], "missing.obj: no such file"),
    (["render", "{suzanne}", "-o", "{out}", "--ramp", "nonsense"], "nonsense"),
    (["render", "{suzanne}", "-o", "{out}", "--light", "spot:1,2,3"], "a light must look like"),
    (["render", "{suzanne}", "-o", "{out}", "--size", "big"], "size must look like"),
    (["render", "{suzanne}", "-o", "{out}", "--msaa", "3"], "--msaa must be 0, 2 or 4"),
    (["render", "{suzanne}", "-o", "{tmp}/out.jpg"], "out.jpg: the output must be a .png"),
    (["render", "--session", "{tmp}/nope.json", "-o", "{out}"], "nope.json: no such session"),
    (["render", "{suzanne}", "-o", "{out}", "--mode", "neon"], "invalid choice: 'neon'"),
])
def test_bad_input_is_one_sentence_and_exit_code_2(capsys, tmp_path, data_dir, argv, message):
    values = {"out": str(tmp_path / "out.png"), "tmp": str(tmp_path),
              "suzanne": str(data_dir / "meshes" / "suzanne.obj")}
    argv = [a.format(**values) for a in argv]
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_console_script_runs_as_a_process(tmp_path, data_dir):
    """The real entry point, as a user runs it: no traceback on a broken file."""
    broken = tmp_path / "broken.obj"
    broken.write_bytes(b"v 1 2\nf 1 2 9\n\xff\xfe garbage")
    result = subprocess.run([sys.executable, "-m", "celviewer", "render", str(broken), "-o",
                             str(tmp_path / "o.png")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.startswith("celviewer: broken.obj: ")
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("display", [None, ":97"])
def test_viewer_without_a_display_says_how_to_export(tmp_path, display):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    if display:
        env["DISPLAY"] = display
    env["XDG_CONFIG_HOME"] = str(tmp_path)
    result = subprocess.run([sys.executable, "-m", "celviewer"], capture_output=True, text=True,
                            timeout=120, env=env)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "celviewer render" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_restore_opens_the_last_window_session(tmp_path, monkeypatch, data_dir):
    import types

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    monkeypatch.setenv("DISPLAY", ":0")
    last = Settings()
    last.mesh.path = str(data_dir / "meshes" / "suzanne.obj")
    last.outline.width = 7.0
    save_session(last, tmp_path / "celviewer" / "last-session.json")
    opened = {}

    def fake_viewer(settings, session_path=None, **options):
        opened["s"], opened["opening"] = settings, options.get("opening")
        return 0

    # Stands in for the window module, which would connect to an X server on import.
    monkeypatch.setitem(sys.modules, "celviewer.app.launch",
                        types.SimpleNamespace(run_viewer=fake_viewer))
    assert main(["--restore"]) == 0
    assert opened["s"].outline.width == 7.0
    assert opened["s"].mesh.path == last.mesh.path
    assert opened["opening"] == KEEP  # a session's scene: its mesh arrives as it was kept


def test_a_mesh_wound_against_its_normals_is_said_once_by_name(capsys, tmp_path, meshes_dir):
    """Suzanne with every triangle's winding reversed (its normals kept): one sentence that
    names the file (the picture: tests/core/render/test_winding_picture.py)."""
    lines = []
    for line in (meshes_dir / "suzanne.obj").read_text().splitlines():
        if not line.startswith("f "):
            lines.append(line)
            continue
        corners = line.split()[1:]
        lines += [f"f {corners[k + 1]} {corners[k]} {corners[0]}"
                  for k in range(1, len(corners) - 1)]
    flipped = tmp_path / "suzflip.obj"
    flipped.write_text("\n".join(lines) + "\n")
    assert main(["render", str(flipped), "-o", str(tmp_path / "x.png"), "--size", "64x48"]) == 0
    err = capsys.readouterr().err
    said = [line for line in err.splitlines() if "wound against" in line]
    # two faces joined to the rest against its winding, one agreeing and one not, stay as wound
    assert said == ["celviewer: suzflip.obj: 966 of its 968 faces are wound against their "
                    "normals; they are drawn turned to face the way the normals say."], err
