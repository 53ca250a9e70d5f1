"""The gallery's HTML: one card per episode, sorted and filtered in the page by any metric.

Plain HTML, CSS and a small script inline (no network, no server): it opens from ``file://``
and from ``python -m http.server`` alike. Thumbnails load lazily, so 1,000 cards stay light.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass

from dataset.quality.inspection import InspectedEpisode
from dataset.quality.metrics import METRICS

ASSETS = "thumbs"
"""Sub-folder of the thumbnails."""


@dataclass(frozen=True)
class Card:
    episode: InspectedEpisode
    thumbnail: str | None
    """Path relative to the page; None without an image."""
    force_svg: str
    offset_svg: str
    rrd: str | None
    """Relative link to the episode's .rrd, when written."""
    command: str
    """The command that opens the episode in Rerun."""


def _attr(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    return html.escape(str(value), quote=True)


def _badges(e: InspectedEpisode) -> str:
    m = e.metrics
    out = []
    if m.strict:
        out.append('<span class="badge ok">strict</span>')
    elif m.loose:
        out.append('<span class="badge loose">loose only</span>')
    elif m.strict is None:
        out.append('<span class="badge unknown">outcome unknown</span>')
    else:
        out.append('<span class="badge fail">failed</span>')
    if m.disturbance:
        out.append(f'<span class="badge dist">{html.escape(m.disturbance)}</span>')
    for f in e.flags:
        out.append(f'<span class="badge flag" title="{html.escape(f.text)}">{f.metric}</span>')
    return "".join(out)


def _facts(e: InspectedEpisode) -> str:
    row = e.row()
    cells = []
    for spec in METRICS:
        v = row[spec.name]
        text = "-" if v is None else (f"{v:.3g}" if isinstance(v, float) else str(v))
        cells.append(f"<dt>{spec.name}</dt><dd>{html.escape(text)} {spec.unit}</dd>")
    if e.metrics.required_force is None:
        cells.append(f"<dt>required</dt><dd>n/a: {html.escape(e.metrics.required_note)}</dd>")
    else:
        cells.append(f"<dt>required</dt><dd>{e.metrics.required_force:.3g} N</dd>")
    return "<dl>" + "".join(cells) + "</dl>"


def _line(e: InspectedEpisode) -> str:
    m = e.metrics
    needs = f"{m.required_force:.0f} N" if m.required_force is not None else "n/a"
    return f"{m.duration:.1f} s, {m.operator}, peak {m.peak_force:.0f} N (needs {needs})"


def card_html(card: Card) -> str:
    e = card.episode
    m = e.metrics
    data = " ".join(f'data-{s.name.replace("_", "-")}="{_attr(m.value(s.name))}"' for s in METRICS)
    flags = " ".join(e.flag_names)
    image = (
        f'<img src="{html.escape(card.thumbnail)}" loading="lazy" alt="{html.escape(m.episode_id)}'
        f' at its peak offset" width="160">'
        if card.thumbnail
        else '<div class="noimg">no image</div>'
    )
    link = (
        f'<a href="{html.escape(card.rrd)}">{html.escape(card.rrd)}</a>, open it with:'
        if card.rrd
        else "open in Rerun:"
    )
    return (
        f'<article class="card" data-episode="{_attr(m.episode_id)}" '
        f'data-strict="{_attr(m.strict)}" data-flags="{_attr(flags)}" {data}>'
        f'{image}<h2>{html.escape(m.episode_id)}</h2><p class="line">{html.escape(_line(e))}</p>'
        f'<div class="badges">{_badges(e)}</div>'
        f'<div class="sparks"><span>z force</span>{card.force_svg}'
        f"<span>z offset</span>{card.offset_svg}</div>"
        f"<details><summary>metrics</summary>{_facts(e)}</details>"
        f'<p class="open">{link}<br><code>{html.escape(card.command)}</code></p></article>'
    )


STYLE = """
body{font-family:system-ui,sans-serif;margin:1rem;background:#f6f7f9;color:#1f2933}
header{display:flex;flex-wrap:wrap;gap:.6rem;align-items:center;margin-bottom:1rem}
select,input{font:inherit;padding:.15rem}
#value{width:5rem}
.line{font-size:.75rem;margin:.1rem 0 .3rem}
#cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(200px,1fr));gap:.7rem}
.card{background:#fff;border:1px solid #d8dde3;border-radius:6px;padding:.5rem}
.card[hidden]{display:none}
.card img,.noimg{width:160px;height:120px;object-fit:cover;background:#e4e7eb;display:block}
.noimg{display:flex;align-items:center;justify-content:center;color:#7b8794}
h2{font-size:.9rem;margin:.3rem 0}
.badge{display:inline-block;font-size:.7rem;padding:0 .3rem;margin:0 .2rem .2rem 0;
  border-radius:3px}
.ok{background:#c6f6d5}.loose{background:#fefcbf}.fail{background:#fed7d7}
.unknown{background:#e2e8f0}
.dist{background:#e9d8fd}.flag{background:#feb2b2;cursor:help}
.sparks span{font-size:.7rem;color:#52606d;display:block}
dl{display:grid;grid-template-columns:auto auto;font-size:.7rem;margin:.2rem 0}
dd{margin:0}.open{font-size:.7rem;word-break:break-all}
"""

SCRIPT = """
(function(){
  const metrics = JSON.parse(document.getElementById('metrics').textContent);
  const box = document.getElementById('cards');
  const cards = Array.from(box.querySelectorAll('.card'));
  const el = id => document.getElementById(id);
  const attr = name => 'data-' + name.replace(/_/g, '-');
  for (const sel of [el('sort'), el('metric')]) {
    for (const m of metrics) {
      const o = document.createElement('option');
      o.value = m.name; o.textContent = m.name + (m.unit ? ' (' + m.unit + ')' : '');
      sel.appendChild(o);
    }
  }
  const num = (card, name) => {
    const v = card.getAttribute(attr(name));
    return v === null || v === '' ? null : Number(v);
  };
  const tests = {'<': (a, b) => a < b, '<=': (a, b) => a <= b, '>': (a, b) => a > b,
                 '>=': (a, b) => a >= b, '=': (a, b) => a === b};
  function apply() {
    const metric = el('metric').value, op = el('op').value, raw = el('value').value.trim();
    const bound = raw === '' ? null : Number(raw);
    let shown = 0;
    for (const c of cards) {
      let keep = true;
      if (el('flagged').checked && c.dataset.flags === '') keep = false;
      if (el('strict').checked && c.dataset.strict !== '1') keep = false;
      if (keep && metric && bound !== null && !Number.isNaN(bound)) {
        const v = num(c, metric);
        keep = v !== null && tests[op](v, bound);
      }
      c.hidden = !keep;
      if (keep) shown += 1;
    }
    const key = el('sort').value, sign = el('order').value === 'desc' ? -1 : 1;
    const sorted = cards.slice().sort((a, b) => {
      if (key === 'episode') return sign * a.dataset.episode.localeCompare(b.dataset.episode);
      const x = num(a, key), y = num(b, key);
      if (x === null) return y === null ? 0 : 1;
      if (y === null) return -1;
      return sign * (x - y);
    });
    for (const c of sorted) box.appendChild(c);
    el('count').textContent = shown + ' of ' + cards.length + ' shown';
  }
  for (const id of ['sort', 'order', 'metric', 'op', 'value', 'flagged', 'strict']) {
    el(id).addEventListener('input', apply);
    el(id).addEventListener('change', apply);
  }
  window.gallery = {apply: apply,
    visible: () => cards.filter(c => !c.hidden).map(c => c.dataset.episode)};
  apply();
})();
"""


def page_html(title: str, cards: list[Card], summary: str) -> str:
    metrics = json.dumps([{"name": s.name, "unit": s.unit} for s in METRICS])
    body = "\n".join(card_html(c) for c in cards)
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="icon" href="data:,">
<title>{html.escape(title)}</title><style>{STYLE}</style></head>
<body><header><strong>{html.escape(title)}</strong><span>{html.escape(summary)}</span>
<label>sort <select id="sort"><option value="episode">episode</option></select></label>
<select id="order"><option value="asc">ascending</option>
<option value="desc">descending</option></select>
<label>filter <select id="metric"><option value="">(none)</option></select></label>
<select id="op"><option>&lt;</option><option>&lt;=</option><option>&gt;</option>
<option>&gt;=</option><option>=</option></select>
<input id="value" type="number" step="any" size="6" aria-label="filter value">
<label><input id="flagged" type="checkbox"> flagged only</label>
<label><input id="strict" type="checkbox"> strict only</label>
<span id="count"></span></header>
<main id="cards">
{body}
</main>
<script type="application/json" id="metrics">{metrics}</script>
<script>{SCRIPT}</script>
</body></html>
"""
