"""The ``html`` format: one self-contained page (inline CSS, a little JavaScript, images as data: URIs).

A Content-Security-Policy meta tag allows nothing but data: images and the
page's own style and script, by hash, so it makes no request to any host and
runs offline or from a CI artifact. A summary (files, findings by severity and
by rule, accepted and new with a baseline) comes first, then one section per
file with findings: its thumbnail with the findings marked (for the first files
only, ``--html-thumbnails``), the findings table and the textures in question;
the clean files are listed compactly, and the documentation of every rule found
closes the page. Filters (severity, rule, file name) live in the URL's fragment,
``#severity=error&rule=AVA211&file=robot``, so a link opens the same view.

Everything taken from the files (names, messages quoting bone names, pointers)
is escaped for where it goes: element text and attributes by ``html.escape``,
the embedded JSON so that no ``</script>`` or ``<!--`` can close or confuse
its element.
"""

from __future__ import annotations

import base64
import hashlib
import json
from collections import Counter
from html import escape

from avalint.analysis import ruledocs
from avalint.core.diagnostics import Diagnostic, Severity
from avalint.reporting.reporters import (
    DUMP_ROWS,
    DUMP_WIDTH,
    Excerpt,
    FileReport,
    Report,
    Thumbnails,
    plural,
    printable,
    texture_findings,
)

LEVELS = (Severity.ERROR, Severity.WARNING, Severity.INFO)

STYLE = """
body{font:14px/1.45 system-ui,sans-serif;margin:0 auto;max-width:1200px;padding:0 16px 48px;color:#1d1d1f}
h1{font-size:22px}h2{font-size:17px;margin:0 0 8px}table{border-collapse:collapse;width:100%}
th,td{text-align:left;vertical-align:top;padding:4px 6px;border-bottom:1px solid #ddd}
code,pre{font:12px/1.35 ui-monospace,monospace}pre{margin:0;white-space:pre-wrap}
.badge{display:inline-block;border-radius:8px;padding:0 7px;color:#fff;font-size:12px}
.error{background:#d01a1a}.warning{background:#e69500}.info{background:#2a6fe0}
.file{border:1px solid #ccc;border-radius:6px;padding:12px;margin:14px 0}
.pictures{display:flex;flex-wrap:wrap;gap:10px;align-items:flex-start;margin-bottom:8px}
.pictures img{border:1px solid #ddd;background:#fafafa;image-rendering:pixelated}
figure{margin:0;font-size:12px}#filters{position:sticky;top:0;background:#fff;padding:8px 0;
border-bottom:1px solid #ccc;display:flex;gap:12px;flex-wrap:wrap}.hidden{display:none}
.counts{font-weight:normal;color:#555;font-size:13px}ul.clean{columns:3;padding-left:18px}
.summary td:first-child{width:1%;white-space:nowrap}.rule pre{background:#f6f6f6;padding:8px}
"""

SCRIPT = """
(function(){
var sev=document.getElementById('severity'),rule=document.getElementById('rule'),
find=document.getElementById('search'),shown=document.getElementById('shown');
function decoded(v){try{return decodeURIComponent(v);}catch(e){return v;}}
function state(){var s={severity:'',rule:'',file:''},h=location.hash.slice(1);
if(/^(rule|file)-/.test(h))return null;
h.split('&').forEach(function(p){var k=p.split('=');if(k[0]in s)s[k[0]]=decoded(k[1]||'');});
return s;}
function apply(s){sev.value=s.severity;rule.value=s.rule;find.value=s.file;
var levels=s.severity?s.severity.split(','):null,codes=s.rule?s.rule.split(','):null,
term=s.file.toLowerCase(),rows=0;
document.querySelectorAll('[data-name]').forEach(function(f){
var named=f.getAttribute('data-name').toLowerCase().indexOf(term)>=0,any=false;
f.querySelectorAll('tr[data-rule]').forEach(function(r){
var ok=named&&(!levels||levels.indexOf(r.getAttribute('data-severity'))>=0)&&
(!codes||codes.indexOf(r.getAttribute('data-rule'))>=0);
r.classList.toggle('hidden',!ok);if(ok){any=true;rows++;}});
var clean=f.classList.contains('clean-file');
f.classList.toggle('hidden',clean?!(named&&!levels&&!codes):!any);});
shown.textContent=rows+' finding'+(rows==1?'':'s')+' shown';}
function save(){var s={severity:sev.value,rule:rule.value,file:find.value},parts=[];
for(var k in s)if(s[k])parts.push(k+'='+encodeURIComponent(s[k]));
history.replaceState(null,'',parts.length?'#'+parts.join('&'):location.pathname+location.search);apply(s);}
[sev,rule].forEach(function(e){e.addEventListener('change',save);});find.addEventListener('input',save);
window.addEventListener('hashchange',function(){var s=state();if(s)apply(s);});
apply(state()||{severity:'',rule:'',file:''});
})();
"""


def _sha256(text: str) -> str:
    return "'sha256-" + base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode("ascii") + "'"


def _text(value: str) -> str:
    """Text from a file, for element content or an attribute value: printable and escaped."""
    return escape(printable(value), quote=True)


def script_json(value) -> str:
    """JSON that cannot end or confuse the script element it sits in (``</script>``, ``<!--``)."""
    text = json.dumps(value, ensure_ascii=True, sort_keys=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _png(data: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def render(report: Report) -> str:
    with_findings = [(k, f) for k, f in enumerate(report.files) if f.diagnostics]
    clean = [f for f in report.files if not f.diagnostics]
    body = [
        "<header><h1>avalint report</h1>",
        f"<p>avalint {escape(report.version)} · {plural(len(report.files), 'file')} checked</p></header>",
        _summary(report),
        _filters(report),
        '<main id="files">',
        *(_file_section(report, k, f) for k, f in with_findings),
        _clean_list(clean),
        "</main>",
        _rules(report),
        _data(report),
    ]
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; img-src data:; '
        f"style-src {_sha256(STYLE)}; script-src {_sha256(SCRIPT)}\">\n"
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        "<title>avalint report</title>\n"
        f"<style>{STYLE}</style>\n</head><body>\n"
        + "\n".join(body)
        + f"\n<script>{SCRIPT}</script>\n</body></html>\n"
    )


def _summary(report: Report) -> str:
    levels = report.by_severity()
    files = len(report.files)
    with_findings = sum(1 for f in report.files if f.new)
    rows = [
        f"<tr><td>files</td><td>{files} ({with_findings} with findings, {files - with_findings} clean)</td></tr>",
        "<tr><td>findings</td><td>" + (", ".join(
            f'<span class="badge {level.value}">{plural(levels[level], level.value)}</span>'
            for level in LEVELS if levels[level]
        ) or "none") + f" — {plural(report.count(), 'finding')} in all</td></tr>",
    ]
    if report.baseline is not None and (report.accepted or report.stale):
        rows.append(
            f"<tr><td>baseline</td><td>{_text(report.baseline)}: {report.count()} new, "
            f"{report.accepted} accepted" + (f", {report.stale} stale entries" if report.stale else "") + "</td></tr>"
        )
    by_rule = "".join(
        f'<tr><td><a href="#rule-{escape(row["code"])}">{escape(row["code"])}</a></td><td>{escape(row["rule"])}</td>'
        f'<td><span class="badge {row["severity"]}">{row["severity"]}</span></td><td>{row["count"]}</td></tr>'
        for row in _rule_rows(report)
    )
    table = (f'<table><thead><tr><th>code</th><th>rule</th><th>severity</th><th>findings</th></tr></thead>'
             f"<tbody>{by_rule}</tbody></table>") if by_rule else ""
    return f'<section id="summary" class="summary"><table>{"".join(rows)}</table><h2>By rule</h2>{table}</section>'


def _rule_rows(report: Report) -> list[dict]:
    counts: Counter = Counter()
    first: dict[str, Diagnostic] = {}
    for d in report.new_diagnostics:
        counts[d.code] += 1
        first.setdefault(d.code, d)
    return [
        {"code": code, "rule": first[code].rule, "severity": first[code].severity.value, "count": count}
        for code, count in sorted(counts.items(), key=lambda item: (-item[1], item[0]))
    ]


def _filters(report: Report) -> str:
    codes = sorted({d.code for d in report.diagnostics})
    rules = "".join(f'<option value="{escape(c)}">{escape(c)}</option>' for c in codes)
    levels = "".join(f'<option value="{level.value}">{level.value}</option>' for level in LEVELS)
    return (
        '<nav id="filters"><label>severity <select id="severity"><option value="">all</option>'
        f'{levels}</select></label><label>rule <select id="rule"><option value="">all</option>{rules}</select>'
        '</label><label>file <input id="search" type="search" placeholder="name contains"></label>'
        '<span id="shown"></span></nav>'
    )


def _file_section(report: Report, index: int, file: FileReport) -> str:
    counts = Counter(d.severity for d in file.new)
    summary = ", ".join(plural(counts[level], level.value) for level in LEVELS if counts[level])
    accepted = f", {len(file.accepted)} accepted" if file.accepted else ""
    name = _text(report.relative_path(file))
    table = _findings_table(file)
    if file.thumbnails is None:
        note = ("<p>(standard input: no picture)</p>" if file.path is None
                else "<p>(no picture: the file changed after it was checked)</p>" if file.changed else "")
        return (f'<section class="file" id="file-{index}" data-name="{name}"><details><summary><b>{name}</b> '
                f'<span class="counts">{summary}{accepted}</span></summary>{note}{table}</details></section>')
    pictures = _pictures(name, file.thumbnails, _texture_codes(file))
    return (f'<section class="file" id="file-{index}" data-name="{name}"><h2>{name} '
            f'<span class="counts">{summary}{accepted}</span></h2>{pictures}{table}</section>')


def _texture_codes(file: FileReport) -> dict[int, str]:
    """Per textured patch, the codes of the findings about its texture, as its preview's caption ends."""
    found = texture_findings(file.diagnostics)
    return {patch: " (" + ", ".join(sorted({escape(d.code) for d in found[patch]})) + ")" for patch in found}


def _pictures(name: str, thumbnails: Thumbnails, codes: dict[int, str]) -> str:
    parts = [f'<figure><img src="{_png(thumbnails.model)}" width="320" height="240" alt="{name} with its findings '
             f'marked"><figcaption>{"; ".join(_text(n) for n in thumbnails.notes)}</figcaption></figure>']
    for patch, data in sorted(thumbnails.textures.items()):
        marked = codes.get(patch, "")
        if data is None:
            parts.append(f"<figure><figcaption>texture of patch {patch}: not decoded{marked}</figcaption></figure>")
        else:
            parts.append(f'<figure><img src="{_png(data)}" alt="texture of patch {patch}">'
                         f"<figcaption>texture of patch {patch}{marked}</figcaption></figure>")
    return f'<div class="pictures">{"".join(parts)}</div>'


def _findings_table(file: FileReport) -> str:
    rows = []
    for index, d in enumerate(file.diagnostics):
        where = "" if d.offset is None else f"0x{d.offset:x}" + (f" ({plural(d.length, 'byte')})" if d.length else "")
        fix = "" if d.fix is None else f"{escape(d.fix.applicability.value)}: {_text(d.fix.description)}"
        state = " (accepted)" if index in file.accepted else ""
        rows.append(
            f'<tr data-severity="{d.severity.value}" data-rule="{escape(d.code)}">'
            f'<td><span class="badge {d.severity.value}">{d.severity.value}</span>{state}</td>'
            f'<td><a href="#rule-{escape(d.code)}">{escape(d.code)}</a> {_text(d.rule)}</td>'
            f"<td><code>{_text(d.pointer)}</code></td><td>{where}</td><td>{_text(d.message)}</td>"
            f"<td><pre>{_hex(d, file.excerpts.get(index))}</pre></td><td>{fix}</td></tr>"
        )
    return ("<table><thead><tr><th>severity</th><th>code</th><th>pointer</th><th>offset</th><th>message</th>"
            f"<th>bytes</th><th>fix</th></tr></thead><tbody>{''.join(rows)}</tbody></table>")


def _hex(d: Diagnostic, excerpt: Excerpt | None) -> str:
    """The excerpt's rows as hex, the finding's bytes in bold."""
    if excerpt is None or d.offset is None:
        return ""
    first, last = d.offset, d.offset + max(d.length or 1, 1)
    lines = []
    for row in range(DUMP_ROWS):
        start = excerpt.start + row * DUMP_WIDTH
        chunk = excerpt.data[row * DUMP_WIDTH:(row + 1) * DUMP_WIDTH]
        if not chunk or start >= last:
            break
        cells = [f"<b>{b:02x}</b>" if first <= start + k < last else f"{b:02x}" for k, b in enumerate(chunk)]
        lines.append(f"{start:08x}  " + " ".join(cells))
    return "\n".join(lines)


def _clean_list(clean: list[FileReport]) -> str:
    if not clean:
        return ""
    items = "".join(f'<li class="clean-file" data-name="{_text(f.file)}">{_text(f.file)}</li>' for f in clean)
    return f'<section id="clean"><h2>Clean files ({len(clean)})</h2><ul class="clean">{items}</ul></section>'


def _rule_doc(info) -> str:
    """A rule's documentation as formatted text, from the docstring `avalint rule` prints."""
    if not info.doc:
        return f"<p>{escape(info.summary)}</p>"
    return ruledocs.build(info.code, info.name, info.severity.value, info.fix, info.default_enabled, info.doc).html()


def _rules(report: Report) -> str:
    codes = sorted({d.code for d in report.diagnostics})
    articles = []
    for code in codes:
        info = report.rules.get(code)
        if info is None:
            continue
        articles.append(f'<article class="rule" id="rule-{escape(code)}"><h3>{escape(code)} {escape(info.name)}</h3>'
                        f"{_rule_doc(info)}</article>")
    return f'<section id="rules"><h2>Rules</h2>{"".join(articles)}</section>' if articles else ""


def _data(report: Report) -> str:
    """The findings per file as data, for other tools reading the page."""
    files = [
        {"file": printable(report.relative_path(f)), "findings": dict(Counter(d.code for d in f.new))}
        for f in report.files
    ]
    return f'<script type="application/json" id="avalint-data">{script_json({"files": files})}</script>'
