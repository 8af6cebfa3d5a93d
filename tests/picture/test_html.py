"""``check --output-format html``: one self-contained page, checked as text and in a real headless Chromium.

The browser tests open the page with ``--dump-dom`` (the DOM after the page's
script ran, so a wrong CSP hash or a broken filter shows) and ``--screenshot``.
They fail, never skip, when the browser is missing.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.model import Bone
from tests.picture.picture_helpers import ava, pixels_of, strip

CORPUS = Path(__file__).resolve().parents[2] / "corpus"
CRAFTED = '</script><script>alert(1)</script><img src=x onerror=alert(2)>"\'&amp;'
BROWSER_TIMEOUT = 120


def browser() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.fail("no Chromium found: install Debian's chromium (apt-get install -y chromium; .ci/run does)")


def run_browser(*args: str) -> subprocess.CompletedProcess:
    command = [browser(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", *args]
    return subprocess.run(command, capture_output=True, timeout=BROWSER_TIMEOUT, check=True)


def dom(page: Path, fragment: str = "") -> str:
    return run_browser("--virtual-time-budget=3000", "--dump-dom", page.as_uri() + fragment).stdout.decode()


def report(invoke, project, *args) -> tuple[str, Path]:
    result = invoke("check", ".", "--isolated", "--no-cache", "--output-format", "html", "-o", "report.html", *args)
    assert result.exit_code in (0, 1), result.output
    page = project / "report.html"
    return page.read_text(encoding="utf-8"), page


def crafted_model() -> bytes:
    """Two bones with the same hostile name: AVA507 quotes it in its message."""
    model = strip(2)
    model.bones = [Bone(name=CRAFTED.encode(), vertices=[0, 1, 2]), Bone(name=CRAFTED.encode(), vertices=[3, 4, 5])]
    return ava(model)


def crafted_path(project: Path) -> str:
    """A file whose path, relative to the project, is ``</script><img …>"&amp;.ava``, holding the crafted bones."""
    (project / "<").mkdir()
    (project / "<" / 'script><img src=y onerror=alert(3)>"&amp;.ava').write_bytes(crafted_model())
    return '</script><img src=y onerror=alert(3)>"&amp;.ava'


class Elements(HTMLParser):
    """Every start tag with its attributes, and the text, of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.found: list[tuple[str, dict]] = []
        self.text = ""

    def handle_starttag(self, tag, attrs):
        self.found.append((tag, dict(attrs)))

    def handle_data(self, data):
        self.text += data


def rows(page_dom: str) -> list[str]:
    return re.findall(r'<tr[^>]*data-rule="[^"]*"[^>]*>', page_dom)


@pytest.fixture
def two_files(project):
    cracked = strip(2)
    cracked.patches.controls[1, L.CONTROL_INDEX["p9"], 2] += 0.3  # AVA211, a warning
    (project / "cracked.ava").write_bytes(ava(cracked))
    broken = strip(1)
    broken.patches.attributes[0, L.ATTRIBUTE_INDEX["roughness"]] = np.nan  # AVA401, an error
    (project / "broken.ava").write_bytes(ava(broken))
    (project / "clean.ava").write_bytes(ava(samples.cube()))
    return project


def test_the_page_is_self_contained_with_its_style_and_script_allowed_by_hash(invoke, two_files):
    text, _ = report(invoke, two_files)
    policy = re.search(r'<meta http-equiv="Content-Security-Policy" content="([^"]+)">', text)[1]
    assert policy.startswith("default-src 'none'; img-src data:;")
    for tag, directive in (("style", "style-src"), ("script", "script-src")):
        (body,) = re.findall(rf"<{tag}>(.*?)</{tag}>", text, re.S)
        digest = base64.b64encode(hashlib.sha256(body.encode()).digest()).decode()
        assert f"{directive} 'sha256-{digest}'" in policy
    assert not re.search(r"(?:src|href)=\"(?!data:|#)", text)  # nothing loaded from anywhere else
    assert "http://" not in text and "https://" not in text


def test_summary_sections_and_clean_files(invoke, two_files):
    text, _ = report(invoke, two_files)
    assert "3 (2 with findings, 1 clean)" in text
    assert text.count('<section class="file"') == 2
    assert '<li class="clean-file" data-name="clean.ava">' in text
    assert 'href="#rule-AVA211"' in text and 'id="rule-AVA211"' in text
    assert text.count("with its findings marked") == 2  # one thumbnail per file with findings


def test_html_thumbnails_bounds_the_pictures_from_the_option_or_the_configuration(invoke, two_files):
    text, _ = report(invoke, two_files, "--html-thumbnails", "1")
    assert text.count("with its findings marked") == 1
    assert text.count('<section class="file"') == 2  # the other is still listed, with its counts
    (two_files / "avalint.toml").write_text("html-thumbnails = 0\n")
    result = invoke("check", ".", "--no-cache", "--output-format", "html", "-o", "configured.html")
    assert result.exit_code == 1
    assert "with its findings marked" not in (two_files / "configured.html").read_text()
    (two_files / "avalint.toml").write_text("html-thumbnails = -1\n")
    bad = invoke("check", ".", "--no-cache", "--output-format", "html", "-o", "bad.html")
    assert bad.exit_code == 2 and "html-thumbnails" in bad.stderr


def test_texture_thumbnails_where_texture_rules_fired(invoke, project):
    for name in ("AVA301_overrun_stream_packed.ava", "AVA305_negative_width.ava"):
        shutil.copy(CORPUS / "invalid" / name, project / name)
    text, _ = report(invoke, project)
    assert 'alt="texture of patch 0"' in text  # decoded, with its finding
    assert "texture of patch 0: not decoded" in text  # AVA305


def test_names_from_the_files_are_escaped_everywhere(invoke, project):
    name = crafted_path(project)
    text, _ = report(invoke, project)
    for raw in ("<script>alert(1)", "<img src=x", "<img src=y", "</script><img", '"&amp;.ava'):
        assert raw not in text
    data = re.search(r'<script type="application/json" id="avalint-data">(.*?)</script>', text, re.S)[1]
    assert json.loads(data)["files"][0]["file"] == name


@pytest.mark.slow
def test_in_chromium_the_script_runs_and_shows_every_finding(invoke, two_files):
    _, page = report(invoke, two_files)
    after = dom(page)
    assert len(rows(after)) == 2
    assert re.search(r'<span id="shown">2 findings shown</span>', after)  # the script ran under the CSP
    assert not any('class="hidden"' in row for row in rows(after))


@pytest.mark.slow
def test_in_chromium_a_filter_in_the_url_hides_the_other_rows(invoke, two_files):
    _, page = report(invoke, two_files)
    after = dom(page, "#severity=error")
    shown = [row for row in rows(after) if "hidden" not in row]
    assert len(shown) == 1 and 'data-rule="AVA401"' in shown[0]
    assert '<span id="shown">1 finding shown</span>' in after
    by_rule = dom(page, "#rule=AVA211")
    assert [r for r in rows(by_rule) if "hidden" not in r] == [r for r in rows(by_rule) if "AVA211" in r]
    by_name = dom(page, "#file=broken")
    assert re.search(r'<section class="file hidden" [^>]*data-name="cracked.ava"', by_name)
    assert re.search(r'<section class="file" [^>]*data-name="broken.ava"', by_name)


@pytest.mark.slow
def test_in_chromium_crafted_names_stay_text(invoke, project):
    crafted_path(project)
    _, page = report(invoke, project)
    elements = Elements()
    elements.feed(dom(page))
    images = [attrs for tag, attrs in elements.found if tag == "img"]
    assert images and all(attrs["src"].startswith("data:image/png;base64,") for attrs in images)
    assert all(set(attrs) <= {"src", "width", "height", "alt"} for attrs in images)  # no onerror
    assert [tag for tag, _ in elements.found].count("script") == 2  # the data block and the page's own
    assert "</script><script>alert(1)</script>" in elements.text  # the bone name, as text


@pytest.mark.slow
def test_in_chromium_a_screenshot_shows_the_thumbnails(invoke, two_files, tmp_path):
    text, page = report(invoke, two_files)
    surfaces = surface_colors(text)
    shot = screenshot(page, tmp_path / "shot.png")
    _, page = report(invoke, two_files, "--html-thumbnails", "0")
    without = screenshot(page, tmp_path / "plain.png")
    # The thumbnails' shaded surfaces (grey, and red where tinted) are on screen, and only with them:
    # of their colors, those the page has anyway (near-white greys of a white model) do not count.
    assert len(surfaces) >= 2
    own = surfaces - {tuple(int(c) for c in color) for color in np.unique(without.reshape(-1, 3), axis=0)}
    assert len(own) >= 1 and count_colors(shot, own) >= 20_000
    assert np.std(shot[..., :3].astype(float)) > 0


def screenshot(page: Path, path: Path) -> np.ndarray:
    from PIL import Image

    run_browser("--window-size=1280,1400", "--hide-scrollbars", f"--screenshot={path}", page.as_uri())
    return np.asarray(Image.open(path).convert("RGB"))


def surface_colors(text: str) -> set[tuple[int, int, int]]:
    """The opaque colors covering at least 2 000 pixels of the page's thumbnails."""
    colors: set[tuple[int, int, int]] = set()
    for data in re.findall(r'<img src="data:image/png;base64,([^"]+)" width="320"', text):
        pixels = pixels_of(base64.b64decode(data))
        opaque = pixels[pixels[..., 3] == 255][:, :3]
        values, counts = np.unique(opaque, axis=0, return_counts=True)
        colors |= {(int(r), int(g), int(b)) for (r, g, b), n in zip(values, counts, strict=True) if n >= 2000}
    return colors


def count_colors(pixels: np.ndarray, colors: set) -> int:
    packed = (pixels[..., 0].astype(np.int64) << 16) | (pixels[..., 1].astype(np.int64) << 8) | pixels[..., 2]
    wanted = np.array([(r << 16) | (g << 8) | b for r, g, b in colors], np.int64)
    return int(np.isin(packed, wanted).sum())


def test_with_a_baseline_the_summary_counts_new_and_accepted(invoke, two_files):
    written = invoke("check", ".", "--isolated", "--no-cache", "--write-baseline")
    assert written.exit_code == 0, written.output
    again = strip(1)
    again.patches.attributes[0, L.ATTRIBUTE_INDEX["roughness"]] = np.inf  # one more AVA401
    (two_files / "new.ava").write_bytes(ava(again))
    text, _ = report(invoke, two_files)
    assert re.search(r"<td>baseline</td><td>[^<]*avalint-baseline\.json: 1 new, 2 accepted</td>", text)
    assert text.count('<section class="file"') == 1  # only the file with a new finding


def test_the_summary_counts_in_words_and_leaves_out_empty_severities(invoke, two_files):
    again = strip(1)
    again.patches.attributes[0, L.ATTRIBUTE_INDEX["roughness"]] = np.inf  # a second AVA401, an error
    (two_files / "again.ava").write_bytes(ava(again))
    text, _ = report(invoke, two_files)
    summary = re.search(r'<section id="summary".*?</section>', text, re.S)[0]
    assert '<span class="badge error">2 errors</span>' in summary
    assert '<span class="badge warning">1 warning</span>' in summary
    assert "badge info" not in summary and "0 info" not in summary
    assert "2 error<" not in text


def images(text: str) -> dict[str, np.ndarray]:
    """The page's pictures by their alt text."""
    return {alt: pixels_of(base64.b64decode(data))
            for data, alt in re.findall(r'<img src="data:image/png;base64,([^"]+)"[^>]*alt="([^"]+)"', text)}


def test_thumbnails_carry_their_legend_and_texture_previews_are_crisp(invoke, project):
    shutil.copy(CORPUS / "invalid" / "AVA301_overrun_stream_packed.ava", project / "texture.ava")
    broken = strip(1)
    broken.patches.attributes[0, L.ATTRIBUTE_INDEX["roughness"]] = np.nan  # AVA401 on patch 0
    (project / "broken.ava").write_bytes(ava(broken))
    text, _ = report(invoke, project)
    pictures = images(text)
    model = pictures["broken.ava with its findings marked"]
    legend = model[4:20, 4:120]
    assert (legend[..., 3] > 150).all() and (legend[..., :3] > 200).mean() > 0.5  # the legend's box
    assert (legend[..., 0].astype(int) - legend[..., 2] > 120).any()  # its red swatch
    preview = pictures["texture of patch 0"]
    assert max(preview.shape[:2]) >= 128
    assert "texture of patch 0 (AVA301, AVA303)</figcaption>" in text  # what the texture's findings are
    # Nearest neighbour by a whole factor: as many colors as the texture has, in square blocks.
    texture = avalint_texture(CORPUS / "invalid" / "AVA301_overrun_stream_packed.ava")
    factor = preview.shape[0] // texture.shape[0]
    assert factor >= 2 and preview.shape[:2] == (texture.shape[0] * factor, texture.shape[1] * factor)
    blocks = preview.reshape(texture.shape[0], factor, texture.shape[1], factor, 4)
    opaque = texture[..., 3] == 255  # elsewhere the checkerboard behind shows through
    assert opaque.sum() >= 4
    assert (blocks == blocks[:, :1, :, :1]).all(axis=(1, 3, 4))[opaque].all()
    assert (blocks[:, 0, :, 0, :3] == texture[..., :3])[opaque].all()


def avalint_texture(path: Path) -> np.ndarray:
    import avalint

    return avalint.load(path).patches[0].texture.pixels


@pytest.mark.slow
def test_in_chromium_a_malformed_fragment_leaves_the_page_working(invoke, two_files):
    _, page = report(invoke, two_files)
    after = dom(page, "#rule=%E0%A4%A&severity=error")
    assert '<span id="shown">0 findings shown</span>' in after  # the script ran to its end
    assert dom(page, "#file=%ZZbroken").count('class="file hidden"') == 2


def test_a_damaged_file_is_pictured_as_salvage_would_keep_it(invoke, project):
    shutil.copy(CORPUS / "invalid" / "AVA104_patch_count_too_large.ava", project / "cut.ava")
    text, _ = report(invoke, project)
    assert "damaged (AVA104): as salvage restores it, 6 patches</figcaption>" in text
    picture = images(text)["cut.ava with its findings marked"]
    assert (picture[..., 3] == 255).sum() > 10_000  # the cube, where what was read has no patch
    assert sorted(p.name for p in project.iterdir()) == ["cut.ava", "report.html"]  # nothing written
