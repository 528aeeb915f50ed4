"""report.html: self-contained (every plot embedded, nothing fetched from the network), the
tables and extremes present; and, in the slow suite, rendered by headless Chromium (Debian
package ``chromium``: ``apt-get install chromium``) with every image decoded and no console
message or error."""
from __future__ import annotations

import base64
import re
import shutil
import subprocess

import pytest

from study_helpers import write_study
from test_studies_report import fill_store
from wmr_sense.studies.report import write_report

CHECK = """<script>
window.__errors = [];
const _err = console.error, _warn = console.warn;
console.error = (...a) => { window.__errors.push("console.error: " + a.join(" ")); _err(...a); };
console.warn = (...a) => { window.__errors.push("console.warn: " + a.join(" ")); _warn(...a); };
window.addEventListener("error", e => window.__errors.push("error: " + (e.message || (e.target && e.target.src) || "?")), true);
window.addEventListener("load", () => {
  const im = [...document.images];
  document.body.dataset.images = im.length;
  document.body.dataset.broken = im.filter(i => !(i.complete && i.naturalWidth > 0)).length;
  document.body.dataset.errors = JSON.stringify(window.__errors);
});
</script>"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("html")
    path = write_study(tmp, trials_per_point=3, grid={"reference.period_s": [40, 60], "controller.K_x": [0.5, 2.0]},
                       metrics=["tracking_rms_m", "completed"])

    def value(t, m):
        return t.point.params["controller.K_x"] * 10 + t.replicate if m == "tracking_rms_m" else 1.0

    out, _ = fill_store(tmp, path, value, fail=lambda t: t.point.params["reference.period_s"] == 60
                        and t.point.params["controller.K_x"] == 2.0)
    info = write_report(out)
    return out, info


def test_report_html_is_self_contained_and_complete(report):
    out, info = report
    html = (out / "report.html").read_text()
    assert out / "report.html" in info["files"]
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)       # nothing from the network
    uris = re.findall(r'<img src="data:image/png;base64,([^"]+)"', html)
    assert len(uris) == info["plots"] == 3
    for u in uris:
        assert base64.b64decode(u)[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<h2>Grid</h2>" in html and "reference.period_s" in html and "Study specification" in html
    assert "FAILED (all 3)" in html and "no plot" in html                    # the failed point; 'completed' is constant
    assert html.count("wmr-sense run ") == 2             # lowest and highest trial; none for the constant metric
    assert "--seed" in html and "--set controller.K_x=" in html


@pytest.mark.slow
def test_report_html_renders_in_headless_chromium(report, tmp_path):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("headless Chromium not installed (Debian: apt-get install chromium)")
    out, info = report
    page = tmp_path / "check.html"
    page.write_text((out / "report.html").read_text().replace("<head>", "<head>" + CHECK, 1))
    r = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0",
                        "--virtual-time-budget=10000", "--dump-dom", page.as_uri()],
                       capture_output=True, text=True, timeout=180)
    body = re.search(r"<body[^>]*>", r.stdout)
    assert body, r.stderr[-2000:]
    attrs = dict(re.findall(r'data-(\w+)="([^"]*)"', body.group(0)))
    assert int(attrs["images"]) == info["plots"] and attrs["broken"] == "0"
    assert attrs["errors"].replace("&quot;", '"') == "[]"
    console = [line for line in r.stderr.splitlines() if ":CONSOLE" in line]
    assert console == [], console
