"""celviewer render's exports for sharing: turntables, frame sequences, batches of meshes,
comparison sheets, and the check that nothing is overwritten (real pixels, small sizes)."""

from __future__ import annotations

import io
import sys

import numpy as np
import pytest
from PIL import Image, ImageSequence

from celviewer.cli import main
from celviewer.options import Settings
from celviewer.session import save_session

SMALL = ["--size", "64x48", "--msaa", "0"]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def pixels(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGBA"))


@pytest.fixture
def suzanne(meshes_dir) -> str:
    return str(meshes_dir / "suzanne.obj")


def test_turntable_gif_has_twelve_distinct_frames_that_loop(capsys, tmp_path, suzanne):
    out = tmp_path / "spin.gif"
    code, stdout, err = run(capsys, "render", suzanne, "--turntable", "12", "-o", str(out),
                            *SMALL, "--fps", "10")
    assert code == 0 and "12 frames" in stdout
    assert err == ""  # stderr is not a terminal here: no progress bar
    gif = Image.open(out)
    assert gif.n_frames == 12 and gif.size == (64, 48)
    assert gif.info["loop"] == 0 and gif.info["duration"] == 100
    frames = [np.asarray(frame.convert("RGB")).copy() for frame in ImageSequence.Iterator(gif)]
    for a in range(12):
        for b in range(a + 1, 12):
            assert np.any(frames[a] != frames[b]), (a, b)


def test_frame_pattern_writes_numbered_pngs_from_the_given_view(capsys, tmp_path, suzanne):
    settings = Settings()
    settings.mesh.path = suzanne
    settings.camera.azimuth, settings.camera.elevation = 30.0, 10.0
    session = tmp_path / "view.json"
    save_session(settings, session)
    frames = tmp_path / "frames"
    frames.mkdir()
    code, _, _ = run(capsys, "render", "--session", str(session), "--turntable", "4",
                     "-o", str(frames / "f-{frame}.png"), *SMALL)
    assert code == 0
    names = sorted(path.name for path in frames.iterdir())
    assert names == ["f-0000.png", "f-0001.png", "f-0002.png", "f-0003.png"]
    assert all(pixels(frames / name).shape == (48, 64, 4) for name in names)
    # frame 0 is the view given; frame 1 is a quarter turn on, lights turned with the camera
    run(capsys, "render", "--session", str(session), "-o", str(tmp_path / "still.png"), *SMALL)
    assert np.array_equal(pixels(frames / "f-0000.png"), pixels(tmp_path / "still.png"))
    assert np.any(pixels(frames / "f-0001.png") != pixels(tmp_path / "still.png"))


def test_frames_are_even_steps_of_one_turn(capsys, tmp_path, suzanne):
    """Frame k of N is at 360 k / N: a 4-frame turn holds the 2-frame turn's frames."""
    run(capsys, "render", suzanne, "--turntable", "4", "-o", str(tmp_path / "a{frame}.png"),
        *SMALL)
    run(capsys, "render", suzanne, "--turntable", "2", "-o", str(tmp_path / "b{frame}.png"),
        *SMALL)
    assert np.array_equal(pixels(tmp_path / "b0000.png"), pixels(tmp_path / "a0000.png"))
    assert np.array_equal(pixels(tmp_path / "b0001.png"), pixels(tmp_path / "a0002.png"))
    assert np.any(pixels(tmp_path / "a0001.png") != pixels(tmp_path / "a0003.png"))


def test_an_existing_frame_stops_the_whole_sequence(capsys, tmp_path, suzanne):
    (tmp_path / "f-0003.png").write_bytes(b"precious")
    code, _, err = run(capsys, "render", suzanne, "--turntable", "6",
                       "-o", str(tmp_path / "f-{frame}.png"), *SMALL)
    assert code == 2
    assert err.strip() == "celviewer: f-0003.png: already exists; use --force to overwrite it."
    assert [path.name for path in tmp_path.iterdir()] == ["f-0003.png"]
    assert (tmp_path / "f-0003.png").read_bytes() == b"precious"
    code, _, _ = run(capsys, "render", suzanne, "--turntable", "6", "--force",
                     "-o", str(tmp_path / "f-{frame}.png"), *SMALL)
    assert code == 0 and len(list(tmp_path.iterdir())) == 6
    assert (tmp_path / "f-0003.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("suffix", [".png", ".webp"])
def test_animated_png_and_webp_loop(capsys, tmp_path, suzanne, suffix):
    out = tmp_path / f"spin{suffix}"
    assert run(capsys, "render", suzanne, "--turntable", "5", "-o", str(out), *SMALL)[0] == 0
    image = Image.open(out)
    assert image.n_frames == 5 and image.size == (64, 48)
    assert image.info.get("loop") == 0
    frames = [np.asarray(f.convert("RGB")).copy() for f in ImageSequence.Iterator(image)]
    assert np.any(frames[0] != frames[1])


def test_video_through_imageio(capsys, tmp_path, suzanne):
    iio = pytest.importorskip("imageio.v3")
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "spin.mp4"
    assert run(capsys, "render", suzanne, "--turntable", "6", "-o", str(out), *SMALL)[0] == 0
    frames = iio.imread(out, plugin="FFMPEG")
    assert frames.shape == (6, 48, 64, 3)
    assert np.abs(frames[0].astype(int) - frames[3].astype(int)).mean() > 1


def test_video_without_the_extra_says_how_to_get_it(capsys, tmp_path, suzanne, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import now fails
    code, _, err = run(capsys, "render", suzanne, "--turntable", "6",
                       "-o", str(tmp_path / "spin.webm"), *SMALL)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "pip install 'celviewer[video]'" in err
    assert list(tmp_path.iterdir()) == []


def test_three_meshes_in_two_workers_with_a_broken_one(capsys, tmp_path, meshes_dir):
    broken = tmp_path / "broken.obj"
    broken.write_text("this is not a mesh\n")
    meshes = [str(meshes_dir / "suzanne.obj"), str(broken), str(meshes_dir / "fandisk.obj"),
              str(meshes_dir / "spot.obj")]
    code, stdout, err = run(capsys, "render", *meshes, "-o", str(tmp_path / "out/{stem}.png"),
                            "--jobs", "2", *SMALL)
    assert code == 2
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == \
        ["fandisk.png", "spot.png", "suzanne.png"]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "broken.obj" in lines[0]
    assert stdout.count("wrote") == 3
    # the same picture as rendering the mesh alone, here
    run(capsys, "render", meshes[2], "-o", str(tmp_path / "alone.png"), *SMALL)
    assert np.array_equal(pixels(tmp_path / "out/fandisk.png"), pixels(tmp_path / "alone.png"))


def test_patterns_the_shell_did_not_expand(capsys, tmp_path, meshes_dir):
    code, _, _ = run(capsys, "render", str(meshes_dir / "s*.obj"), "--jobs", "1",
                          "-o", str(tmp_path / "{stem}.png"), *SMALL)
    assert code == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spot.png", "suzanne.png"]
    code, _, err = run(capsys, "render", str(tmp_path / "none*.obj"),
                       "-o", str(tmp_path / "{stem}.png"))
    assert code == 2 and "no file matches" in err


def test_batch_checks_every_output_before_writing(capsys, tmp_path, meshes_dir):
    (tmp_path / "spot.png").write_bytes(b"precious")
    code, _, err = run(capsys, "render", str(meshes_dir / "suzanne.obj"),
                       str(meshes_dir / "spot.obj"), "-o", str(tmp_path / "{stem}.png"), *SMALL)
    assert code == 2 and "spot.png: already exists" in err
    assert [p.name for p in tmp_path.iterdir()] == ["spot.png"]


@pytest.mark.parametrize(("argv", "message"), [
    (["{suzanne}", "{fandisk}", "-o", "{tmp}/x.png"], "several meshes need {stem}"),
    (["{suzanne}", "{tmp}/suzanne.obj", "-o", "{tmp}/{stem}.png"], "would both write"),
    (["{suzanne}", "-o", "{tmp}/f{frame}.png"], "{frame} in the output needs --turntable"),
    (["{suzanne}", "-o", "{tmp}/x.gif"], "x.gif: the output must be a .png or .svg file"),
    (["{suzanne}", "--turntable", "4", "-o", "{tmp}/x.jpg"], "x.jpg: the output must be"),
    (["{suzanne}", "--turntable", "1", "-o", "{tmp}/x.gif"], "--turntable must be between 2"),
    (["{suzanne}", "--turntable", "many", "-o", "{tmp}/x.gif"], "must be a whole number"),
    (["{suzanne}", "--jobs", "0", "-o", "{tmp}/x.png"], "--jobs must be at least 1"),
    (["{suzanne}", "--turntable", "4", "--fps", "0", "-o", "{tmp}/x.gif"], "--fps must be"),
    (["{suzanne}", "--turntable", "4", "--size", "63x48", "-o", "{tmp}/x.mp4"], "even width"),
    (["{suzanne}", "--ramp", "anime", "--ramp", "nonsense", "-o", "{tmp}/x.png"], "nonsense"),
])
def test_refused_calls_write_nothing(capsys, tmp_path, meshes_dir, argv, message):
    values = {"tmp": str(tmp_path), "suzanne": str(meshes_dir / "suzanne.obj"),
              "fandisk": str(meshes_dir / "fandisk.obj")}
    argv = [a.replace("{tmp}", values["tmp"]).replace("{suzanne}", values["suzanne"])
            .replace("{fandisk}", values["fandisk"]) for a in argv]
    code, _, err = run(capsys, "render", *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_three_ramps_make_a_sheet_of_three_labelled_cells(capsys, tmp_path, suzanne):
    ramps = ["article", "two-tone", "anime"]
    argv = [arg for ramp in ramps for arg in ("--ramp", ramp)]
    code, stdout, _ = run(capsys, "render", suzanne, *argv, "-o", str(tmp_path / "sheet.png"),
                          *SMALL)
    assert code == 0 and "3 cells" in stdout
    sheet = pixels(tmp_path / "sheet.png")
    assert sheet.shape[1] == 3 * 64 and sheet.shape[0] > 48
    for k, ramp in enumerate(ramps):
        run(capsys, "render", suzanne, "--ramp", ramp, "-o", str(tmp_path / f"{ramp}.png"),
            *SMALL)
        cell = sheet[:48, k * 64:(k + 1) * 64]
        assert np.array_equal(cell, pixels(tmp_path / f"{ramp}.png")), ramp
        label = sheet[48:, k * 64:(k + 1) * 64, :3].astype(int)
        assert np.ptp(label) > 100, ramp  # text drawn in the label strip
    cells = [sheet[:48, k * 64:(k + 1) * 64] for k in range(3)]
    assert np.any(cells[0] != cells[1]) and np.any(cells[1] != cells[2])


def test_progress_bar_on_a_terminal(monkeypatch):
    from celviewer.export.progress import ProgressBar

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with ProgressBar(4, "spin", "frame") as bar:
        for done in range(1, 5):
            bar.update(done)
    text = terminal.getvalue()
    assert "spin" in text and "/4" in text
