// The station panel's page: the live state arrives on the WebSocket (/ws), actions are POSTs with
// this browser's CSRF token. Every text from the server is set with textContent (never HTML).
'use strict';

const $ = (id) => document.getElementById(id);
let session = null;   // /api/session: client tag, csrf, station
let state = null;     // the newest pushed state
let lastFinished = '';  // the finished runs shown, to reload the history when one more is
// Several sockets (a batch, docs/batch.md): socket A's elements are the page's own (their ids as on
// a station of one socket), socket B's are copies with ids and data-testids ending in "-B".
let socketNames = ['A'];
const suffix = (k) => (k === 0 ? '' : '-' + socketNames[k]);
// Engine event -> this page, ms, for the benchmark (bench/panel_browser_bench.py).
window.hiltDelays = [];
window.hiltStates = 0;

function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = String(text);
  if (cls) e.className = cls;
  return e;
}

async function api(method, path, body) {
  const opts = { method, headers: {}, credentials: 'same-origin' };
  if (method === 'POST') {
    opts.headers['Content-Type'] = 'application/json';
    opts.headers['X-Hilt-CSRF'] = session ? session.csrf : '';
    opts.body = JSON.stringify(body || {});
  }
  const r = await fetch(path, opts);
  const text = await r.text();
  let data;
  try { data = JSON.parse(text); } catch (e) { data = { error: text }; }
  return { ok: r.ok, status: r.status, data };
}

function duration(s) {
  if (s === null || s === undefined || !isFinite(s)) return '-';
  s = Math.max(0, Math.round(s));
  const h = Math.floor(s / 3600), m = Math.floor(s / 60) % 60, sec = s % 60;
  const two = (n) => String(n).padStart(2, '0');
  return h > 0 ? `${h}:${two(m)}:${two(sec)}` : `${m}:${two(sec)}`;
}

function num(v, digits) {
  if (v === null || v === undefined) return '-';
  return Number(v).toPrecision(digits || 4);
}

function limitText(m) {
  if (m.expected !== null && m.expected !== undefined) return '= ' + (m.expected ? 'true' : 'false');
  if (m.low !== null && m.high !== null && m.low === -m.high) return '|x| <= ' + num(m.high, 3);
  if (m.low !== null && m.high !== null) return num(m.low, 3) + ' .. ' + num(m.high, 3);
  if (m.high !== null) return '<= ' + num(m.high, 3);
  if (m.low !== null) return '>= ' + num(m.low, 3);
  return '';
}

function valueText(m) {
  if (m.value === null) return 'not measured';
  if (m.expected !== null && m.expected !== undefined) return m.value ? 'true' : 'false';
  return num(m.value) + (m.unit ? ' ' + m.unit : '');
}

function iControl() {
  return state && session && state.control.held && state.control.holder === session.client;
}

// ---- rendering ----
function renderControl() {
  const c = state.control;
  const mine = iControl();
  $('control').textContent = mine ? 'This browser controls the station'
    : c.held ? 'Viewer: controlled from ' + c.holder_address : 'Nobody controls the station';
  $('take-control').hidden = mine || c.held;
  $('take-over').hidden = mine || !c.held;
  $('release-control').hidden = !mine;
  $('viewer-note').hidden = mine;
}

function renderVerdict(run, sfx, emptySocket) {
  const v = $('verdict' + sfx);
  const text = $('verdict-text' + sfx);
  const detail = $('verdict-detail' + sfx);
  const failing = $('failing' + sfx);
  const link = $('report-link' + sfx);
  const marginal = $('verdict-marginal' + sfx);
  failing.hidden = true;
  link.hidden = true;
  marginal.hidden = true;
  marginal.textContent = '';
  if (!run) {
    v.className = 'verdict none';
    text.textContent = emptySocket ? 'EMPTY' : 'NO RUN YET';
    detail.textContent = '';
    return;
  }
  const who = `run ${run.id === null ? '' : run.id} · unit ${run.unit} · ${run.procedure} · operator ${run.operator}`;
  if (run.phase !== 'finished' && run.phase !== 'failed') {
    v.className = 'verdict running';
    text.textContent = run.phase === 'starting' ? 'STARTING' : 'RUNNING';
    detail.textContent = who;
    return;
  }
  const names = { passed: ['PASS', 'pass'], failed: ['FAIL', 'fail'], aborted: ['ABORTED', 'aborted'],
                  error: ['ERROR', 'error'], interrupted: ['INTERRUPTED', 'interrupted'],
                  running: ['RUNNING', 'running'] };
  const [word, cls] = names[run.status] || [run.status.toUpperCase(), 'error'];
  const marginals = run.status === 'passed' ? (run.marginal || []) : [];
  v.className = 'verdict ' + (marginals.length > 0 ? 'marginal' : cls);
  text.textContent = word;
  if (marginals.length > 0) {
    marginal.textContent = 'marginal: ' + marginals.map(m => m.name).join(', ');
    marginal.hidden = false;
  }
  detail.textContent = who + (run.reason ? ' — ' + run.reason : '');
  const body = failing.querySelector('tbody');
  body.replaceChildren();
  for (const m of run.failing || []) {
    const tr = el('tr');
    tr.append(el('td', m.step), el('td', m.name), el('td', valueText(m)), el('td', limitText(m)));
    body.append(tr);
  }
  failing.hidden = (run.failing || []).length === 0;
  if (run.report) {
    link.href = run.report;
    link.hidden = false;
  }
}

function renderSteps(run, sfx) {
  const list = $('steps' + sfx);
  list.replaceChildren();
  if (!run) return;
  for (const s of run.steps || []) {
    const li = el('li', `${s.name}: ${s.status}` + (s.message ? ` (${s.message})` : ''), s.status);
    list.append(li);
  }
}

function renderSocketProgress(run, sfx) {
  const c = run && run.phase === 'running' ? run.current : null;
  $('bar-fill' + sfx).style.width = c && c.expected_s > 0
    ? Math.min(100, 100 * c.done_s / c.expected_s) + '%' : '0';
  $('progress-text' + sfx).textContent = !c ? '' :
    `step ${c.index + 1}/${c.count} ${c.name}: rig time ${duration(c.done_s)} / ${duration(c.expected_s)}` +
    ` · frames ${c.frames} · CRC errors ${c.crc_errors} · loss ${num(c.frame_loss_pct, 3)} %`;
}

// The one table's axes (as the first socket's run that has polled it last saw them) and the first
// run's log.
function renderProgress(run, runs) {
  const polled = runs.find((r) => r && r.phase === 'running' && r.table);
  const body = $('axes').querySelector('tbody');
  body.replaceChildren();
  const table = polled ? polled.table : null;
  for (const a of table ? table.axes : []) {
    const tr = el('tr');
    tr.append(el('td', a.axis), el('td', num(a.position_deg, 6)), el('td', num(a.rate_dps, 4)));
    body.append(tr);
  }
  const log = $('log');
  log.replaceChildren();
  for (const line of (run && run.log) || []) log.append(el('li', line));
}

function renderPlot(run) {
  const canvas = $('plot');
  const g = canvas.getContext('2d');
  g.clearRect(0, 0, canvas.width, canvas.height);
  const p = run && run.plot;
  if (!p || p.t_s.length < 2) return;
  const pts = [];
  let sum = 0;
  for (let i = 0; i < p.t_s.length; i++) {
    if (p.heading_deg[i] === null) continue;
    pts.push([p.t_s[i], p.heading_deg[i]]);
    sum += p.heading_deg[i];
  }
  if (pts.length < 2) return;
  const mean = sum / pts.length;
  const ys = pts.map(([, h]) => (h - mean) * 3600);
  const t0 = pts[0][0], t1 = pts[pts.length - 1][0];
  let lo = Math.min(...ys), hi = Math.max(...ys);
  if (hi - lo < 1) { lo -= 0.5; hi += 0.5; }
  const W = canvas.width, H = canvas.height, m = 30;
  const x = (t) => m + (W - 2 * m) * (t - t0) / Math.max(1e-9, t1 - t0);
  const y = (v) => H - m + (2 * m - H) * (v - lo) / (hi - lo);
  g.strokeStyle = '#90a4ae';
  g.strokeRect(m, m / 2, W - 2 * m, H - 1.5 * m);
  g.fillStyle = '#546e7a';
  g.font = '12px sans-serif';
  g.fillText(`${hi.toFixed(1)}″`, 2, m / 2 + 10);
  g.fillText(`${lo.toFixed(1)}″`, 2, H - m);
  g.fillText(`${duration(t0)} … ${duration(t1)} rig time`, m, H - 6);
  g.strokeStyle = '#1565c0';
  g.lineWidth = 2;
  g.beginPath();
  pts.forEach(([t], i) => (i ? g.lineTo(x(t), y(ys[i])) : g.moveTo(x(t), y(ys[i]))));
  g.stroke();
}

function renderPrompt(runs) {
  const d = $('prompt-dialog');
  // A batch asks each prompt once, on one of its runs.
  const asking = runs.find((r) => r && r.phase === 'running' && r.prompt);
  const p = asking ? asking.prompt : null;
  if (p && iControl()) {
    $('prompt-message').textContent = p.message;
    d.dataset.id = p.id;
    if (!d.open) d.showModal();
  } else if (d.open) {
    d.close();
  }
}

// Fleet replication (docs/fleet.md): the outbox as `hilt sync --status` shows it.
function renderFleet() {
  const f = state.fleet;
  const el = $('fleet');
  el.hidden = !f || (!f.configured && f.last_attempt_utc === null);
  if (el.hidden) return;
  let text = `Fleet: ${f.pending} pending`;
  text += f.last_success_utc ? ` · last sync ${f.last_success_utc}` : ' · never synced';
  if (f.last_error && !f.ok) text += ` · last error: ${f.last_error}`;
  el.textContent = text;
  el.title = f.server ? `central server ${f.server}` : 'no central server configured';
  el.className = f.ok || f.last_attempt_utc === null ? 'fleet' : 'fleet fleet-error';
}

function render() {
  const run = state.run;
  const sockets = state.sockets || [{ socket: socketNames[0], run }];
  const runs = sockets.map((s) => s.run);
  renderControl();
  renderFleet();
  sockets.forEach((s, k) => {
    if (k >= socketNames.length) return;
    const sfx = suffix(k);
    renderVerdict(s.run, sfx, run !== null && !s.run);
    renderSteps(s.run, sfx);
    renderSocketProgress(s.run, sfx);
    if (socketNames.length > 1)
      $('socket-title' + sfx).textContent = `Socket ${s.socket}` + (s.run ? ` · ${s.run.unit}` : ' · empty');
  });
  renderProgress(run, runs);
  renderPlot(run);
  renderPrompt(runs);
  $('run-title').textContent = run ? `${run.id === null ? '' : run.id} · ${run.unit} · ${run.procedure}` : '—';
  const running = state.running;
  $('abort').disabled = !running || !iControl() || (run && run.abort !== null && run.abort !== undefined);
  $('start').disabled = running || !iControl();
  // The operator field stays open: it names whoever answers a prompt or aborts (a supervisor who
  // took over types their name).
  for (const k of socketNames.keys()) $('serial' + suffix(k)).disabled = running || !iControl();
  $('procedure').disabled = running || !iControl();
  const finished = runs.filter((r) => r && r.phase === 'finished').map((r) => r.id).join(',');
  if (finished && finished !== lastFinished) {
    lastFinished = finished;
    loadHistory();
  }
}

// ---- the live connection ----
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onopen = () => { $('link').textContent = 'live'; $('link').className = 'link-up'; };
  ws.onmessage = (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.type !== 'state') return;
    const first = state === null;
    state = msg;
    render();
    window.hiltStates++;
    if (msg.event_ms > 0) window.hiltDelays.push(Date.now() - msg.event_ms);
    if (window.hiltDelays.length > 10000) window.hiltDelays.shift();
    if (first && !state.control.held) takeControl(false);
  };
  ws.onclose = () => {
    $('link').textContent = 'offline: reconnecting';
    $('link').className = 'link-down';
    setTimeout(connect, 1000);
  };
}

async function takeControl(force) {
  const r = await api('POST', '/api/control', { action: force ? 'takeover' : 'take' });
  if (!r.ok && force) $('start-error').textContent = r.data.error;
}

// ---- actions ----
function clearErrors() {
  const ids = ['operator', 'procedure', 'start', ...socketNames.map((_, k) => 'serial' + suffix(k))];
  for (const id of ids) $(id + '-error').textContent = '';
}

async function start(ev) {
  ev.preventDefault();
  clearErrors();
  const form = { operator: $('operator').value, procedure: $('procedure').value };
  // One field per socket, in socket order; an empty one leaves its socket empty.
  if (socketNames.length > 1) form.serials = socketNames.map((_, k) => $('serial' + suffix(k)).value);
  else form.serial = $('serial').value;
  if (!form.operator.trim()) {  // the scanner pressed Enter before the name was typed
    $('operator-error').textContent = 'enter your name';
    $('operator').focus();
    return;
  }
  const r = await api('POST', '/api/runs', form);
  if (!r.ok) {
    const field = r.data.field && $(r.data.field + '-error') ? r.data.field : 'start';
    $(field + '-error').textContent = r.data.error;
    if (field !== 'start') $(field).focus();
    return;
  }
  localStorage.setItem('hilt-operator', form.operator.trim());
  for (const k of socketNames.keys()) $('serial' + suffix(k)).value = '';
  if (socketNames.length > 1) $('serial').focus();
}

async function abortRun() {
  $('abort-dialog').close();
  const r = await api('POST', '/api/abort', { operator: $('operator').value });
  if (!r.ok) $('start-error').textContent = r.data.error;
}

async function answerPrompt(answer) {
  const d = $('prompt-dialog');
  d.close();
  await api('POST', '/api/prompt', { id: Number(d.dataset.id), answer, operator: $('operator').value });
}

// ---- history ----
function historyQuery() {
  const q = new URLSearchParams();
  if ($('h-unit').value.trim()) q.set('unit', $('h-unit').value.trim());
  if ($('h-status').value) q.set('status', $('h-status').value);
  if ($('h-since').value) q.set('since', $('h-since').value);
  if ($('h-before').value) q.set('before', $('h-before').value);
  return q.toString();
}

async function loadHistory(ev) {
  if (ev) ev.preventDefault();
  const q = historyQuery();
  $('export-csv').href = '/api/history.csv' + (q ? '?' + q : '');
  const r = await api('GET', '/api/history' + (q ? '?' + q : ''));
  $('history-error').textContent = r.ok ? '' : r.data.error;
  if (!r.ok) return;
  const body = $('history').querySelector('tbody');
  body.replaceChildren();
  // The runs of one batch together, under a line naming the batch (as `hilt history` does, by
  // its UUID's first 13 characters) and its sockets.
  const groups = [];
  const batches = new Map();
  for (const run of r.data.runs) {
    if (!run.batch_uuid) { groups.push({ batch: null, runs: [run] }); continue; }
    if (!batches.has(run.batch_uuid)) {
      batches.set(run.batch_uuid, { batch: run.batch_uuid, runs: [] });
      groups.push(batches.get(run.batch_uuid));
    }
    batches.get(run.batch_uuid).runs.push(run);
  }
  for (const g of groups) {
    if (g.batch) {
      g.runs.sort((a, b) => a.socket.localeCompare(b.socket));
      const tr = el('tr', null, 'batch-row');
      tr.dataset.batch = g.batch;
      tr.dataset.testid = 'history-batch';
      const td = el('td', `batch ${g.batch.slice(0, 13)} · sockets ${g.runs.map((x) => x.socket).join(', ')}` +
                          ` · ${g.runs.length} run${g.runs.length === 1 ? '' : 's'}`);
      td.colSpan = 9;
      tr.append(td);
      body.append(tr);
    }
    for (const run of g.runs) body.append(historyRow(run, g.batch !== null));
  }
}

function historyRow(run, inBatch) {
  const tr = el('tr', null, inBatch ? 'batch-member' : '');
  tr.dataset.run = run.id;
  if (inBatch) tr.dataset.batch = run.batch_uuid;
  const report = el('td');
  const a = el('a', 'report');
  a.href = run.report;
  a.target = '_blank';
  a.rel = 'noopener';
  report.append(a);
  tr.append(el('td', run.id), el('td', run.socket), el('td', run.start_utc), el('td', run.unit),
            el('td', run.operator), el('td', `${run.procedure} ${run.procedure_version}`),
            el('td', run.status, 'status-' + run.status), el('td', `${run.pass} / ${run.fail}`), report);
  tr.addEventListener('click', (e) => { if (e.target.tagName !== 'A') showRun(run.id); });
  return tr;
}

async function showRun(id) {
  const r = await api('GET', '/api/runs/' + id);
  const box = $('run-detail');
  box.replaceChildren();
  box.hidden = false;
  if (!r.ok) { box.append(el('p', r.data.error)); return; }
  const run = r.data;
  box.append(el('h3', `Run ${run.id}: ${run.status}` + (run.reason ? ` — ${run.reason}` : '')));
  const t = el('table');
  const head = el('tr');
  for (const h of ['step', 'measurement', 'value', 'limit', 'verdict']) head.append(el('th', h));
  t.append(head);
  for (const s of run.steps) {
    for (const m of s.measurements) {
      const tr = el('tr');
      tr.append(el('td', s.name), el('td', m.name), el('td', valueText(m)), el('td', limitText(m)),
                el('td', m.verdict, 'status-' + (m.verdict === 'pass' ? 'passed' : m.verdict === 'fail' ? 'failed' : '')));
      t.append(tr);
    }
  }
  box.append(t);
  for (const e of run.events || []) box.append(el('p', `${e.recorded_utc} ${e.kind}: ${e.actor} (${e.client}) ${e.detail}`, 'note'));
}

// ---- start ----
// A copy of socket A's elements for another socket: ids, data-testids and label targets + sfx.
function copyFor(node, sfx) {
  const c = node.cloneNode(true);
  for (const e of [c, ...c.querySelectorAll('*')]) {
    if (e.id) e.id += sfx;
    if (e.dataset.testid) e.dataset.testid += sfx;
    if (e.htmlFor) e.htmlFor += sfx;
  }
  return c;
}

// One serial field, verdict tile and step list per socket; a scanner's Enter moves to the next
// field (Enter in the last field, or in an empty one, starts).
function setUpSockets(names) {
  socketNames = names;
  if (names.length < 2) return;
  for (const id of ['verdicts', 'socket-lives']) $(id).style.setProperty('--sockets', names.length);
  $('verdicts').classList.add('multi');
  $('serial-label').textContent = `Socket ${names[0]}: unit serial number`;
  $('verdict-socket').textContent = names[0];
  $('verdict-socket').hidden = false;
  $('socket-title').hidden = false;
  for (let k = 1; k < names.length; k++) {
    const sfx = suffix(k);
    const label = el('label', `Socket ${names[k]}: unit serial number`);
    label.htmlFor = 'serial' + sfx;
    const input = el('input');
    input.id = 'serial' + sfx;
    input.name = 'serial' + sfx;
    input.dataset.testid = 'serial' + sfx;
    input.maxLength = 64;
    const error = el('div', null, 'field-error');
    error.id = 'serial' + sfx + '-error';
    error.dataset.testid = 'serial' + sfx + '-error';
    $('more-serials').append(label, input, error);
    const tile = copyFor($('verdict'), sfx);
    tile.querySelector('.verdict-socket').textContent = names[k];
    $('verdicts').append(tile);
    $('socket-lives').append(copyFor($('socket-live'), sfx));
  }
  names.forEach((_, k) => {
    $('serial' + suffix(k)).addEventListener('keydown', (ev) => {
      if (ev.key !== 'Enter' || k === names.length - 1 || !ev.target.value.trim()) return;
      ev.preventDefault();
      $('serial' + suffix(k + 1)).focus();
    });
  });
}

async function init() {
  const r = await api('GET', '/api/session');
  if (!r.ok) { $('control').textContent = r.data.error; return; }
  session = r.data;
  $('station-id').textContent = 'Station ' + session.station.id;
  $('station-description').textContent = session.station.description;
  document.title = `hilt · ${session.station.id}`;
  const select = $('procedure');
  for (const name of session.station.procedures) {
    const o = el('option', name);
    o.value = name;
    o.selected = name === session.station.default_procedure;
    select.append(o);
  }
  setUpSockets(session.station.sockets || ['A']);
  $('operator').value = localStorage.getItem('hilt-operator') || '';
  $('start-form').addEventListener('submit', start);
  $('abort').addEventListener('click', () => $('abort-dialog').showModal());
  $('abort-confirm').addEventListener('click', abortRun);
  $('abort-cancel').addEventListener('click', () => $('abort-dialog').close());
  $('prompt-continue').addEventListener('click', () => answerPrompt('continue'));
  $('prompt-abort').addEventListener('click', () => answerPrompt('abort'));
  $('take-control').addEventListener('click', () => takeControl(false));
  $('take-over').addEventListener('click', () => $('takeover-dialog').showModal());
  $('takeover-confirm').addEventListener('click', () => { $('takeover-dialog').close(); takeControl(true); });
  $('takeover-cancel').addEventListener('click', () => $('takeover-dialog').close());
  $('release-control').addEventListener('click', () => api('POST', '/api/control', { action: 'release' }));
  $('history-form').addEventListener('submit', loadHistory);
  loadHistory();
  connect();
}

document.addEventListener('DOMContentLoaded', init);
