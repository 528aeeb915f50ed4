"""The plotting style, the label registry and the progress module: figures in every format carry
the software mark (so the output gate recognises them and refuses a user's file), series keep
their colour, labels carry units, magnified ellipses say by how much, progress lines follow the
terminal / pipe / quiet rules."""
from __future__ import annotations

import io

import numpy as np
import pytest

from wmr_sense.outputs import OutputError, check_file, is_our_file
from wmr_sense.progress import Progress, files_in
from wmr_sense.viz import style
from wmr_sense.viz.scale import length_text, magnification
from wmr_sense.viz.labels import axis_label, input_label, metric_label, plain
from wmr_sense.viz.range_plot import sensor_groups


@pytest.mark.parametrize("fmt", ["png", "svg", "pdf"])
def test_every_format_carries_the_mark_and_a_users_file_is_refused(tmp_path, fmt):
    fig, ax = style.plt.subplots()
    ax.plot([0, 1], [0, 1])
    path = style.save(fig, tmp_path / "a.png", fmt)
    assert path.suffix == "." + fmt and is_our_file(path)
    users = tmp_path / f"mine.{fmt}"
    users.write_bytes(path.read_bytes().replace(b"wmr-sense", b"somebody"))
    assert not is_our_file(users)
    with pytest.raises(OutputError, match="exists and is not"):
        check_file(users, "--plot", (".png", ".svg", ".pdf"))
    assert check_file(path, "--plot", (".png", ".svg", ".pdf")) == path.resolve()


def test_series_keep_their_colours_and_the_palette_is_okabe_ito():
    c = style.SeriesColours(["a", "b"])
    assert c["b"] == style.CYCLE[1] and c["a"] == style.CYCLE[0] and c["c"] == style.CYCLE[2] and c["a"] == style.CYCLE[0]
    assert set(style.CYCLE) <= set(style.OKABE_ITO.values())
    assert style.title("errors", "office", 3) == "errors - office, seed 3" and style.title("x") == "x"


def test_labels_have_units_and_symbols():
    assert input_label("omega") == r"$\omega$ (rad/s)" and input_label("v") == "$v$ (m/s)"
    assert metric_label("tracking_rms_m") == "RMS tracking error (m)"
    assert metric_label("heading_rmse_rad").endswith("(rad)") and metric_label("sensors.gps.valid") == "gps: valid readings"
    assert metric_label("final_speed_m_s") == "final speed (m/s)"
    assert axis_label("controller.K_x") == "controller gain $K_x$"
    assert axis_label("sensors.sonar.noise.sigma_m") == "sonar noise sigma (m)"
    assert plain(r"$\omega$ (rad/s)") == "ω (rad/s)"


def test_ellipse_magnification_makes_the_median_ellipse_visible():
    assert magnification(np.array([0.013, 0.02, 0.01]), 7.0) == 20       # 1.3 cm x 20 >= 3 % of 7 m
    assert magnification(np.array([0.5]), 7.0) == 1 and magnification(np.array([]), 7.0) == 1
    assert magnification(0.01, 10.0) == 50 and magnification(0.0, 10.0) == 1
    assert length_text(0.013) == "1.3 cm" and length_text(2.5) == "2.5 m"


def test_more_than_three_sensors_are_grouped_by_kind():
    class Sonar:
        type_name = "sonar"

    class Laser:
        type_name = "laser_scanner"

    few = {"a": Sonar(), "b": Laser()}
    assert list(sensor_groups(few)) == [""]
    many = {"s1": Sonar(), "s2": Sonar(), "l": Laser(), "s3": Sonar()}
    groups = sensor_groups(many)
    assert list(groups) == ["sonars", "laser scanners"] and list(groups["sonars"]) == ["s1", "s2", "s3"]


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_lines_on_a_pipe_a_terminal_and_quiet(tmp_path):
    pipe = io.StringIO()
    p = Progress("run", stream=pipe)
    with p.phase("loading"):
        pass
    with pytest.raises(ValueError):
        with p.phase("simulating"):
            raise ValueError("boom")
    assert pipe.getvalue().startswith("run: loading ") and pipe.getvalue().count("\n") == 1   # a failed phase says nothing
    assert [n for n, _ in p.phases] == ["loading"]
    last = io.StringIO()
    one = Progress("sense", stream=last)
    with one.phase("loading"):
        pass
    assert last.getvalue() == ""                  # held back: an error right after loading stays one line
    one.list_files(io.StringIO())
    assert last.getvalue().startswith("sense: loading ")
    tty = Tty()
    with Progress("run", stream=tty).phase("writing plots"):
        pass
    assert "run: writing plots ..." in tty.getvalue() and tty.getvalue().endswith(" s\n")
    quiet = io.StringIO()
    q = Progress("run", quiet=True, stream=quiet)
    with q.phase("x", total=100) as update:
        update(0.5)
    assert quiet.getvalue() == ""
    (tmp_path / "a.txt").write_text("1")
    (tmp_path / ".hidden").write_text("1")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.png").write_text("1")
    q.wrote(files_in(tmp_path))
    listing = io.StringIO()
    q.list_files(listing)
    assert listing.getvalue().splitlines() == ["wrote 2 files:", f"  {tmp_path / 'a.txt'}", f"  {tmp_path / 'sub' / 'b.png'}"]


def test_log_spaced_grids_get_log_axes():
    from wmr_sense.studies.report import log_spaced

    assert log_spaced([0.3, 1.0, 3.0]) and log_spaced([0.01, 0.1, 1.0, 10.0])
    assert not log_spaced([1.0, 2.0, 3.0]) and not log_spaced([0.1, 0.2, 0.3]) and not log_spaced([1.0, 10.0])
    assert not log_spaced([-1.0, 1.0, 10.0])
