#!/usr/bin/env node
// The live view (`rsoi run --serve`) checked by code RSOI did not write: Foxglove's own WebSocket
// client (@foxglove/ws-protocol's FoxgloveClient over the `ws` package), Foxglove's ROS 2 CDR
// decoder, and Debian's Chromium driven by playwright-core. Starts the deployment itself, drives
// it, checks, and exits 1 with the reason on stderr when a check fails.
//
// Usage: RSOI_NODE_MODULES=<build>/node/node_modules node live_view.mjs SCENARIO --rsoi BIN
//          --manifest M --out DIR [--plugin-path DIR] [--chromium /usr/bin/chromium]
//   foxglove      every output port advertised with its ROS 2 schema; subscribed samples decode
//                 and equal what the CSV sink wrote; a mode switch by clientPublish is acked
//   slow-clients  ten clients subscribed to all but the images and one to everything that stops
//                 reading for 10 s: the
//                 drops are the stopped client's alone, the others keep receiving
//   page          the page in headless Chromium: graph, live rates, the image stream, a mode button

import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const children = [];  // rsoi processes this script started, stopped when it fails
function fail(message) {
  process.stderr.write(`live_view.mjs: ${message}\n`);
  for (const c of children) c.kill("SIGKILL");
  process.exit(1);
}
if (!process.env.RSOI_NODE_MODULES) fail("RSOI_NODE_MODULES is not set (scripts/setup installs <build>/node/node_modules)");
const require = createRequire(path.join(process.env.RSOI_NODE_MODULES, "noop.js"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const { parse: parseMessageDefinition } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const args = { scenario: process.argv[2], pluginPath: [] };
for (let i = 3; i < process.argv.length; i += 2) {
  const [k, v] = [process.argv[i], process.argv[i + 1]];
  if (k === "--rsoi") args.rsoi = v;
  else if (k === "--manifest") args.manifest = v;
  else if (k === "--out") args.out = v;
  else if (k === "--plugin-path") args.pluginPath.push(v);
  else if (k === "--chromium") args.chromium = v;
  else if (k === "--clients") args.clients = Number(v);
  else if (k === "--seconds") args.seconds = Number(v);
  else fail(`unknown option ${k}`);
}
if (!args.rsoi || !args.manifest || !args.out) fail("--rsoi, --manifest and --out are required");

const show = (v) => JSON.stringify(v, (k, x) => (typeof x === "bigint" ? x.toString() : x));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const log = (m) => process.stdout.write(`${m}\n`);
function check(ok, message) {
  if (!ok) throw new Error(message);
}

// Starts `rsoi run M --serve 127.0.0.1:0`; resolves with the child and the port it printed.
function startRsoi(extra, duration) {
  fs.rmSync(args.out, { recursive: true, force: true });
  const argv = ["run", args.manifest, "--serve", "127.0.0.1:0", "--out", args.out, "--duration", String(duration),
    ...args.pluginPath.flatMap((p) => ["--plugin-path", p]), ...extra];
  const child = spawn(args.rsoi, argv, { stdio: ["ignore", "pipe", "pipe"] });
  children.push(child);
  let stderr = "";
  child.done = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`rsoi printed no live view address in 60 s:\n${stderr}`)), 60000);
    child.stderr.on("data", (d) => {
      stderr += d.toString();
      const m = /live view: http:\/\/127\.0\.0\.1:(\d+)\//.exec(stderr);
      if (m && !child.port) {
        child.port = Number(m[1]);
        clearTimeout(timer);
        resolve(child);
      }
    });
    child.stdout.on("data", () => {});
    child.on("exit", (code) => reject(new Error(`rsoi exited (${code}) before serving:\n${stderr}`)));
    child.stderrText = () => stderr;
  });
}

function connect(port) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const state = { ws, client, channels: new Map(), serverInfo: null, statuses: [] };
  state.ready = new Promise((resolve) => {
    client.on("serverInfo", (info) => (state.serverInfo = info));
    client.on("advertise", (channels) => {
      for (const c of channels) state.channels.set(c.id, c);
      resolve(state);
    });
  });
  client.on("status", (s) => state.statuses.push(s));
  client.on("error", (e) => state.statuses.push({ level: 2, message: String(e) }));
  return state;
}

function readerFor(channel) {
  check(channel.encoding === "cdr" && channel.schemaEncoding === "ros2msg",
    `${channel.topic}: expected cdr with a ros2msg schema, got ${channel.encoding}/${channel.schemaEncoding}`);
  return new MessageReader(parseMessageDefinition(channel.schema, { ros2: true }));
}

function readCsv(file) {
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const header = lines[0].split(",");
  return lines.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [header[i], v])));
}

const near = (a, b) => Math.abs(a - b) <= 1e-8 * Math.max(1, Math.abs(a), Math.abs(b));

async function foxglove() {
  const rsoi = await startRsoi([], 25);
  const c = connect(rsoi.port);
  await c.ready;
  check(c.serverInfo && c.serverInfo.name === "rsoi live_teleop", `serverInfo name: ${c.serverInfo && c.serverInfo.name}`);
  check(c.serverInfo.capabilities.includes("clientPublish"), "the server does not offer clientPublish");
  const byTopic = new Map([...c.channels.values()].map((ch) => [ch.topic, ch]));
  const expected = {
    "/force_sensor/wrench": "geometry_msgs/msg/WrenchStamped",
    "/slave/measured_cp": "geometry_msgs/msg/PoseStamped",
    "/camera/stereo/left": "sensor_msgs/msg/Image",
    "/camera/stereo/right": "sensor_msgs/msg/Image",
    "/runtime/mode_ack": "rsoi_msgs/msg/ModeAck",
  };
  for (const [topic, schema] of Object.entries(expected)) {
    check(byTopic.has(topic), `${topic} is not advertised (advertised: ${[...byTopic.keys()].join(", ")})`);
    check(byTopic.get(topic).schemaName === schema, `${topic}: schemaName ${byTopic.get(topic).schemaName}, expected ${schema}`);
  }
  log(`advertised ${c.channels.size} channels`);
  const wrench = byTopic.get("/force_sensor/wrench");
  const image = byTopic.get("/camera/stereo/left");
  const ack = byTopic.get("/runtime/mode_ack");
  const readers = new Map([wrench, image, ack].map((ch) => [ch.id, readerFor(ch)]));
  const subs = new Map();
  for (const ch of [wrench, image, ack]) subs.set(c.client.subscribe(ch.id), ch);
  const got = { wrench: [], images: [], acks: [] };
  c.client.on("message", ({ subscriptionId, data }) => {
    const ch = subs.get(subscriptionId);
    if (!ch) return;
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    const message = readers.get(ch.id).readMessage(bytes);
    if (ch === ack) got.acks.push(message);
    else if (ch === wrench) got.wrench.push(message);
    else got.images.push(message);
  });
  for (let i = 0; i < 200 && (got.wrench.length < 100 || got.images.length < 3); ++i) await sleep(50);
  check(got.wrench.length >= 100, `only ${got.wrench.length} wrench samples in 10 s`);
  check(got.images.length >= 3, `only ${got.images.length} images in 10 s`);
  const img = got.images[0];
  check(img.width > 0 && img.height > 0 && img.data.length === img.step * img.height,
    `an image of ${img.width}x${img.height}, step ${img.step}, ${img.data.length} bytes`);
  log(`received ${got.wrench.length} wrenches and ${got.images.length} images (${img.width}x${img.height} ${img.encoding})`);
  // A mode switch sent as Foxglove's Publish panel sends it.
  const cmd = c.client.advertise({ topic: "/runtime/mode_command", encoding: "json", schemaName: "rsoi.msg.ModeCommand" });
  c.client.sendMessage(cmd, new TextEncoder().encode(JSON.stringify({ mode: "blind" })));
  for (let i = 0; i < 100 && got.acks.length === 0; ++i) await sleep(50);
  check(got.acks.length === 1, `${got.acks.length} mode acks after the command (statuses: ${show(c.statuses)})`);
  const a = got.acks[0];
  check(a.mode === "blind" && a.previous_mode === "filming" && a.success === true, `ack ${show(a)}`);
  check(JSON.stringify(a.deactivated) === JSON.stringify(["camera"]), `deactivated ${JSON.stringify(a.deactivated)}`);
  log(`mode ack: ${a.previous_mode} -> ${a.mode}, deactivated ${a.deactivated}`);
  const imagesAtSwitch = got.images.length;
  await sleep(1500);
  check(got.images.length <= imagesAtSwitch + 3, `images kept coming after the camera was deactivated (${imagesAtSwitch} -> ${got.images.length})`);
  c.client.close();
  rsoi.kill("SIGINT");
  const end = await rsoi.done;
  check(end.code === 130, `rsoi exited with ${end.code} (${end.signal}) after SIGINT, expected 130:\n${rsoi.stderrText()}`);
  // What the client got is what the deployment wrote to CSV: same stamps, same values.
  const rows = new Map(readCsv(path.join(args.out, "force.csv")).map((r) => [r.stamp_s, r]));
  let matched = 0;
  for (const w of got.wrench) {
    const stamp = (w.header.stamp.sec + w.header.stamp.nanosec * 1e-9).toFixed(9);
    const r = rows.get(stamp);
    check(r !== undefined, `no CSV row at t = ${stamp}`);
    for (const axis of ["x", "y", "z"]) {
      check(near(w.wrench.force[axis], Number(r[`force.${axis}`])), `force.${axis} at ${stamp}: ${w.wrench.force[axis]} vs CSV ${r[`force.${axis}`]}`);
      check(near(w.wrench.torque[axis], Number(r[`torque.${axis}`])), `torque.${axis} at ${stamp}`);
    }
    ++matched;
  }
  const summary = JSON.parse(fs.readFileSync(path.join(args.out, "summary.json"), "utf8"));
  check(summary.serve && summary.serve.clients_total === 1, `summary.serve: ${JSON.stringify(summary.serve)}`);
  check(summary.mode_changes.length === 1 && summary.mode_changes[0].to === "blind", "the summary has no mode change to blind");
  log(`every one of the ${matched} wrench samples equals its CSV row; summary.serve ${JSON.stringify(summary.serve.clients[0])}`);
}

async function slowClients() {
  const rsoi = await startRsoi([], 25);
  const clients = [];
  for (let i = 0; i < 10; ++i) clients.push(connect(rsoi.port));
  await Promise.all(clients.map((c) => c.ready));
  const counts = clients.map(() => 0);
  // Ten readers of every channel but the raw images (eleven copies of two 640x384 videos at 30 Hz
  // are more than this machine's loopback and Node can carry, and every client would drop).
  clients.forEach((c, i) => {
    for (const ch of c.channels.values()) if (ch.schemaName !== "sensor_msgs/msg/Image") c.client.subscribe(ch.id);
    c.client.on("message", () => ++counts[i]);
  });
  // The stopped client: subscribes to everything, then its socket stops reading.
  const slow = new WebSocket(`ws://127.0.0.1:${rsoi.port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  let slowChannels = [];
  await new Promise((resolve) => slow.on("message", (data, binary) => {
    if (binary) return;
    const m = JSON.parse(data.toString());
    if (m.op === "advertise") {
      slowChannels = m.channels;
      slow.send(JSON.stringify({ op: "subscribe", subscriptions: slowChannels.map((ch, k) => ({ id: k, channelId: ch.id })) }));
      resolve();
    }
  }));
  await sleep(500);
  slow._socket.pause();
  const before = [...counts];
  log(`10 clients subscribed to every channel but the images, one to all ${slowChannels.length}; it stops reading for 10 s`);
  await sleep(10000);
  const during = counts.map((n, i) => n - before[i]);
  check(during.every((n) => n > 100), `a reading client received too little while another stalled: ${during}`);
  slow._socket.resume();
  await sleep(1000);
  for (const c of clients) c.client.close();
  slow.close();
  await sleep(300);
  rsoi.kill("SIGINT");
  const end = await rsoi.done;
  check(end.code === 130, `rsoi exited with ${end.code} after SIGINT:\n${rsoi.stderrText()}`);
  const summary = JSON.parse(fs.readFileSync(path.join(args.out, "summary.json"), "utf8"));
  const fox = summary.serve.clients.filter((c) => c.kind === "foxglove");
  check(fox.length === 11, `${fox.length} clients in the summary`);
  const dropping = fox.filter((c) => c.dropped > 0);
  check(dropping.length === 1, `clients that dropped: ${JSON.stringify(dropping)}`);
  check(dropping[0].subscriptions === slowChannels.length, "the dropping client is not the stopped one");
  const misses = summary.instances.reduce((n, i) => n + i.deadline_misses, 0);
  log(`drops: the stopped client ${dropping[0].dropped} (sent ${dropping[0].sent}), every other 0; received during the stall: ${during}; deadline misses of the run: ${misses}`);
}

async function page() {
  const { chromium } = require("playwright-core");
  const rsoi = await startRsoi([], 40);
  const browser = await chromium.launch({
    executablePath: args.chromium || "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
      "--disable-component-update", "--disable-sync"],
  });
  try {
    const p = await browser.newPage({ viewport: { width: 1400, height: 1300 } });
    const errors = [];
    p.on("pageerror", (e) => errors.push(String(e)));
    await p.goto(`http://127.0.0.1:${rsoi.port}/`);
    await p.waitForFunction(() => document.getElementById("name").textContent === "live_teleop", null, { timeout: 20000 });
    await p.waitForFunction(() => { const g = document.getElementById("graph-img"); return g.complete && g.naturalWidth > 0; }, null, { timeout: 20000 });
    log("the graph renders");
    const steps = async () => p.evaluate(() => Number(document.querySelector('#instances tr[data-instance="slave"] .steps')?.textContent || 0));
    await p.waitForFunction(() => document.querySelectorAll("#instances tbody tr").length === 9, null, { timeout: 20000 });
    // The page may open before the first tick (every instance still configuring, 0 steps).
    await p.waitForFunction(() => Number(document.querySelector('#instances tr[data-instance="slave"] .steps')?.textContent || 0) > 0,
      null, { timeout: 20000 });
    const s0 = await steps();
    await sleep(1500);
    const s1 = await steps();
    check(s1 > s0, `the slave's steps did not go up (${s0} -> ${s1})`);
    const rate = await p.evaluate(() => document.querySelector('#instances tr[data-instance="slave"] .rate').textContent);
    check(Number(rate) > 100, `the slave's live rate reads ${rate}`);
    log(`the table updates: slave steps ${s0} -> ${s1}, ${rate} Hz`);
    await p.waitForFunction(() => { const i = document.getElementById("image"); return i.complete && i.naturalWidth > 0; }, null, { timeout: 20000 });
    const frame = () => p.locator("#image").screenshot();
    const f0 = await frame();
    let changed = false;
    for (let i = 0; i < 40 && !changed; ++i) {
      await sleep(250);
      changed = !(await frame()).equals(f0);
    }
    check(changed, "the image did not change in 10 s");
    log("the image stream appears and changes");
    await p.waitForFunction(() => document.getElementById("plot-value").textContent.includes("="), null, { timeout: 20000 });
    log(`the plot draws ${await p.evaluate(() => document.getElementById("plot-value").textContent)}`);
    fs.mkdirSync(args.out, { recursive: true });
    await p.screenshot({ path: path.join(path.dirname(args.out), "live_view_page.png"), fullPage: true });
    await p.click('#modes button[data-mode="blind"]');
    await p.waitForFunction(() => document.getElementById("mode").textContent === "blind", null, { timeout: 20000 });
    await p.waitForFunction(() => document.getElementById("ack").textContent.startsWith("ack: filming → blind"), null, { timeout: 20000 });
    log(`the mode button switches the mode: ${await p.evaluate(() => document.getElementById("ack").textContent)}`);
    check(errors.length === 0, `page errors: ${errors}`);
  } finally {
    await browser.close();
  }
  rsoi.kill("SIGINT");
  const end = await rsoi.done;
  check(end.code === 130, `rsoi exited with ${end.code} after SIGINT:\n${rsoi.stderrText()}`);
}

// Not a test: the deployment's step times and deadline misses with N clients subscribed to every
// channel, and the frames/s one page stream receives (tests/bench/live_view_load.sh).
async function load() {
  const n = args.clients ?? 0;
  const seconds = args.seconds ?? 15;
  const rsoi = await startRsoi([], seconds + 30);
  const clients = [];
  for (let i = 0; i < n; ++i) clients.push(connect(rsoi.port));
  await Promise.all(clients.map((c) => c.ready));
  let messages = 0;
  for (const c of clients) {
    for (const ch of c.channels.values()) c.client.subscribe(ch.id);
    c.client.on("message", () => ++messages);
  }
  // One page stream of the left image, its frames counted by their part boundary.
  let frames = 0;
  const http = await import("node:http");
  const info = await (await fetch(`http://127.0.0.1:${rsoi.port}/api/info`)).json();
  const left = info.channels.find((c) => c.topic === "/camera/stereo/left");
  const req = http.get(`http://127.0.0.1:${rsoi.port}/stream/${left.id}.mjpeg`, (res) => {
    res.on("data", (d) => { frames += d.toString("latin1").split("--rsoiframe").length - 1; });
  });
  const t0 = Date.now();
  await sleep(seconds * 1000);
  const fps = frames / ((Date.now() - t0) / 1000);
  req.destroy();
  for (const c of clients) c.client.close();
  await sleep(200);
  rsoi.kill("SIGINT");
  await rsoi.done;
  const summary = JSON.parse(fs.readFileSync(path.join(args.out, "summary.json"), "utf8"));
  const fast = summary.instances.filter((i) => i.id !== "camera");
  const p99 = Math.max(...fast.map((i) => i.step_ns.p99)) / 1000;
  const misses = Math.max(...fast.map((i) => i.deadline_misses));
  const steps = Math.max(...fast.map((i) => i.steps));
  const drops = summary.serve.clients.reduce((k, c) => k + c.dropped, 0);
  log(JSON.stringify({ clients: n, seconds, steps, max_p99_step_us: p99, deadline_misses: misses,
    miss_fraction: misses / steps, camera_p99_ms: summary.instances.find((i) => i.id === "camera").step_ns.p99 / 1e6,
    messages_received: messages, client_drops: drops, page_stream_fps: Number(fps.toFixed(1)) }));
}

const scenarios = { foxglove, "slow-clients": slowClients, page, load };
if (!scenarios[args.scenario]) fail(`unknown scenario ${args.scenario} (${Object.keys(scenarios).join(", ")})`);
scenarios[args.scenario]().then(() => process.exit(0), (e) => fail(e.message));
