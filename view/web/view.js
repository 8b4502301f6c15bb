// The rdv mission view page (docs/view.md). Everything it shows comes from rdv_view:
//   api/scene           the road network, the tour, the UGV's task nodes (once)
//   api/stream          server-sent events, one per tick: the state now, where the vehicles
//                       will be one tick later at the mission's pace ("ahead"), new records
//   api/state?t=T       the state at sim time T (the replay)
// Live, the markers move from "state" toward "ahead" during each tick, so they glide at the
// mission's pace between messages. After the outcome (or with rdv_view --replay) the page
// replays the mission: play / pause, speed, scrub. The markers carry their position and the
// sim time it is for in data-x, data-y, data-sim-time (world metres, seconds).
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const NS = 'http://www.w3.org/2000/svg';
  const params = new URLSearchParams(location.search);
  const ACTIONS = ['forward_be', 'forward_br', 'rendezvous_be', 'rendezvous_br'];

  let scene = null;
  let mode = 'connecting';  // live | replay
  let cur = null, ahead = null, gotAt = 0, tickS = 0.1;
  let endT = 0, shownT = null, inflight = false, wantT = null;
  const clock = { t: 0, playing: false, speed: 100, last: 0 };
  let lastState = null;
  let nextRecord = 0;  // index of the next record not yet shown
  let size = 10;

  function el(tag, attrs, parent) {
    const e = document.createElementNS(NS, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  const fmt = (x, d) => (x === null || x === undefined ? '–' : Number(x).toFixed(d));

  function drawScene() {
    $('scenario').textContent = 'scenario ' + scene.scenario + ' · ' + scene.legs + ' legs';
    const xy = {};
    let minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;
    const grow = (x, y) => { minx = Math.min(minx, x); maxx = Math.max(maxx, x); miny = Math.min(miny, y); maxy = Math.max(maxy, y); };
    for (const n of scene.road_nodes) { xy[n.id] = n; grow(n.x, n.y); }
    for (const p of scene.tour) grow(p[0], p[1]);
    const span = Math.max(maxx - minx, maxy - miny, 1);
    const pad = span * 0.05;
    size = span / 120;
    // World y points up; SVG y points down: every point is drawn at (x, -y).
    $('map').setAttribute('viewBox', [minx - pad, -maxy - pad, maxx - minx + 2 * pad, maxy - miny + 2 * pad].join(' '));
    const roads = $('roads');
    for (const e of scene.road_edges) {
      const a = xy[e[0]], b = xy[e[1]];
      el('line', { x1: a.x, y1: -a.y, x2: b.x, y2: -b.y, class: 'road', 'stroke-width': size * 0.35 }, roads);
    }
    for (const n of scene.road_nodes) {
      const c = el('circle', { cx: n.x, cy: -n.y, r: size * 0.4, class: 'roadnode' }, roads);
      el('title', {}, c).textContent = 'road node ' + n.id;
    }
    for (const id of scene.ugv_task_nodes) {
      const n = xy[id];
      el('rect', { x: n.x - size, y: -n.y - size, width: 2 * size, height: 2 * size, class: 'tasknode', 'stroke-width': size * 0.3 }, roads);
    }
    const pts = scene.tour.map((p) => p[0] + ',' + -p[1]).join(' ');
    el('polyline', { points: pts, class: 'tourline', 'stroke-width': size * 0.3 }, $('tour'));
    scene.tour.forEach((p, k) => {
      if (k === scene.tour.length - 1 && p[0] === scene.tour[0][0] && p[1] === scene.tour[0][1]) return;
      el('circle', { cx: p[0], cy: -p[1], r: size * 0.55, class: 'tourpoint' }, $('points'));
      const t = el('text', { x: p[0] + size * 0.8, y: -p[1] - size * 0.8, class: 'tourlabel', 'font-size': size * 2.2 }, $('points'));
      t.textContent = k;
    });
    $('uav').setAttribute('r', size * 1.3);
    $('uav').setAttribute('stroke-width', size * 0.3);
    $('ugv').setAttribute('width', size * 2.4);
    $('ugv').setAttribute('height', size * 2.4);
    $('ugv').setAttribute('stroke-width', size * 0.3);
    $('rdvpoint').setAttribute('r', size * 2.2);
    $('rdvpoint').setAttribute('stroke-width', size * 0.4);
  }

  // pending: the positions wait on a decision not yet received (see /api/state "pending").
  function placeMarkers(t, uav, ugv, pending) {
    const u = $('uav'), g = $('ugv');
    u.setAttribute('cx', uav.x); u.setAttribute('cy', -uav.y);
    g.setAttribute('x', ugv.x - size * 1.2); g.setAttribute('y', -ugv.y - size * 1.2);
    for (const [m, p] of [[u, uav], [g, ugv]]) {
      m.dataset.x = p.x.toFixed(3); m.dataset.y = p.y.toFixed(3); m.dataset.simTime = t.toFixed(3);
      m.dataset.pending = pending ? 'true' : 'false';
    }
    $('simtime').textContent = fmt(t, 1);
    $('uavxy').textContent = '(' + fmt(uav.x, 0) + ', ' + fmt(uav.y, 0) + ') m';
    $('ugvxy').textContent = '(' + fmt(ugv.x, 0) + ', ' + fmt(ugv.y, 0) + ') m';
    if (mode === 'replay') { $('scrub').value = t; $('scrubtime').textContent = fmt(t, 0) + ' / ' + fmt(endT, 0) + ' s'; }
  }

  function showState(s) {
    lastState = s;
    $('uavphase').textContent = s.uav.phase.replace(/_/g, ' ');
    $('ugvphase').textContent = s.ugv.phase.replace(/_/g, ' ');
    const soc = Math.max(0, Math.min(1, s.uav.soc));
    $('soc').textContent = (100 * soc).toFixed(1) + ' %';
    $('socfill').style.width = (100 * soc) + '%';
    $('socfill').style.background = soc < 0.25 ? '#e53935' : soc < 0.5 ? '#fb8c00' : '#43a047';
    if (s.time_scale > 0) $('pace').textContent = 'pace ' + s.time_scale + '× real time';
    const d = s.decision;
    const probs = $('probs').tBodies[0];
    probs.textContent = '';
    if (d) {
      $('decision').className = '';
      $('decision').textContent = 'tour node ' + d.k + ' at t = ' + fmt(d.t_s, 1) + ' s: ' + d.action.replace('_', ' ') +
        (d.off_model ? ' (off model)' : '');
      d.probabilities.forEach((p, i) => {
        const tr = probs.insertRow();
        tr.insertCell().textContent = ACTIONS[i];
        const bar = document.createElement('span');
        bar.className = 'pbar'; bar.style.width = (8 * p) + 'em';
        tr.insertCell().appendChild(bar);
        tr.insertCell().textContent = p.toFixed(3);
        if (ACTIONS[i] === d.action) tr.style.fontWeight = 'bold';
      });
    }
    if (s.risk) {
      $('risk').textContent = 'risk budget δ = ' + s.risk.delta + (s.risk.policy_risk !== null ? ' · policy risk ' +
        fmt(s.risk.policy_risk, 4) + ' · expected tour ' + fmt(s.risk.policy_expected_time_s, 0) + ' s' : '');
    }
    const plan = s.plan, det = $('detour');
    det.textContent = '';
    if (plan) {
      $('plan').className = '';
      $('plan').textContent = 'plan ' + (plan.plan_id ?? '') + ': meet at road node ' + plan.node + ' at t = ' +
        fmt(plan.meet_time_s, 1) + ' s, leave at ' + fmt(plan.depart_time_s, 1) + ' s; UGV detour ' + plan.ugv_path.join(' → ');
      el('polyline', { points: plan.detour_xy.map((p) => p[0] + ',' + -p[1]).join(' '), class: 'detourline', 'stroke-width': size * 0.9 }, det);
      $('rdvpoint').setAttribute('cx', plan.x); $('rdvpoint').setAttribute('cy', -plan.y);
      $('rdvpoint').setAttribute('visibility', 'visible');
    } else {
      $('plan').className = 'dim';
      $('plan').textContent = 'none in force';
      $('rdvpoint').setAttribute('visibility', 'hidden');
    }
    const o = s.outcome;
    if (o) {
      $('outcome').dataset.outcome = o.outcome;
      $('outcome').className = '';
      $('outcome').textContent = o.outcome + (o.reason ? ' (' + o.reason + ')' : '') + ' · total time ' +
        fmt(o.total_time_s, 1) + ' s · ' + o.rendezvous_count + ' rendezvous · ' + fmt(o.distance_m / 1000, 2) + ' km';
    } else {
      $('outcome').dataset.outcome = '';
      $('outcome').className = 'dim';
      $('outcome').textContent = mode === 'replay' ? 'not reached at this time' : 'the mission is under way';
    }
    for (const tr of $('decisions').tBodies[0].rows) tr.classList.toggle('current', !!d && Number(tr.dataset.k) === d.k);
  }

  function describe(r) {
    switch (r.kind) {
      case 'decision': return 'k ' + r.k + ': ' + r.action + (r.rendezvous ? ' at ' + r.rendezvous.node : '');
      case 'decision_point': return 'k ' + r.k + ': UAV at its task node, SoC ' + fmt(100 * r.soc, 1) + ' %';
      case 'ugv_state': return 'UGV on ' + r.edge.join('–') + ' +' + fmt(r.offset_m, 0) + ' m (' + (r.phase || '') + ')';
      case 'uav_state': return 'UAV ' + r.phase + ', SoC ' + fmt(100 * r.energy_j / scene.battery_j, 1) + ' %';
      case 'rendezvous_status': return r.vehicle + ' ' + r.status + ' (plan ' + r.plan_id + ')';
      case 'outcome': return 'outcome ' + r.outcome + (r.reason ? ': ' + r.reason : '');
      case 'mission_announced': return 'mission announced: ' + (r.scenario || '') + ', δ = ' + r.delta + ', seed ' + r.seed;
      default: return Object.keys(r).filter((k) => !['kind', 'i', 'wall_s'].includes(k)).slice(0, 4)
        .map((k) => k + ' ' + (typeof r[k] === 'object' ? JSON.stringify(r[k]) : r[k])).join(', ');
    }
  }

  function addRecord(r) {
    if (r.i !== undefined) {
      if (r.i < nextRecord) return;  // already shown (a reconnect)
      nextRecord = r.i + 1;
    }
    const li = document.createElement('li');
    li.textContent = (r.t_s !== undefined ? 't = ' + fmt(r.t_s, 1) + ' s · ' : '') + r.kind + ' · ' + describe(r);
    const log = $('log');
    log.insertBefore(li, log.firstChild);
    while (log.children.length > 400) log.removeChild(log.lastChild);
    if (r.kind === 'decision') {
      const tr = $('decisions').tBodies[0].insertRow();
      tr.dataset.k = r.k;
      [r.k, fmt(r.t_s, 1), fmt(100 * r.soc, 1) + ' %', r.action, r.probabilities.map((p) => p.toFixed(2)).join(', ')]
        .forEach((v) => { tr.insertCell().textContent = v; });
    }
  }

  function setMode(m) {
    mode = m;
    document.body.dataset.mode = m;
    $('mode').textContent = m;
  }

  function enterReplay(state) {
    endT = state.end_time_s !== undefined ? state.end_time_s : state.sim_time_s;
    setMode('replay');
    $('controls').hidden = false;
    $('scrub').max = endT;
    clock.t = endT;  // show the end (the outcome) first; play starts from 0
    fetchState(endT);
  }

  function onTick(m) {
    for (const r of m.records) addRecord(r);
    tickS = m.tick_s;
    if (m.live) {
      if (mode !== 'live') setMode('live');
      cur = m.state; ahead = m.ahead; gotAt = performance.now();
      showState(m.state);
      placeMarkers(cur.sim_time_s, cur.uav, cur.ugv, cur.pending);  // exact at the tick; frame() glides on from here
    } else if (mode !== 'replay') {
      enterReplay(m.state);
    }
  }

  function fetchState(t) {
    inflight = true;
    fetch('api/state?t=' + t).then((r) => r.json()).then((s) => {
      shownT = s.sim_time_s;
      showState(s);
      placeMarkers(s.sim_time_s, s.uav, s.ugv, s.pending);
    }).catch(() => {}).finally(() => { inflight = false; });
  }

  function frame(now) {
    const dt = clock.last ? (now - clock.last) / 1000 : 0;
    clock.last = now;
    if (mode === 'live' && cur) {
      const span = tickS * 1000;
      const tau = Math.max(0, Math.min(1, (now - gotAt) / span));
      const lerp = (a, b) => ({ x: a.x + (b.x - a.x) * tau, y: a.y + (b.y - a.y) * tau });
      placeMarkers(cur.sim_time_s + tau * (ahead.t_s - cur.sim_time_s), lerp(cur.uav, ahead.uav), lerp(cur.ugv, ahead.ugv),
        cur.pending || ahead.pending);
    } else if (mode === 'replay') {
      if (clock.playing) {
        clock.t = Math.min(endT, clock.t + dt * clock.speed);
        if (clock.t >= endT) { clock.playing = false; $('play').textContent = '▶ play'; }
        wantT = clock.t;
      }
      if (wantT !== null && wantT !== shownT && !inflight) { const t = wantT; wantT = null; fetchState(t); }
    }
    requestAnimationFrame(frame);
  }

  function controls() {
    $('play').addEventListener('click', () => {
      clock.playing = !clock.playing;
      if (clock.playing && clock.t >= endT) clock.t = 0;
      $('play').textContent = clock.playing ? '⏸ pause' : '▶ play';
    });
    $('speed').addEventListener('change', () => { clock.speed = Number($('speed').value); });
    $('scrub').addEventListener('input', () => { clock.t = Number($('scrub').value); wantT = clock.t; });
    clock.speed = Number($('speed').value);
  }

  function connect() {
    // ?once=1: one message per connection, the page reconnecting after each with the records
    // it has (for headless browsers whose virtual time stands still while a response is open).
    const once = params.get('once') === '1';
    const es = new EventSource('api/stream?since=' + nextRecord + (once ? '&once=1' : ''));
    es.onmessage = (e) => {
      onTick(JSON.parse(e.data));
      if (once) { es.close(); setTimeout(connect, 100); }
    };
    es.onerror = () => { if (!once && mode === 'live') $('mode').textContent = 'live (reconnecting)'; };
  }

  controls();
  fetch('api/scene').then((r) => r.json()).then((s) => {
    scene = s;
    drawScene();
    connect();
    requestAnimationFrame(frame);
  });
})();
