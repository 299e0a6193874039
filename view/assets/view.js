// MiNT view: the arena from above, replayed from a run's mint.jsonl and
// trace.tr, or live from server-sent events. Plain JS and SVG, no library.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const COLORS = ['#1e88e5', '#e53935', '#43a047', '#fb8c00', '#8e24aa', '#00897b', '#6d4c41', '#d81b60'];
const FAULT_KINDS = new Set(['fault', 'lost', 'halt', 'found', 'operator']);
const LINK_WINDOW_S = 1.0;  // a link is drawn for a packet received in the last second
const PACKET_HOLD_S = 0.05; // a packet stays visible this long after its reception
const token = new URLSearchParams(location.search).get('token');

function api(path) {
  const url = new URL(path, location.origin);
  if (token) url.searchParams.set('token', token);
  return url.toString();
}

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

const run = {
  header: null, robots: new Map(), requests: [], outcomes: new Map(), events: [], lag: null,
  tmax: 0, hops: [], rx: [], rxT: [], txByKey: new Map(), staticNodes: {}, logOffset: 0, traceOffset: 0,
};
const view = { t: 0, playing: false, selected: null, live: false, state: null, layers: null, lastFrame: 0, camera: null, cameraTimer: null };
const CAMERA_REFRESH_MS = 1000;  // the run keeps ROIs only while asked (LiveLink::kCameraInterestS)

// ---- records --------------------------------------------------------------

function robotOf(id) {
  let r = run.robots.get(id);
  if (!r) {
    r = { id, radius: 6.5, start: [0, 0, 0], t: [], x: [], y: [], th: [], plans: [], node: null, color: COLORS[run.robots.size % COLORS.length] };
    run.robots.set(id, r);
  }
  return r;
}

function insertPose(r, rec) {
  let i = r.t.length;
  while (i > 0 && r.t[i - 1] > rec.t) i--;
  r.t.splice(i, 0, rec.t); r.x.splice(i, 0, rec.x_in); r.y.splice(i, 0, rec.y_in); r.th.splice(i, 0, rec.theta_deg);
}

function ingest(rec) {
  if (typeof rec.t === 'number' && rec.t > run.tmax) run.tmax = rec.t;
  switch (rec.type) {
    case 'testbed':
      run.header = rec;
      for (const cfg of rec.robots || []) {
        const r = robotOf(cfg.id);
        r.radius = cfg.radius_in || r.radius; r.start = cfg.start || r.start;
      }
      buildArena();
      break;
    case 'attach': robotOf(rec.robot).node = rec.node; break;
    case 'pose': insertPose(robotOf(rec.robot), rec); break;
    case 'request': run.requests.push(rec); break;
    case 'plan': robotOf(rec.robot).plans.push({ t: rec.t, id: rec.id, pts: rec.waypoints_m.map(simToArena) }); break;
    case 'outcome': run.outcomes.set(rec.id, rec); break;
    case 'event': run.events.push(rec); break;
    case 'lag': run.lag = rec; break;
    default: break;
  }
}

function ingestText(text) {
  for (const line of text.split('\n')) {
    if (!line) continue;
    try { ingest(JSON.parse(line)); } catch (e) { status('bad record: ' + line.slice(0, 80)); }
  }
}

function ingestTrace(summary) {
  Object.assign(run.staticNodes, summary.nodes || {});
  for (const [t, node, uid] of summary.tx) run.txByKey.set(node + ':' + uid, t);
  for (const [t, from, to, uid] of summary.rx) {
    run.rx.push([t, from, to]);
    run.rxT.push(t);
    const ts = run.txByKey.get(from + ':' + uid);
    if (ts !== undefined && ts <= t) run.hops.push([ts, t, from, to]);
  }
}

// ---- arena ----------------------------------------------------------------

function H() { return run.header.arena.height_in; }

function buildArena() {
  const svg = document.getElementById('arena');
  svg.textContent = '';
  const w = run.header.arena.width_in, h = H();
  svg.setAttribute('viewBox', `-4 -4 ${w + 8} ${h + 8}`);
  el('rect', { x: 0, y: 0, width: w, height: h, fill: '#fafafa', stroke: '#333', 'stroke-width': 0.6 }, svg);
  const layers = {};
  for (const name of ['footprints', 'obstacles', 'links', 'requests', 'trails', 'packets', 'nodes', 'robots'])
    layers[name] = el('g', { id: 'layer-' + name }, svg);
  for (const cam of run.header.cameras || []) {
    if (!cam.footprint_in) continue;
    const fp = el('polygon', { class: 'footprint', points: cam.footprint_in.map(([x, y]) => `${x},${h - y}`).join(' '), 'data-camera': cam.id }, layers.footprints);
    fp.addEventListener('click', () => openCamera(cam.id));
  }
  for (const poly of run.header.obstacles || [])
    el('polygon', { class: 'obstacle', points: poly.map(([x, y]) => `${x},${h - y}`).join(' ') }, layers.obstacles);
  view.layers = layers;
  for (const r of run.robots.values()) r.g = null;
}

function robotGroup(r) {
  if (r.g) return r.g;
  const g = el('g', { class: 'robot', 'data-robot': r.id }, view.layers.robots);
  r.body = el('g', {}, g);  // turns with the heading; the label does not
  el('circle', { r: r.radius, fill: r.color, stroke: r.color }, r.body);
  el('line', { x1: 0, y1: 0, x2: r.radius * 1.4, y2: 0, stroke: '#000', 'stroke-width': 0.8, class: 'heading' }, r.body);
  const label = el('text', { x: -r.radius, y: -r.radius - 1.5 }, g);
  label.textContent = r.id + (r.node !== null ? ' (node ' + r.node + ')' : '');
  g.addEventListener('click', () => { select(r.id); const cam = cameraSeeing(r); if (cam) openCamera(cam); });
  r.trail = el('polyline', { class: 'trail', stroke: r.color }, view.layers.trails);
  r.request = el('g', { class: 'request', stroke: r.color }, view.layers.requests);
  r.g = g;
  return g;
}

// Index of the last sample at or before t, or -1.
function lastAtOrBefore(arr, t) {
  let lo = 0, hi = arr.length - 1, ans = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (arr[mid] <= t) { ans = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return ans;
}

function poseAt(r, t) {
  const i = lastAtOrBefore(r.t, t);
  if (i < 0) return { x: r.start[0], y: r.start[1], th: r.start[2], i };
  if (i + 1 < r.t.length && r.t[i + 1] > r.t[i]) {
    const f = (t - r.t[i]) / (r.t[i + 1] - r.t[i]);
    if (f > 0 && f < 1 && r.t[i + 1] - r.t[i] < 1.0) {
      let dth = r.th[i + 1] - r.th[i];
      dth -= 360 * Math.round(dth / 360);
      return { x: r.x[i] + f * (r.x[i + 1] - r.x[i]), y: r.y[i] + f * (r.y[i + 1] - r.y[i]), th: r.th[i] + f * dth, i };
    }
  }
  return { x: r.x[i], y: r.y[i], th: r.th[i], i };
}

function stateAt(r, t) {
  let state = '';
  for (const e of run.events) {
    if (e.t > t) break;
    if (e.robot !== r.id) continue;
    if (e.kind === 'halt') state = 'halted';
    else if (e.kind === 'pause') state = 'paused';
    else if (['resume', 'step', 'plan', 'replan', 'found'].includes(e.kind)) state = '';
  }
  return state;
}

function activeRequest(r, t) {
  let active = null;
  for (const q of run.requests) {
    if (q.t > t) break;
    if (q.robot !== r.id) continue;
    const o = run.outcomes.get(q.id);
    active = o && o.t <= t ? null : q;
  }
  return active;
}

function simToArena([x, y]) {
  const sc = run.header.scale;
  return [(x - sc.origin_sim_m[0]) / sc.sim_m_per_arena_in, (y - sc.origin_sim_m[1]) / sc.sim_m_per_arena_in];
}

// The controller's latest plan for request q at time t (plans come in time order).
function planAt(r, q, t) {
  let plan = null;
  for (const p of r.plans) {
    if (p.t > t) break;
    if (p.t >= q.t && (p.id === undefined || p.id === q.id)) plan = p;
  }
  return plan;
}

// What is left of a planned path from where the robot is: from the robot
// to the end of the segment nearest to it, then the rest of the waypoints.
function remainingPath(pts, x, y) {
  let best = 0, bestD = Infinity;
  for (let i = 0; i + 1 < pts.length; i++) {
    const [ax, ay] = pts[i], [bx, by] = pts[i + 1];
    const L = (bx - ax) ** 2 + (by - ay) ** 2;
    const f = L > 0 ? Math.max(0, Math.min(1, ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / L)) : 0;
    const d = Math.hypot(ax + f * (bx - ax) - x, ay + f * (by - ay) - y);
    if (d < bestD - 1e-9) { bestD = d; best = i; }
  }
  return [[x, y], ...pts.slice(best + 1)];
}

function nodePosition(node, t) {
  for (const r of run.robots.values()) if (r.node === node) { const p = poseAt(r, t); return [p.x, p.y]; }
  const s = run.staticNodes[node];
  if (!s || !run.header) return null;
  const sc = run.header.scale;
  return [(s[0] - sc.origin_sim_m[0]) / sc.sim_m_per_arena_in, (s[1] - sc.origin_sim_m[1]) / sc.sim_m_per_arena_in];
}

function render(t) {
  if (!run.header) return;
  const h = H();
  for (const r of run.robots.values()) {
    const g = robotGroup(r);
    const p = poseAt(r, t);
    g.setAttribute('transform', `translate(${p.x.toFixed(3)},${(h - p.y).toFixed(3)})`);
    r.body.setAttribute('transform', `rotate(${(-p.th).toFixed(2)})`);
    g.setAttribute('data-x', p.x.toFixed(3)); g.setAttribute('data-y', p.y.toFixed(3));
    const state = stateAt(r, t);
    g.classList.toggle('halted', state === 'halted' || (view.live && view.state && view.state.stopped));
    g.setAttribute('data-state', state);
    g.classList.toggle('selected', view.selected === r.id);
    const n = p.i + 1, step = Math.max(1, Math.floor(n / 4000));
    const pts = [];
    for (let k = 0; k < n; k += step) pts.push(r.x[k].toFixed(2) + ',' + (h - r.y[k]).toFixed(2));
    if (n > 0) pts.push(p.x.toFixed(2) + ',' + (h - p.y).toFixed(2));
    r.trail.setAttribute('points', pts.join(' '));
    r.request.textContent = '';
    const q = activeRequest(r, t);
    if (q) {
      const [tx, ty] = q.target_in;
      const plan = planAt(r, q, t);
      if (plan && plan.pts.length >= 2) {
        const rest = remainingPath(plan.pts, p.x, p.y);
        el('polyline', { class: 'plan', 'data-robot': r.id, 'data-request': q.id, 'data-waypoints': plan.pts.length,
                         points: rest.map(([x, y]) => x.toFixed(2) + ',' + (h - y).toFixed(2)).join(' ') }, r.request);
        for (const [x, y] of plan.pts.slice(1, -1)) el('circle', { class: 'waypoint', cx: x, cy: h - y, r: 0.8 }, r.request);
      } else {
        el('line', { x1: p.x, y1: h - p.y, x2: tx, y2: h - ty }, r.request);
      }
      el('path', { d: `M${tx - 2},${h - ty - 2}L${tx + 2},${h - ty + 2}M${tx - 2},${h - ty + 2}L${tx + 2},${h - ty - 2}`, 'stroke-dasharray': 'none' }, r.request);
    }
  }
  renderNetwork(t);
  document.getElementById('clock').textContent = `t = ${t.toFixed(2)} s / ${run.tmax.toFixed(2)} s`;
  const slider = document.getElementById('slider');
  slider.max = run.tmax.toFixed(2);
  if (document.activeElement !== slider) slider.value = t.toFixed(2);
  document.getElementById('arena').setAttribute('data-t', t.toFixed(3));
}

function renderNetwork(t) {
  const h = H();
  const links = view.layers.links, packets = view.layers.packets, nodes = view.layers.nodes;
  links.textContent = ''; packets.textContent = ''; nodes.textContent = '';
  for (const [id] of Object.entries(run.staticNodes)) {
    const node = Number(id);
    if ([...run.robots.values()].some((r) => r.node === node)) continue;
    const p = nodePosition(node, t);
    if (!p) continue;
    el('rect', { class: 'static-node', x: p[0] - 2, y: h - p[1] - 2, width: 4, height: 4 }, nodes);
    el('text', { class: 'node-label', x: p[0] + 3, y: h - p[1] }, nodes).textContent = 'node ' + node;
  }
  const seen = new Set();
  for (let i = lastAtOrBefore(run.rxT, t); i >= 0 && run.rx[i][0] > t - LINK_WINDOW_S; i--) {
    const [, a, b] = run.rx[i];
    const key = Math.min(a, b) + '-' + Math.max(a, b);
    if (seen.has(key)) continue;
    seen.add(key);
    const pa = nodePosition(a, t), pb = nodePosition(b, t);
    if (pa && pb) el('line', { class: 'link', x1: pa[0], y1: h - pa[1], x2: pb[0], y2: h - pb[1], 'data-link': key }, links);
  }
  for (const [ts, tr, a, b] of run.hops) {
    if (ts > t || tr + PACKET_HOLD_S < t) continue;
    const pa = nodePosition(a, t), pb = nodePosition(b, t);
    if (!pa || !pb) continue;
    const f = tr > ts ? Math.min(1, (t - ts) / (tr - ts)) : 1;
    el('circle', { class: 'packet', r: 1.2, cx: pa[0] + f * (pb[0] - pa[0]), cy: h - (pa[1] + f * (pb[1] - pa[1])) }, packets);
  }
}

// ---- side panel -----------------------------------------------------------

function select(id) {
  view.selected = id;
  panel();
  render(view.t);
}

function panel() {
  const id = view.selected;
  if (id) {
    document.getElementById('sel-name').textContent = id;
    const body = document.querySelector('#moves tbody');
    body.textContent = '';
    for (const q of run.requests.filter((x) => x.robot === id)) {
      const o = run.outcomes.get(q.id);
      const tr = document.createElement('tr');
      const outcome = o ? (o.arrived ? 'arrived' : o.reason) + ` @${o.t.toFixed(1)} s` : 'in progress';
      for (const text of [q.id, q.t.toFixed(2), q.target_in.map((v) => v.toFixed(1)).join(', '), outcome]) {
        const td = document.createElement('td'); td.textContent = text; tr.appendChild(td);
      }
      body.appendChild(tr);
    }
    const evs = run.events.filter((e) => e.robot === id).slice(-12);
    document.getElementById('sel-events').textContent = evs.map((e) => `${e.t.toFixed(2)} ${e.kind}: ${e.detail}`).join('\n');
  }
  const faults = document.getElementById('faults');
  faults.textContent = '';
  const items = run.events.filter((e) => FAULT_KINDS.has(e.kind)).map((e) => [e.t, `${e.robot} ${e.kind}: ${e.detail}`]);
  for (const o of run.outcomes.values()) if (!o.arrived) items.push([o.t, `${o.robot} move ${o.id} failed: ${o.reason}`]);
  items.sort((a, b) => a[0] - b[0]);
  for (const [t, text] of items.slice(-50)) {
    const li = document.createElement('li'); li.textContent = `${t.toFixed(2)} s ${text}`; faults.appendChild(li);
  }
  lagChart();
}

function lagChart() {
  const svg = document.getElementById('lag');
  svg.textContent = '';
  const lag = run.lag;
  if (!lag || !lag.histogram_ms) return;
  const bins = lag.histogram_ms, max = Math.max(1, ...bins.map((b) => b.count)), w = 300 / bins.length;
  bins.forEach((b, i) => {
    const bh = 70 * b.count / max;
    el('rect', { x: i * w + 1, y: 72 - bh, width: w - 2, height: bh, fill: b.le !== undefined && b.le <= lag.slop_ms ? '#43a047' : '#e53935' }, svg);
    el('text', { x: i * w + 1, y: 86, 'font-size': 8 }, svg).textContent = b.le !== undefined ? '≤' + b.le : '>' + b.gt;
  });
  document.getElementById('lag-text').textContent =
    `${lag.n} poses: p50 ${lag.p50_ms} ms, p95 ${lag.p95_ms} ms, max ${lag.max_ms} ms; ${lag.over_slop} over ns-2's ${lag.slop_ms} ms slop`;
}

// ---- camera panel -----------------------------------------------------------

function insidePolygon(poly, x, y) {
  let inside = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i], [xj, yj] = poly[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

// The camera whose footprint centre is nearest the robot, among those that see it.
function cameraSeeing(r) {
  const p = poseAt(r, view.t);
  let best = null, bestD = Infinity;
  for (const cam of (run.header && run.header.cameras) || []) {
    if (!cam.footprint_in || !insidePolygon(cam.footprint_in, p.x, p.y)) continue;
    const cx = cam.footprint_in.reduce((s, q) => s + q[0], 0) / cam.footprint_in.length;
    const cy = cam.footprint_in.reduce((s, q) => s + q[1], 0) / cam.footprint_in.length;
    const d = Math.hypot(cx - p.x, cy - p.y);
    if (d < bestD) { bestD = d; best = cam.id; }
  }
  return best;
}

function openCamera(id) {
  view.camera = id;
  document.getElementById('camera-box').hidden = false;
  document.getElementById('cam-name').textContent = id;
  for (const fp of document.querySelectorAll('.footprint')) fp.classList.toggle('selected', fp.dataset.camera === id);
  clearTimeout(view.cameraTimer);
  refreshCamera();
}

function closeCamera() {
  view.camera = null;
  clearTimeout(view.cameraTimer);
  document.getElementById('camera-box').hidden = true;
  for (const fp of document.querySelectorAll('.footprint')) fp.classList.remove('selected');
}

// Asks the run for the camera's latest ROIs, again each second while the
// panel is open and the run is live (a closed panel asks nothing).
async function refreshCamera() {
  const id = view.camera;
  if (!id) return;
  const img = document.getElementById('cam-img'), text = document.getElementById('cam-text');
  try {
    const res = await fetch(api('/api/camera?id=' + encodeURIComponent(id)));
    if (view.camera !== id) return;
    if (res.ok) {
      const old = img.src;
      img.src = URL.createObjectURL(await res.blob());
      if (old.startsWith('blob:')) URL.revokeObjectURL(old);
      img.hidden = false;
      text.textContent = "the tracker's latest ROIs in " + id + ', matched SIFT features ringed';
      img.dataset.updates = String(Number(img.dataset.updates || 0) + 1);
    } else {
      img.hidden = true;
      text.textContent = (await res.text()).trim();
    }
  } catch (e) {
    text.textContent = 'camera: ' + e;
  }
  if (view.camera === id && view.live && !(view.state && view.state.ended))
    view.cameraTimer = setTimeout(refreshCamera, CAMERA_REFRESH_MS);
}

function status(text) { document.getElementById('status').textContent = text; }

// ---- time -----------------------------------------------------------------

function setTime(t) {
  view.t = Math.max(0, Math.min(t, run.tmax));
  render(view.t);
}

function tick(now) {
  if (view.playing) {
    const dt = view.lastFrame ? (now - view.lastFrame) / 1000 : 0;
    setTime(view.t + dt * Number(document.getElementById('speed').value));
    if (view.t >= run.tmax && !view.live) { view.playing = false; document.getElementById('play').textContent = '▶'; }
  }
  view.lastFrame = now;
  requestAnimationFrame(tick);
}

// ---- live -----------------------------------------------------------------

function showState(s) {
  view.state = s;
  document.getElementById('latch').hidden = !s.stopped;
  for (const b of document.querySelectorAll('#pace-box button')) b.classList.toggle('active', b.dataset.pace === s.pace);
  document.getElementById('pace-box').hidden = !s.can_pace;
  document.getElementById('mode').textContent = s.ended ? 'live: ended' : 'live';
  document.body.setAttribute('data-stopped', s.stopped ? '1' : '0');
}

async function control(path) {
  const res = await fetch(api(path), { method: 'POST', headers: { 'X-Mint-Control': '1' } });
  const body = await res.json().catch(() => ({ ok: false, error: 'HTTP ' + res.status }));
  if (body.state) showState(body.state);
  status(body.ok ? path + ': done' : path + ': ' + body.error);
}

async function pollTrace() {
  try {
    const res = await fetch(api('/api/trace?from=' + run.traceOffset));
    const summary = await res.json();
    run.traceOffset = summary.next;
    ingestTrace(summary);
  } catch (e) { /* the run may be gone */ }
}

function startLive() {
  const fraction = new URLSearchParams(location.search).get('fraction');
  const source = new EventSource(api('/api/stream?from=' + run.logOffset + (fraction ? '&fraction=' + fraction : '')));
  source.addEventListener('log', (e) => {
    window.mintUpdates = (window.mintUpdates || 0) + 1;  // read by ./mint bench view
    ingestText(e.data);
    if (document.getElementById('follow').checked) setTime(run.tmax);
    panel();
  });
  source.addEventListener('state', (e) => showState(JSON.parse(e.data)));
  source.onerror = () => status('stream interrupted (the run may have ended); retrying');
  setInterval(pollTrace, 1000);
}

async function main() {
  document.getElementById('play').onclick = () => {
    view.playing = !view.playing;
    if (view.playing && view.t >= run.tmax) setTime(0);
    document.getElementById('play').textContent = view.playing ? '⏸' : '▶';
  };
  document.getElementById('slider').oninput = (e) => { document.getElementById('follow').checked = false; setTime(Number(e.target.value)); };
  document.getElementById('stop').onclick = () => control('/api/stop');
  document.getElementById('cam-close').onclick = closeCamera;
  document.getElementById('resume').onclick = () => control('/api/resume');
  for (const b of document.querySelectorAll('#pace-box button')) b.onclick = () => control('/api/pace?mode=' + b.dataset.pace);
  const info = await (await fetch(api('/api/info'))).json();
  document.getElementById('run').textContent = info.run;
  view.live = info.live;
  document.getElementById('mode').textContent = info.live ? 'live' : 'replay';
  document.getElementById('controls').hidden = !info.controls;
  if (info.live) showState(info);
  for (;;) {  // the log so far, in chunks
    const res = await fetch(api('/api/log?from=' + run.logOffset));
    const text = await res.text();
    const next = Number(res.headers.get('X-Next-Offset'));
    ingestText(text);
    if (next === run.logOffset || !text) break;
    run.logOffset = next;
  }
  await pollTrace();
  const start = Number(new URLSearchParams(location.search).get('t'));
  setTime(info.live ? run.tmax : (Number.isFinite(start) && start > 0 ? start : 0));
  panel();
  if (info.live) startLive();
  document.body.setAttribute('data-ready', '1');
  requestAnimationFrame(tick);
}

main().catch((e) => status('error: ' + e));
