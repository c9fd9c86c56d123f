"""The report's HTML builder: escaping, relative images only, tables."""

import pytest

from dermis.report.html import Document


def test_text_is_escaped_and_sections_are_linked():
    document = Document("A <b> report", subtitle="x & y")
    document.section("Errors & timings").paragraph("1 < 2").table(["model", "rmse"], [["<lambert>", 0.25]])
    page = document.render()
    assert "<b>" not in page
    assert "A &lt;b&gt; report" in page
    assert "1 &lt; 2" in page
    assert "&lt;lambert&gt;" in page
    assert 'href="#errors---timings"' in page and 'id="errors---timings"' in page
    assert '<td class="">0.25</td>' in page


def test_figures_must_be_relative_paths_inside_the_report():
    section = Document("r").section("s")
    section.figure("images/a.png", "caption")
    with pytest.raises(ValueError):
        section.figure("/etc/passwd", "absolute")
    with pytest.raises(ValueError):
        section.figure("../outside.png", "escapes the folder")


def test_image_paths_lists_every_figure_in_order():
    document = Document("r")
    document.section("one").figure("a.png", "a").paragraph("text").figure("b/c.png", "c")
    document.section("two").figure("d.png", "d")
    assert document.image_paths() == ["a.png", "b/c.png", "d.png"]


def test_numbers_are_formatted_for_reading():
    page = Document("r").section("t").table(["name", "v"], [["tiny", 1.234567e-6], ["big", 123456.0], ["zero", 0.0]])
    html = "".join(page.parts)
    assert "1.235e-06" in html and "1.235e+05" in html and ">0<" in html
