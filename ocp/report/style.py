"""The style sheet of a report page, inlined in its ``<style>`` element (screen and print)."""

CSS = """
:root { --ink: #1d2330; --muted: #5b6474; --line: #d6dae1; --band: #f4f6f9; --accent: #1f5fa8;
        --ok: #1c7c3c; --ok-bg: #e3f4e8; --warn: #8a5a00; --warn-bg: #fff3d6;
        --fail: #a3222a; --fail-bg: #fde5e6; }
* { box-sizing: border-box; }
body { margin: 0 auto; max-width: 1180px; padding: 24px 28px 48px; color: var(--ink);
       font: 14px/1.45 -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
h1 { font-size: 26px; margin: 0 0 10px; }
h2 { font-size: 20px; margin: 0 0 10px; }
h3 { font-size: 16px; margin: 22px 0 8px; color: var(--accent); }
header p { max-width: 80ch; }
code, pre { font-family: "SFMono-Regular", Menlo, Consolas, "Liberation Mono", monospace; font-size: 12.5px; }
pre.summary { background: var(--band); border-left: 4px solid var(--accent); padding: 8px 12px;
              white-space: pre-wrap; word-break: break-word; margin: 0 0 12px; }
nav { margin: 20px 0 28px; }
section.task { border-top: 2px solid var(--line); padding-top: 18px; margin-top: 30px; }
section.task h2 .kind { font-size: 13px; font-weight: normal; color: var(--muted); text-transform: uppercase;
                        letter-spacing: 0.04em; margin: 0 6px; }
table { border-collapse: collapse; margin: 6px 0 14px; font-size: 13px; }
caption { caption-side: top; text-align: left; font-weight: 600; padding: 4px 0; }
th, td { border: 1px solid var(--line); padding: 3px 8px; vertical-align: top; text-align: left; }
thead th { background: var(--band); font-weight: 600; }
tbody tr:nth-child(even) td { background: #fafbfc; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.facts th { background: var(--band); font-weight: 600; white-space: nowrap; }
table.facts td { min-width: 14em; }
tr.warn td { background: var(--warn-bg) !important; }
tr.fail td { background: var(--fail-bg) !important; }
.scroll { overflow-x: auto; max-width: 100%; }
.grid { display: flex; flex-wrap: wrap; gap: 0 24px; align-items: flex-start; }
.si { display: block; color: var(--muted); font-size: 11.5px; }
.small { font-size: 12px; color: var(--muted); }
.block { display: block; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 10px; font-size: 12px; font-weight: 600;
         vertical-align: middle; white-space: nowrap; }
.badge.success { color: var(--ok); background: var(--ok-bg); }
.badge.warning { color: var(--warn); background: var(--warn-bg); }
.badge.failure { color: var(--fail); background: var(--fail-bg); }
.badge.muted { color: var(--muted); background: var(--band); }
.flag { color: var(--warn); font-size: 11px; font-weight: 600; }
p.note { padding: 8px 12px; border-radius: 4px; max-width: 95ch; }
p.note.info { background: var(--band); }
p.note.warning { background: var(--warn-bg); color: var(--warn); }
p.note.failure { background: var(--fail-bg); color: var(--fail); }
figure { margin: 12px 0 20px; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { color: var(--muted); font-size: 12.5px; margin-top: 4px; }
details { margin: 8px 0 12px; }
details summary { cursor: pointer; color: var(--accent); font-weight: 600; }
ul.files { margin: 4px 0; padding-left: 20px; color: var(--muted); }
p.files-title { margin: 14px 0 0; color: var(--muted); font-size: 12px; }
a { color: var(--accent); }
footer { margin-top: 40px; border-top: 1px solid var(--line); padding-top: 8px; color: var(--muted); font-size: 12px; }
@media print {
  body { max-width: none; padding: 0; font-size: 11px; }
  nav a { color: inherit; text-decoration: none; }
  section.task { break-before: page; }
  table, figure { break-inside: avoid; }
  details > *:not(summary) { display: block; }
}
"""
