// The HTML report's one style sheet; system fonts only, so nothing is fetched.
#ifndef IRONFIT_REPORT_HTML_STYLE_H_
#define IRONFIT_REPORT_HTML_STYLE_H_

namespace ironfit {

inline constexpr char kStyle[] = R"css(
:root { --ink: #1f2933; --muted: #616e7c; --line: #e4e7eb; --head: #cbd2d9;
  --accent: #2766a8; --orange: #c2610c; --warn-bg: #fff8e1; --warn-edge: #f0b429;
  --err-bg: #fdecea; --err: #b3261e; }
* { box-sizing: border-box; }
body { margin: 0; background: #f4f6f8; color: var(--ink);
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial,
  sans-serif; }
main { max-width: 1200px; margin: 0 auto; padding: 28px 24px 40px; }
h1 { font-size: 26px; font-weight: 650; margin: 0 0 6px; letter-spacing: -0.01em; }
h2 { font-size: 20px; font-weight: 650; margin: 0 0 14px; }
h3 { font-size: 15px; font-weight: 650; margin: 22px 0 8px; }
code, .mono { font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace;
  font-size: 0.9em; }
.file { background: #e4e9ef; border-radius: 4px; padding: 1px 6px; word-break: break-all; }
.meta { color: var(--muted); margin: 0; }
.meta span + span::before { content: "\00B7"; margin: 0 8px; color: #9aa5b1; }
.banner { border-radius: 10px; padding: 14px 20px; margin-top: 18px; border: 2px solid; }
.banner.pass { background: #e3f4e8; border-color: #1e6b34; color: #1e6b34; }
.banner.fail { background: var(--err-bg); border-color: var(--err); color: var(--err); }
.banner .word { font-size: 24px; font-weight: 750; margin: 0; letter-spacing: 0.02em; }
.banner .verdict { display: block; color: var(--ink); margin-top: 2px; }
.banner ul { margin: 6px 0 0; padding-left: 20px; color: var(--ink); font-weight: 600; }
section.imu { background: #fff; border: 1px solid var(--line); border-radius: 10px;
  padding: 22px 26px 26px; margin-top: 22px; box-shadow: 0 1px 3px rgba(31, 41, 51, 0.06); }
.badge { display: inline-block; vertical-align: 3px; margin-left: 8px; font-size: 12px;
  font-weight: 600; padding: 2px 9px; border-radius: 999px; }
.badge.ok { background: #e3f4e8; color: #1e6b34; }
.badge.fail { background: var(--err-bg); color: var(--err); }
.counts { display: grid; grid-template-columns: repeat(4, 1fr); gap: 12px; margin: 0 0 18px; }
.count { border: 1px solid var(--line); border-radius: 8px; padding: 8px 14px; }
.count .n { display: block; font-size: 22px; font-weight: 600;
  font-variant-numeric: tabular-nums; }
.count .what { color: var(--muted); font-size: 13px; }
.columns { display: grid; grid-template-columns: minmax(0, 0.9fr) minmax(0, 1.1fr); gap: 28px;
  align-items: start; }
table { border-collapse: collapse; width: 100%; font-size: 14px;
  font-variant-numeric: tabular-nums; }
caption { text-align: left; font-weight: 650; padding: 0 0 6px; }
th, td { padding: 4px 8px; border-bottom: 1px solid var(--line); }
thead th { color: var(--muted); font-size: 12.5px; font-weight: 600; text-align: right;
  vertical-align: bottom; border-bottom: 2px solid var(--head); white-space: nowrap; }
thead th:first-child, tbody th { text-align: left; padding-left: 0; }
tbody th { font-weight: 500; white-space: nowrap; }
td { text-align: right; white-space: nowrap; }
td.sd { color: var(--muted); }
tr.fit td { font-weight: 600; }
.unit { color: var(--muted); font-weight: 400; }
.note { color: var(--muted); font-size: 13px; margin: 8px 0 0; }
p.note + table { margin-top: 20px; }
.box { border-radius: 8px; padding: 12px 16px; margin: 0 0 18px; }
.box h3 { margin: 0 0 6px; }
.box ul { margin: 0; padding-left: 20px; }
.box li + li { margin-top: 4px; }
.warnings { background: var(--warn-bg); border-left: 4px solid var(--warn-edge); }
.error { background: var(--err-bg); border-left: 4px solid var(--err); }
.error .exit { color: var(--err); font-weight: 600; }
dl.details { display: grid; grid-template-columns: max-content 1fr; gap: 2px 14px; margin: 0;
  font-size: 14px; }
dl.details dt { color: var(--muted); }
dl.details dd { margin: 0; font-variant-numeric: tabular-nums; }
figure { margin: 22px 0 0; }
figure svg { display: block; width: 100%; height: auto; border: 1px solid var(--line);
  border-radius: 6px; }
figcaption { color: var(--muted); font-size: 13px; margin-top: 6px; }
.pair { display: grid; grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); gap: 18px; }
footer { color: var(--muted); font-size: 13px; margin-top: 26px; }
@media (max-width: 900px) { .columns, .pair { grid-template-columns: 1fr; } }
)css";

}  // namespace ironfit

#endif  // IRONFIT_REPORT_HTML_STYLE_H_
