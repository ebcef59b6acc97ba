"""The Snakemake report: it builds, and its captions render without reStructuredText problems.

Snakemake (9.27, ``snakemake/report/__init__.py``) renders each caption file
(``report(..., caption="../report/<name>.rst")`` in the rules, and ``workflow.rst`` from the
Snakefile's ``report:``) first as a Jinja2 template, then as reStructuredText with
``docutils.core.publish_parts(..., writer_name="html")`` at docutils' default settings. Those
settings keep going on problems and *embed* every warning or error in the caption's HTML: a
``<div class="system-message">`` whose title reads ``System Message: ERROR/3 (<string>, line 1)``
and a ``<span class="problematic">`` around the offending text (and docutils prints the same
message, ``<string>:1: (ERROR/3) ...``, on snakemake's stderr). The report still builds, so the
only sign is error text in the rendered report. Two checks here:

- ``test_report_has_no_docutils_messages`` builds the report of a finished tiny-config run and
  fails on any such embedded message or stderr line (what a reader of report.html sees);
- ``test_caption_renders_cleanly`` renders every caption file directly, the way Snakemake does
  (same Jinja2 environment, each config's values), with docutils at warning level, so that a
  failure names the caption file and the source line of the offending text (in the report
  every message says ``<string>, line 1``, the start of the caption's paragraph).

In reStructuredText ``|x|`` is a substitution reference and a lone ``|`` an unterminated one:
write absolute values as ``\\|grad h\\|`` (the backslash escapes the bar; the report shows
``|grad h|``).
"""

from __future__ import annotations

import html
import io
import re
from pathlib import Path
from types import SimpleNamespace

import jinja2
import pytest
import yaml
from docutils import nodes
from docutils.core import publish_doctree

from landvar.naming import FIGURES
from tests.workflow.helpers import REPO, TINY, snakemake

pytestmark = pytest.mark.workflow

CAPTIONS = sorted((REPO / "workflow" / "report").glob("*.rst"))
CONFIGS = {"default": REPO / "config" / "config.yaml", "tiny": TINY}


@pytest.fixture(scope="module")
def built_report(finished_run: Path, tmp_path_factory: pytest.TempPathFactory):
    """``snakemake --report`` of the finished run, written outside it (the run stays as it is)."""
    path = tmp_path_factory.mktemp("report") / "report.html"
    out = snakemake(finished_run, "--report", str(path), check=False, timeout=600)
    return out, path


# --------------------------------------------------------------------------- the built report


def test_report_builds(built_report) -> None:
    out, path = built_report
    assert out.returncode == 0, out.stdout + out.stderr
    text = path.read_text(errors="replace")
    for name in ("fig2_lem_ci_sweep", "fig3_ocn_gamma", "figS2_second_variation", "claims.md"):
        assert name in text, name


#: docutils' own output for a problem: the title of the system-message block it embeds in the
#: HTML, the class it puts around the offending text, and the line it prints on stderr
_HTML_MESSAGE = re.compile(r"System Message: (WARNING|ERROR|SEVERE)/\d")
_HTML_PROBLEMATIC = re.compile(r"""class=\\*["']problematic""")
_STDERR_MESSAGE = re.compile(r"^.*\((?:WARNING/2|ERROR/3|SEVERE/4)\).*$", re.MULTILINE)


def _plain(fragment: str) -> str:
    """Readable text of an escaped HTML fragment of the report's embedded data."""
    text = fragment.replace("\\n", " ").replace('\\"', '"').replace("\\", "")
    return " ".join(html.unescape(re.sub(r"<[^>]+>", "", text)).split())


def _embedded_messages(text: str) -> list[str]:
    found = []
    for match in _HTML_MESSAGE.finditer(text):
        rule = re.search(r'"rule": "(\w+)"', text[match.end() : match.end() + 5000])
        where = f"caption of rule {rule.group(1)}" if rule else "workflow description"
        end = text.find("</div>", match.start())
        found.append(f"{where}: {_plain(text[match.start() : end])}")
    return found


def test_report_has_no_docutils_messages(built_report) -> None:
    out, path = built_report
    assert out.returncode == 0, out.stdout + out.stderr
    text = path.read_text(errors="replace")
    printed = _STDERR_MESSAGE.findall(out.stdout + out.stderr)
    embedded = _embedded_messages(text)
    problematic = len(_HTML_PROBLEMATIC.findall(text))
    sep = "\n  "
    assert not (printed or embedded or problematic), (
        "the report shows docutils messages (test_caption_renders_cleanly names the caption"
        f" and line):\nprinted by snakemake:{sep}{sep.join(sorted(set(printed)))}\n"
        f"embedded in report.html:{sep}{sep.join(sorted(set(embedded)))}\n"
        f"{problematic} spans marked problematic"
    )


# --------------------------------------------------------------------------- each caption file

#: Snakemake's Jinja2 environment for captions; StrictUndefined in addition, so a caption that
#: names a config key the config lacks fails here instead of rendering as an empty string
_JINJA = jinja2.Environment(trim_blocks=True, lstrip_blocks=True, undefined=jinja2.StrictUndefined)


def render_caption(path: Path, config: dict) -> str:
    """The reStructuredText Snakemake hands to docutils for one caption (without the links it
    appends to every caption: hyperlink targets of the report's own panels and files)."""
    template = _JINJA.from_string(path.read_text(encoding="utf-8"))
    return template.render(snakemake=SimpleNamespace(config=config), categories={}, files=[])


def docutils_problems(source: str, name: str) -> list[str]:
    """Every docutils warning, error or severe error of ``source``, as ``name:line: message``.

    The line docutils gives for an inline problem is that of the paragraph's first line; the
    line of the offending text (the ``problematic`` node a message points back to) is added.
    """
    stream = io.StringIO()
    doctree = publish_doctree(
        source,
        source_path=name,
        settings_overrides={"report_level": 2, "halt_level": 5, "warning_stream": stream},
    )
    lines = source.splitlines()
    raw_by_id = {
        node_id: node.rawsource
        for node in doctree.findall(nodes.problematic)
        for node_id in node["ids"]
    }
    # parser messages sit in the tree; those of transforms (e.g. an undefined substitution)
    # are kept aside on the document until a writer adds them
    messages = [*doctree.findall(nodes.system_message)]
    messages += [m for m in getattr(doctree, "transform_messages", []) if m not in messages]
    problems = []
    for message in messages:
        if message["level"] < 2:
            continue
        line = message.get("line") or 1
        raws = [raw_by_id[ref] for ref in message.get("backrefs", []) if ref in raw_by_id]
        for raw in raws:
            hits = [i for i, text in enumerate(lines, 1) if i >= line and raw in text]
            if hits:
                line = hits[0]
                break
        level = ("INFO", "WARNING", "ERROR", "SEVERE")[message["level"] - 1]
        text = " ".join(message.children[-1].astext().split()) if message.children else ""
        context = lines[line - 1].strip() if 0 < line <= len(lines) else ""
        problems.append(f"{name}:{line}: ({level}) {text}\n    {context}")
    # messages docutils printed but left out of the tree (none expected; kept as a backstop)
    if not problems and stream.getvalue().strip():
        problems.append(stream.getvalue().strip())
    return problems


@pytest.mark.parametrize("config_name", sorted(CONFIGS))
@pytest.mark.parametrize("caption", CAPTIONS, ids=lambda p: p.name)
def test_caption_renders_cleanly(caption: Path, config_name: str) -> None:
    config = yaml.safe_load(CONFIGS[config_name].read_text())
    source = render_caption(caption, config)
    problems = docutils_problems(source, str(caption.relative_to(REPO)))
    assert not problems, "\n".join(problems)


def test_every_caption_is_used() -> None:
    """Each caption file is one a rule (or the Snakefile) points to, so each is checked where
    it is shown; a caption no rule names would be checked here but never reach the report."""
    sources = (REPO / "Snakefile").read_text() + "".join(
        p.read_text() for p in (REPO / "workflow" / "rules").glob("*.smk")
    )
    # figures.smk names each figure's caption after its landvar.naming.FIGURES key
    figure_rules = (REPO / "workflow" / "rules" / "figures.smk").read_text()
    assert 'caption=f"../report/{_key}.rst"' in figure_rules
    for caption in CAPTIONS:
        named = f"report/{caption.name}" in sources or caption.stem in FIGURES
        assert named, caption.name
