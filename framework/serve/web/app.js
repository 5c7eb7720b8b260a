// The live view's page: polls /api/state, shows the MJPEG stream of an image channel, plots one
// numeric field of a channel, and sends mode commands. No framework, no download.
"use strict";

const params = new URLSearchParams(location.search);
const token = params.get("token") || "";
const withToken = (url) => token ? url + (url.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token) : url;
const $ = (id) => document.getElementById(id);

let info = null;
let previous = null;  // the last state, for rates
let plot = { channel: -1, field: "", after: 0, points: [] };

function cell(row, text, cls) {
  const td = row.insertCell();
  td.textContent = text;
  if (cls) td.className = cls;
  return td;
}

function showModes(current) {
  const box = $("modes");
  if (box.childElementCount === 0) {
    for (const name of info.modes) {
      const b = document.createElement("button");
      b.textContent = name;
      b.dataset.mode = name;
      b.addEventListener("click", () => requestMode(name));
      box.appendChild(b);
    }
  }
  for (const b of box.children) b.classList.toggle("current", b.dataset.mode === current);
  $("mode").textContent = current || "–";
}

async function requestMode(name) {
  $("ack").textContent = "requesting " + name + "…";
  const r = await fetch(withToken("/api/mode"), { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ mode: name }) });
  const body = await r.json();
  $("ack").textContent = r.ok ? "requested " + name + " (request " + body.request_id + ")" : "refused: " + body.error;
  $("ack").dataset.request = r.ok ? String(body.request_id) : "";
}

function showAck(acks) {
  const want = $("ack").dataset.request;
  if (!want) return;
  for (const a of acks) {
    if (String(a.v.request_id) !== want) continue;
    const ok = a.v.success;
    $("ack").textContent = (ok ? "ack: " : "refused: ") + a.v.previous_mode + " → " + a.v.mode + " at t = " + a.t.toFixed(3) + " s" +
      (a.v.activated.length ? "; activated " + a.v.activated.join(", ") : "") +
      (a.v.deactivated.length ? "; deactivated " + a.v.deactivated.join(", ") : "") + (a.v.message ? "; " + a.v.message : "");
    $("ack").className = ok ? "muted" : "warn";
    $("ack").dataset.request = "";
  }
}

function showState(s) {
  $("clock").textContent = "t = " + s.now_s.toFixed(2) + " s (" + info.clock + " clock)";
  if (info.modes.length) showModes(s.mode);
  showAck(s.mode_acks);
  const prev = previous ? new Map(previous.instances.map((i) => [i.id, i])) : new Map();
  const dt = previous ? s.now_s - previous.now_s : 0;
  const body = $("instances").tBodies[0];
  body.replaceChildren();
  for (const i of s.instances) {
    const row = body.insertRow();
    row.dataset.instance = i.id;
    cell(row, i.id);
    cell(row, i.plugin);
    cell(row, i.state, "state-" + i.state);
    const p = prev.get(i.id);
    cell(row, p && dt > 0 ? ((i.steps - p.steps) / dt).toFixed(1) : "–", "num rate");
    cell(row, String(i.steps), "num steps");
    cell(row, (i.step_ns.p99 / 1000).toFixed(1), "num");
    cell(row, String(i.deadline_misses), i.deadline_misses ? "num warn" : "num");
    cell(row, String(i.errors), i.errors ? "num warn" : "num");
  }
  const cbody = $("connections").tBodies[0];
  cbody.replaceChildren();
  for (const c of s.connections) {
    const row = cbody.insertRow();
    cell(row, c.from);
    cell(row, c.to);
    cell(row, String(c.samples), "num");
    cell(row, String(c.drops), c.drops ? "num warn" : "num");
    cell(row, String(c.stale_events), c.stale_events ? "num warn" : "num");
  }
  const clients = s.server.clients.map((c) => c.kind + " " + c.remote + ": " + c.sent + " sent, " + c.dropped + " dropped");
  $("clients").textContent = clients.length ? clients.join(" · ") : "no other client";
  if (dt > 0 || !previous) previous = s;
}

async function pollState() {
  try {
    const r = await fetch(withToken("/api/state"));
    if (r.ok) showState(await r.json());
    else $("clock").textContent = "state: " + (await r.json()).error;
  } catch (e) {
    $("clock").textContent = "the deployment has ended (" + e.message + ")";
    return;
  }
  setTimeout(pollState, 250);
}

// Numeric leaves of a JSON value, as "a.b[2].c" paths.
function numericPaths(v, prefix, out) {
  if (typeof v === "number") out.push(prefix);
  else if (Array.isArray(v)) v.slice(0, 16).forEach((x, k) => numericPaths(x, prefix + "[" + k + "]", out));
  else if (v && typeof v === "object") for (const [k, x] of Object.entries(v)) numericPaths(x, prefix ? prefix + "." + k : k, out);
  return out;
}

function valueAt(v, path) {
  for (const part of path.match(/[^.[\]]+/g) || []) {
    if (v === null || v === undefined) return undefined;
    v = v[/^\d+$/.test(part) ? Number(part) : part];
  }
  return typeof v === "number" ? v : undefined;
}

function drawPlot() {
  const canvas = $("plot");
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  const pts = plot.points;
  if (pts.length < 2) return;
  const t1 = pts[pts.length - 1][0];
  const t0 = Math.max(pts[0][0], t1 - 10);
  const shown = pts.filter((p) => p[0] >= t0);
  let lo = Math.min(...shown.map((p) => p[1]));
  let hi = Math.max(...shown.map((p) => p[1]));
  if (hi - lo < 1e-12) { lo -= 1; hi += 1; }
  const x = (t) => 40 + (canvas.width - 50) * (t - t0) / Math.max(t1 - t0, 1e-9);
  const y = (v) => canvas.height - 20 - (canvas.height - 30) * (v - lo) / (hi - lo);
  g.strokeStyle = "#2f6fde";
  g.lineWidth = 1.5;
  g.beginPath();
  shown.forEach((p, k) => (k ? g.lineTo(x(p[0]), y(p[1])) : g.moveTo(x(p[0]), y(p[1]))));
  g.stroke();
  g.fillStyle = "#6b7385";
  g.font = "11px sans-serif";
  g.fillText(hi.toPrecision(4), 2, 12);
  g.fillText(lo.toPrecision(4), 2, canvas.height - 22);
  g.fillText("t = " + t0.toFixed(1) + " … " + t1.toFixed(1) + " s", 40, canvas.height - 4);
  $("plot-value").textContent = plot.field + " = " + shown[shown.length - 1][1].toPrecision(6);
}

async function pollPlot() {
  if (plot.channel >= 0) {
    try {
      const r = await fetch(withToken("/api/samples?channel=" + plot.channel + "&after=" + plot.after));
      const body = await r.json();
      plot.after = body.last;
      const fields = $("plot-field");
      if (body.samples.length && fields.options.length === 0) {
        for (const p of numericPaths(body.samples[0].v, "", [])) fields.add(new Option(p, p));
        const preferred = [...fields.options].find((o) => /^(force|wrench\.force|k|stiffness|position)/.test(o.value) && !/^header/.test(o.value));
        if (preferred) fields.value = preferred.value;
        plot.field = fields.value;
      }
      for (const s of body.samples) {
        const v = valueAt(s.v, plot.field);
        if (v !== undefined) plot.points.push([s.t, v]);
      }
      if (plot.points.length > 4000) plot.points.splice(0, plot.points.length - 4000);
      drawPlot();
    } catch (e) {
      return;
    }
  }
  setTimeout(pollPlot, 100);
}

function choosePlot(channel) {
  plot = { channel: Number(channel), field: "", after: 0, points: [] };
  $("plot-field").replaceChildren();
}

async function start() {
  const r = await fetch(withToken("/api/info"));
  info = await r.json();
  if (!r.ok) {
    $("clock").textContent = info.error;
    return;
  }
  $("name").textContent = info.name;
  document.title = "RSOI " + info.name;
  if (info.graph) $("graph-img").src = "graph.svg";
  else $("graph").textContent = "no graph (Graphviz is not installed)";
  if (!info.modes.length) $("modes-section").style.display = "none";
  const images = info.channels.filter((c) => c.image);
  for (const c of images) $("image-channel").add(new Option(c.topic, c.id));
  const showImage = () => { $("image").src = withToken("/stream/" + $("image-channel").value + ".mjpeg"); };
  $("image-channel").addEventListener("change", showImage);
  // The overlay first, where there is one.
  const overlay = images.find((c) => /overlay/.test(c.topic));
  if (overlay) $("image-channel").value = String(overlay.id);
  if (images.length) showImage();
  else $("image-section").style.display = "none";
  const plottable = info.channels.filter((c) => c.plottable && !c.topic.startsWith("/runtime/"));
  for (const c of plottable) $("plot-channel").add(new Option(c.topic + " (" + c.type + ")", c.id));
  const force = plottable.find((c) => /wrench|force/.test(c.topic));
  if (force) $("plot-channel").value = String(force.id);
  $("plot-channel").addEventListener("change", (e) => choosePlot(e.target.value));
  $("plot-field").addEventListener("change", (e) => { plot.field = e.target.value; plot.points = []; });
  if (plottable.length) choosePlot($("plot-channel").value);
  pollState();
  pollPlot();
}

start();
