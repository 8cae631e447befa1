// The live page: the HTML report's style sheet (report/html_style.h) plus what only a live view
// needs, a static skeleton whose every number is filled in by the inline script, and the script.
// The script sets text with textContent only, never innerHTML: the snapshot carries strings
// from the device's stream (the source name, messages) that must not become markup.
#include "report/live_page.h"

#include "report/html_style.h"
#include "report/xml_writer.h"

namespace ironfit {
namespace {

// Added to kStyle: the banner's live states, the settle bar, the coverage grid, the projections.
constexpr char kLiveStyle[] = R"css(
.banner.wait { background: #eef2f7; border-color: var(--muted); color: var(--muted); }
.banner.live { background: #e8f0fa; border-color: var(--accent); color: var(--accent); }
.banner.stopped { background: var(--warn-bg); border-color: var(--warn-edge); color: #8d5b00; }
.settle { display: flex; align-items: center; gap: 12px; margin-top: 8px; color: var(--ink); }
.bar { flex: 0 0 260px; height: 10px; background: #fff; border: 1px solid var(--head);
  border-radius: 999px; overflow: hidden; }
.bar div { height: 100%; width: 0; background: var(--accent); }
.counts { grid-template-columns: repeat(6, 1fr); }
table.cov { width: auto; border-collapse: separate; border-spacing: 2px; font-size: 11px; }
table.cov th { color: var(--muted); font-weight: 500; padding: 0 4px; border: 0;
  text-align: right; }
table.cov td { width: 34px; height: 22px; padding: 0; text-align: center; border: 0;
  border-radius: 3px; color: #fff; }
table.cov td.empty { background: var(--err-bg); color: var(--err); font-weight: 700; }
.triple { display: grid; grid-template-columns: repeat(3, minmax(0, 1fr)); gap: 18px;
  margin-bottom: 8px; }
.triple figure { margin: 0; }
canvas { display: block; width: 100%; aspect-ratio: 1; border: 1px solid var(--line);
  border-radius: 6px; background: #fff; }
dl.details + table { margin-top: 16px; }
td.pass { color: #1e6b34; font-weight: 600; }
td.fail { color: var(--err); font-weight: 600; }
)css";

// Ids the script fills; the layout follows the HTML report (banner, counts, two columns), with
// the projections first under the counts: the sphere filling is what a user turning a device
// watches.
constexpr char kBody[] = R"html(
<p class="meta"><span id="source">no source yet</span><span id="elapsed">0 s</span></p>
<section class="banner wait" id="status">
<p class="word" id="state">waiting for samples</p>
<span class="verdict" id="message">the page fills in as soon as the session sends its first
snapshot</span>
<div class="settle"><div class="bar"><div id="settle-fill"></div></div>
<span id="settle-text">gates not held yet</span></div>
</section>
<section class="imu">
<div class="counts">
<div class="count"><span class="n" id="received">0</span>
<span class="what">lines received</span></div>
<div class="count"><span class="n" id="samples">0</span><span class="what">samples</span></div>
<div class="count"><span class="n" id="kept">0</span><span class="what">kept</span></div>
<div class="count"><span class="n" id="dropped_close">0</span>
<span class="what">dropped (too close to kept ones)</span></div>
<div class="count"><span class="n" id="other">0</span><span class="what">other lines</span></div>
<div class="count"><span class="n" id="bad">0</span><span class="what">bad lines</span></div>
</div>
<div class="triple">
<figure><canvas id="xy" data-points="0"></canvas><figcaption>XY: calibrated field, µT; the
circle is the fitted field strength</figcaption></figure>
<figure><canvas id="yz" data-points="0"></canvas><figcaption>YZ</figcaption></figure>
<figure><canvas id="xz" data-points="0"></canvas><figcaption>XZ</figcaption></figure>
</div>
<div class="columns">
<div>
<h3>Coverage <span class="unit" id="coverage">0 %</span></h3>
<table class="cov" id="cov"></table>
<p class="note">One cell per equal area of the sphere: rows are zones of z/|B| (+Z at the top),
columns sectors of longitude from +X towards +Y; × marks a cell with no kept sample.</p>
<h3>Missing orientations</h3>
<ul id="missing"><li>none yet</li></ul>
</div>
<div>
<h3>Fit</h3>
<dl class="details">
<dt>rms</dt><dd id="rms">–</dd>
<dt>direction uncertainty</dt><dd id="direction">–</dd>
<dt>field</dt><dd id="field">–</dd>
<dt>hard-iron offset</dt><dd id="offset">–</dd>
<dt>soft iron</dt><dd id="soft_iron">–</dd>
</dl>
<table>
<caption>Quality gates</caption>
<thead><tr><th>gate</th><th>value</th><th>limit</th><th>result</th></tr></thead>
<tbody id="gates"><tr><th>no fit yet</th><td></td><td></td><td></td></tr></tbody>
</table>
</div>
</div>
</section>
)html";

// The script. Every member of the snapshot may be absent or null (a fit not made yet, an older
// session): each is drawn as "–" then, never an exception that would stop later redraws.
constexpr char kScript[] = R"js(
"use strict";
const $ = (id) => document.getElementById(id);
const num = (v) => typeof v === "number" && isFinite(v);
const fixed = (v, digits) => (num(v) ? v.toFixed(digits) : "–");
const set = (id, text) => { $(id).textContent = text; };
const STATES = { collecting: "live", settling: "live", done: "pass", stopped: "stopped",
  fault: "fail" };

function banner(word, kind, message) {
  $("status").className = "banner " + kind;
  set("state", word);
  set("message", message);
}

function coverageGrid(cells) {
  const table = $("cov");
  table.replaceChildren();
  const head = table.insertRow();
  head.appendChild(document.createElement("th"));
  for (let sector = 0; sector < 10; ++sector) {
    const th = document.createElement("th");
    th.textContent = sector * 36 + "°";
    head.appendChild(th);
  }
  const most = Math.max(1, ...cells.filter(num));
  for (let zone = 9; zone >= 0; --zone) {  // +Z at the top.
    const row = table.insertRow();
    const th = document.createElement("th");
    th.textContent = zone === 9 ? "+Z" : zone === 0 ? "−Z" : (zone * 0.2 - 0.9).toFixed(1);
    row.appendChild(th);
    for (let sector = 0; sector < 10; ++sector) {
      const count = cells[zone * 10 + sector];
      const td = row.insertCell();
      if (!num(count) || count <= 0) {
        td.className = "empty";
        td.textContent = "×";
        continue;
      }
      // Shade by a square root of the count: a few samples already show, crowds do not swamp.
      const shade = 0.25 + 0.75 * Math.sqrt(count / most);
      td.style.background = "rgba(39, 102, 168, " + shade.toFixed(2) + ")";
      td.textContent = count;
    }
  }
}

function niceStep(extent) {
  const rough = extent / 3;
  const power = Math.pow(10, Math.floor(Math.log10(rough)));
  for (const m of [1, 2, 5, 10]) if (m * power >= rough) return m * power;
  return 10 * power;
}

function axes(g, size, scale, step, names) {
  const mid = size / 2;
  g.strokeStyle = "#cbd2d9";
  g.fillStyle = "#616e7c";
  g.lineWidth = 1;
  g.font = "11px system-ui, sans-serif";
  g.beginPath();
  g.moveTo(0, mid); g.lineTo(size, mid); g.moveTo(mid, 0); g.lineTo(mid, size);
  g.stroke();
  for (let t = step; t * scale < mid - 10; t += step) {
    for (const s of [-1, 1]) {
      const p = mid + s * t * scale;
      g.fillRect(p, mid - 3, 1, 6);
      g.fillRect(mid - 3, p, 6, 1);
      g.fillText(String(s * t), p - 8, mid + 14);
      g.fillText(String(-s * t), mid + 6, p + 4);
    }
  }
  // The axis names in the corners, clear of the points and the tick labels.
  g.fillText(names[0] + " µT →", size - 62, size - 8);
  g.fillText("↑ " + names[1] + " µT", 6, 14);
}

function projection(id, points, field, a, b, names) {
  const canvas = $(id);
  const ratio = window.devicePixelRatio || 1;
  const size = Math.max(200, canvas.clientWidth || 360);
  canvas.width = size * ratio;
  canvas.height = size * ratio;
  const g = canvas.getContext("2d");
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  let extent = num(field) ? field * 1.2 : 10;
  for (const p of points) extent = Math.max(extent, Math.abs(p[a]) * 1.05, Math.abs(p[b]) * 1.05);
  const scale = size / 2 / extent, mid = size / 2;
  axes(g, size, scale, niceStep(extent), names);
  g.fillStyle = "rgba(39, 102, 168, 0.45)";
  let drawn = 0;
  for (const p of points) {
    if (!num(p[a]) || !num(p[b])) continue;
    g.fillRect(mid + p[a] * scale - 1.5, mid - p[b] * scale - 1.5, 3, 3);
    ++drawn;
  }
  if (num(field)) {
    g.strokeStyle = "#c2610c";
    g.lineWidth = 1.5;
    g.setLineDash([6, 4]);
    g.beginPath();
    g.arc(mid, mid, field * scale, 0, 2 * Math.PI);
    g.stroke();
    g.setLineDash([]);
  }
  canvas.dataset.points = drawn;  // What was drawn, for a test reading the DOM.
}

function drawFit(fit) {
  const f = fit || {};
  set("rms", fixed(f.rms_percent, 2) + " %");
  set("direction", fixed(f.direction_uncertainty_deg, 2) + " °");
  set("field", fixed(f.field_ut, 2) + " µT");
  const vector = (v) => "[" + (Array.isArray(v) ? v : [null, null, null])
      .map((x) => fixed(x, 2)).join(", ") + "]";
  set("offset", vector(f.offset_ut) + " µT");
  set("soft_iron", Array.isArray(f.soft_iron) ? f.soft_iron.map(vector).join(" ") : "–");
}

function drawGates(gates) {
  const body = $("gates");
  body.replaceChildren();
  if (!Array.isArray(gates) || gates.length === 0) {
    body.insertRow().insertCell().textContent = "no gates yet";
    return;
  }
  for (const gate of gates) {
    const row = body.insertRow();
    const name = document.createElement("th");
    name.textContent = gate.gate;
    row.appendChild(name);
    row.insertCell().textContent = fixed(gate.value, 3);
    row.insertCell().textContent = fixed(gate.limit, 3);
    const result = row.insertCell();
    result.className = gate.passed ? "pass" : "fail";
    result.textContent = gate.passed ? "pass" : "fail";
  }
}

function drawSettle(settle) {
  const held = settle && num(settle.held_s) ? settle.held_s : 0;
  const needed = settle && num(settle.needed_s) && settle.needed_s > 0 ? settle.needed_s : 0;
  const part = needed > 0 ? Math.min(1, held / needed) : 0;
  $("settle-fill").style.width = (100 * part).toFixed(1) + "%";
  set("settle-text", needed > 0 ? "gates held " + held.toFixed(1) + " s of " +
      needed.toFixed(1) + " s" : "gates not held yet");
}

function draw(s) {
  const state = typeof s.state === "string" ? s.state : "unknown";
  banner(state, STATES[state] || "wait", s.message || "");
  set("source", s.source || "unknown source");
  set("elapsed", fixed(s.elapsed_s, 1) + " s");
  const lines = s.lines || {};
  for (const id of ["received", "samples", "kept", "dropped_close", "other", "bad"]) {
    set(id, num(lines[id]) ? String(lines[id]) : "–");
  }
  const coverage = s.coverage || {};
  set("coverage", fixed(num(coverage.fraction) ? 100 * coverage.fraction : NaN, 0) + " %");
  coverageGrid(Array.isArray(coverage.cells) ? coverage.cells : []);
  const missing = $("missing");
  missing.replaceChildren();
  const words = Array.isArray(s.missing) && s.missing.length ? s.missing : ["none"];
  for (const w of words) missing.appendChild(document.createElement("li")).textContent = w;
  drawFit(s.fit);
  drawGates(s.gates);
  drawSettle(s.settle);
  const points = Array.isArray(s.points_ut) ? s.points_ut.filter(Array.isArray) : [];
  const field = s.fit ? s.fit.field_ut : null;
  projection("xy", points, field, 0, 1, ["X", "Y"]);
  projection("yz", points, field, 1, 2, ["Y", "Z"]);
  projection("xz", points, field, 0, 2, ["X", "Z"]);
}

coverageGrid([]);
const events = new EventSource("events");
events.onmessage = (message) => {
  let snapshot;
  try {
    snapshot = JSON.parse(message.data);
  } catch (error) {
    banner("bad snapshot", "fail", "the session sent a snapshot that is not JSON: " + error);
    return;
  }
  draw(snapshot);
};
events.onerror = () => {
  banner("disconnected", "fail", "the live session does not answer (it finished, or it " +
      "stopped); the last numbers stay shown, and the page reconnects when it is back");
};
)js";

}  // namespace

std::string LivePageHtml(const std::string& title) {
  const std::string escaped = XmlEscape(title);
  std::string page;
  page.reserve(sizeof(kStyle) + sizeof(kLiveStyle) + sizeof(kBody) + sizeof(kScript) + 512);
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<title>" + escaped + "</title>\n<style>";
  page += kStyle;
  page += kLiveStyle;
  page += "</style>\n</head>\n<body>\n<main>\n<h1>" + escaped + "</h1>";
  page += kBody;
  page += "</main>\n<script>";
  page += kScript;
  page += "</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace ironfit
