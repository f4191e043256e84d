// The tribots coach dashboard page: draws the field from above and fills the robot and link
// tables from the snapshots pushed over /ws (reconnecting with back-off when the link drops).
// Plain JavaScript, no libraries. For tests, window.tribots holds the number of snapshots
// received (frames) and the last one (last); each robot row has the id robot-<team>-<number>
// and its believed position in data-x / data-y.
//
// The links panel: a row per robot and direction (id link-<robot>-<robot_to_coach|coach_to_robot>)
// with the health figures; data-loss-share is the share of the datagrams sent in the last 5 s
// that the impairment dropped, data-dropped-share that of all. Below it, sliders (loss, delay,
// jitter) and the other fields of the chosen link's impairment: a change PUTs the whole form to
// /api/links/.../impairment; "outage now" POSTs to /api/links/<n>/outage. window.tribots.links
// holds the shares by row id and the last status line.
//
// The behaviour tree panel shows one robot's tree (tabs, or a click on its row), marked as in
// the paper's Figure 10. The snapshots carry only each robot's tree activity (version, active
// path, gained and lost node indices); the structure is fetched once per version from
// /api/robots/<n>/behavior. Changes of control stay marked for a second; in compact mode
// (the default for trees of more than 30 nodes) the subtrees not in play are folded, and the
// box scrolls to keep the active leaf in sight. window.tribots.tree says what the panel shows
// (robot, version, node count, names on the active path, names marked gained and lost, folded
// subtrees); node i is #bt-node-<i>.
"use strict";

(function () {
  // the coach's API token for changes arrives in the link it printed (#token=...): kept for
  // this coach's origin, then taken out of the address bar
  (function takeToken() {
    const m = /(?:^#|&)token=([^&]+)/.exec(window.location.hash || "");
    if (!m || !window.localStorage) return;
    localStorage.setItem("tribotsToken", decodeURIComponent(m[1]));
    history.replaceState(null, "", window.location.pathname + window.location.search);
  })();

  const TEAM_COLOURS = { blue: "#3d7eff", yellow: "#ffd21f" };
  const TEAM_INK = { blue: "#ffffff", yellow: "#1a1a1a" }; // text on a robot of that colour
  const BALL_COLOUR = "#ff8c00";
  const CARPET = "#2f7d34";
  const CARPET_STRIPE = "#2b7430";
  const ROBOT_RADIUS = 0.25; // m, shared.geometry.ROBOT
  const BALL_RADIUS = 0.11; // m, shared.geometry.BALL
  const ROLE_LABELS = {
    goalie: "GK", goalkeeper: "GK", defender: "DEF", defense: "DEF", attacker: "ATT",
    striker: "ATT", supporter: "SUP", support: "SUP", midfielder: "MID", left: "L", right: "R",
  };
  const STALE_AGE_S = 0.5;

  const tribots = { frames: 0, last: null, connected: false, field: null, config: null };
  window.tribots = tribots;

  const canvas = document.getElementById("field");
  const ctx = canvas.getContext("2d");
  const $ = (id) => document.getElementById(id);

  // ---------------------------------------------------------------- start-up

  async function fetchJson(url) {
    const response = await fetch(url, { cache: "no-store" });
    if (!response.ok) throw new Error(url + ": HTTP " + response.status);
    return response.json();
  }

  async function loadField() {
    for (let delay = 500; ; delay = Math.min(delay * 2, 5000)) {
      try {
        tribots.field = await fetchJson("/api/field");
        resize();
        return;
      } catch (err) {
        console.warn("field not loaded, retrying", err);
        await new Promise((resolve) => setTimeout(resolve, delay));
      }
    }
  }

  async function loadConfig() {
    try {
      const config = await fetchJson("/api/config");
      tribots.config = config;
      document.title = config.title;
      $("title").textContent = config.title;
      if (config.viser_url) {
        let url = config.viser_url;
        if (url.startsWith(":")) url = location.protocol + "//" + location.hostname + url;
        const link = $("viser-link");
        link.href = url;
        link.classList.remove("hidden");
      }
    } catch (err) {
      console.warn("config not loaded", err);
    }
  }

  // ---------------------------------------------------------------- WebSocket

  let backoff = 250;
  let watchdog = null;

  function setConnected(up, text) {
    tribots.connected = up;
    const el = $("conn");
    el.textContent = text;
    el.className = up ? "conn-up" : "conn-down";
  }

  function connect() {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    let socket;
    try {
      socket = new WebSocket(scheme + "//" + location.host + "/ws");
    } catch (err) {
      scheduleReconnect();
      return;
    }
    let closed = false;
    const kick = () => {
      // no frame for a while: the connection is dead even if the socket does not know it yet
      clearTimeout(watchdog);
      watchdog = setTimeout(() => socket.close(), 3000);
    };
    socket.onopen = () => {
      backoff = 250;
      setConnected(true, "live");
      kick();
    };
    socket.onmessage = (event) => {
      kick();
      let snapshot;
      try {
        snapshot = JSON.parse(event.data);
      } catch (err) {
        console.warn("bad frame", err);
        return;
      }
      tribots.last = snapshot;
      tribots.frames += 1;
      render(snapshot);
    };
    socket.onclose = () => {
      if (closed) return;
      closed = true;
      clearTimeout(watchdog);
      scheduleReconnect();
    };
    socket.onerror = () => socket.close();
  }

  function scheduleReconnect() {
    const delay = backoff;
    backoff = Math.min(backoff * 2, 5000);
    setConnected(false, "reconnecting in " + (delay / 1000).toFixed(1) + " s");
    setTimeout(connect, delay);
  }

  // ---------------------------------------------------------------- drawing

  let view = { scale: 1, cx: 0, cy: 0, dpr: 1 };

  function resize() {
    const wrap = canvas.parentElement;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, wrap.clientWidth);
    const h = Math.max(1, wrap.clientHeight);
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    const f = tribots.field;
    if (f) {
      const margin = Math.max(f.border, f.goal_depth) + 0.15;
      const ex = f.length / 2 + margin;
      const ey = f.width / 2 + margin;
      view = { scale: Math.min(w / (2 * ex), h / (2 * ey)), cx: w / 2, cy: h / 2, dpr: dpr };
    }
    draw(tribots.last);
  }

  const px = (x) => view.cx + x * view.scale;
  const py = (y) => view.cy - y * view.scale;
  const len = (d) => d * view.scale;

  function defenderOfMinusX(snapshot) {
    // blue defends the -x goal in the first half (shared.geometry.team_sign)
    return snapshot && snapshot.second_half ? "yellow" : "blue";
  }

  function drawField(f, snapshot) {
    const hl = f.length / 2, hw = f.width / 2, b = f.border;
    // carpet with mowing stripes, then the wall around it
    ctx.fillStyle = CARPET;
    ctx.fillRect(px(-hl - b), py(hw + b), len(f.length + 2 * b), len(f.width + 2 * b));
    ctx.fillStyle = CARPET_STRIPE;
    const stripes = 12;
    const stripe = f.length / stripes;
    for (let i = 0; i < stripes; i += 2) {
      ctx.fillRect(px(-hl + i * stripe), py(hw), len(stripe), len(f.width));
    }
    ctx.strokeStyle = "#5d4a36";
    ctx.lineWidth = Math.max(2, len(0.06));
    ctx.strokeRect(px(-hl - b), py(hw + b), len(f.length + 2 * b), len(f.width + 2 * b));

    // white lines
    ctx.strokeStyle = "#ffffff";
    ctx.lineWidth = Math.max(1, len(f.line_width));
    ctx.lineCap = "butt";
    ctx.beginPath();
    for (const [x0, y0, x1, y1] of f.segments) {
      ctx.moveTo(px(x0), py(y0));
      ctx.lineTo(px(x1), py(y1));
    }
    ctx.stroke();
    for (const [cx, cy, r, a0, a1] of f.arcs) {
      ctx.beginPath();
      // y is flipped on screen, so a counter-clockwise world arc is a clockwise screen arc
      ctx.arc(px(cx), py(cy), len(r), -a0, -a1, true);
      ctx.stroke();
    }
    // centre spot and penalty marks are not in the line list; the centre spot helps orientation
    ctx.fillStyle = "#ffffff";
    ctx.beginPath();
    ctx.arc(px(0), py(0), Math.max(1.5, len(f.line_width)), 0, 2 * Math.PI);
    ctx.fill();

    // goals: net area behind the goal line, framed in the colour of the team defending it
    const gw = f.goal_width / 2 + f.post_radius;
    for (const side of [-1, 1]) {
      const defender = side < 0 ? defenderOfMinusX(snapshot) : (defenderOfMinusX(snapshot) === "blue" ? "yellow" : "blue");
      const x0 = side * hl, x1 = side * (hl + f.goal_depth);
      const left = Math.min(px(x0), px(x1)), top = py(gw);
      const w = Math.abs(px(x1) - px(x0)), h = len(2 * gw);
      ctx.fillStyle = "rgba(230,230,230,0.35)";
      ctx.fillRect(left, top, w, h);
      // net mesh
      ctx.strokeStyle = "rgba(255,255,255,0.45)";
      ctx.lineWidth = 1;
      ctx.beginPath();
      const mesh = 0.2;
      for (let y = -gw + mesh; y < gw; y += mesh) {
        ctx.moveTo(px(x0), py(y));
        ctx.lineTo(px(x1), py(y));
      }
      for (let d = mesh; d < f.goal_depth; d += mesh) {
        ctx.moveTo(px(x0 + side * d), py(-gw));
        ctx.lineTo(px(x0 + side * d), py(gw));
      }
      ctx.stroke();
      ctx.strokeStyle = TEAM_COLOURS[defender];
      ctx.lineWidth = Math.max(2, len(0.08));
      ctx.beginPath();
      ctx.moveTo(px(x0), py(-gw));
      ctx.lineTo(px(x1), py(-gw));
      ctx.lineTo(px(x1), py(gw));
      ctx.lineTo(px(x0), py(gw));
      ctx.stroke();
    }
    ctx.fillStyle = "#ffffff";
    ctx.strokeStyle = "#333333";
    ctx.lineWidth = 1;
    for (const [x, y] of f.posts) {
      ctx.beginPath();
      ctx.arc(px(x), py(y), Math.max(2.5, len(f.post_radius)), 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    }
  }

  function roleLabel(role) {
    if (!role) return "";
    const key = role.toLowerCase();
    if (ROLE_LABELS[key]) return ROLE_LABELS[key];
    return role.slice(0, 3).toUpperCase();
  }

  function headingMarker(x, y, phi, r) {
    // a triangle on the robot's rim pointing where it looks (the kicker side)
    const tip = 1.5 * r, base = 0.95 * r, spread = 0.42;
    ctx.beginPath();
    ctx.moveTo(px(x + tip * Math.cos(phi)), py(y + tip * Math.sin(phi)));
    ctx.lineTo(px(x + base * Math.cos(phi + spread)), py(y + base * Math.sin(phi + spread)));
    ctx.lineTo(px(x + base * Math.cos(phi - spread)), py(y + base * Math.sin(phi - spread)));
    ctx.closePath();
  }

  function drawTrueRobot(team, number, x, y, phi) {
    const colour = TEAM_COLOURS[team] || "#cccccc";
    const r = ROBOT_RADIUS;
    ctx.strokeStyle = colour;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.arc(px(x), py(y), len(r), 0, 2 * Math.PI);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(px(x), py(y));
    ctx.lineTo(px(x + 1.4 * r * Math.cos(phi)), py(y + 1.4 * r * Math.sin(phi)));
    ctx.stroke();
    return { colour, r };
  }

  function drawOpponent(robot) {
    const { colour, r } = drawTrueRobot(robot.team, robot.number, robot.x, robot.y, robot.phi);
    ctx.fillStyle = colour;
    ctx.font = "600 " + Math.max(9, Math.round(len(r) * 0.9)) + "px system-ui, sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(String(robot.number), px(robot.x), py(robot.y));
  }

  function drawRobot(robot) {
    const colour = TEAM_COLOURS[robot.team] || "#cccccc";
    const r = ROBOT_RADIUS;
    const x = robot.x, y = robot.y, phi = robot.phi;
    ctx.save();
    if (!robot.active) ctx.globalAlpha = 0.4;

    // velocity
    const vx = robot.vx || 0, vy = robot.vy || 0;
    if (Math.hypot(vx, vy) > 0.05) {
      ctx.strokeStyle = "rgba(255,255,255,0.55)";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.moveTo(px(x), py(y));
      ctx.lineTo(px(x + 0.5 * vx), py(y + 0.5 * vy));
      ctx.stroke();
    }

    // body
    ctx.fillStyle = colour;
    ctx.strokeStyle = "#111111";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.arc(px(x), py(y), len(r), 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    headingMarker(x, y, phi, r);
    ctx.fillStyle = "#111111";
    ctx.fill();
    if (robot.captain) {
      ctx.strokeStyle = "#ffb300";
      ctx.lineWidth = Math.max(2, len(0.05));
      ctx.beginPath();
      ctx.arc(px(x), py(y), len(r) + Math.max(3, len(0.06)), 0, 2 * Math.PI);
      ctx.stroke();
    }
    if (robot.ball_possession) {
      ctx.fillStyle = BALL_COLOUR;
      ctx.beginPath();
      ctx.arc(px(x + 0.75 * r * Math.cos(phi)), py(y + 0.75 * r * Math.sin(phi)), Math.max(2, len(0.05)), 0, 2 * Math.PI);
      ctx.fill();
    }

    // number and role
    ctx.fillStyle = TEAM_INK[robot.team] || "#000000";
    ctx.font = "700 " + Math.max(9, Math.round(len(r) * 0.95)) + "px system-ui, sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(String(robot.number), px(x), py(y) + 1);
    let label = roleLabel(robot.role);
    if (robot.captain) label += " C";
    if (label) {
      ctx.font = "600 " + Math.max(9, Math.round(len(0.2))) + "px system-ui, sans-serif";
      const tw = ctx.measureText(label).width;
      const ly = py(y) + len(r) + Math.max(9, len(0.2));
      ctx.fillStyle = "rgba(0,0,0,0.6)";
      ctx.fillRect(px(x) - tw / 2 - 3, ly - Math.max(6, len(0.13)), tw + 6, Math.max(12, len(0.26)));
      ctx.fillStyle = robot.captain ? "#ffcc4d" : "#ffffff";
      ctx.fillText(label, px(x), ly);
    }
    ctx.restore();
  }

  function drawBall(ball, filled) {
    const r = Math.max(filled ? 5 : 4, len(BALL_RADIUS)); // at least a few pixels, to be seen
    ctx.beginPath();
    ctx.arc(px(ball.x), py(ball.y), r, 0, 2 * Math.PI);
    if (filled) {
      ctx.fillStyle = BALL_COLOUR;
      ctx.globalAlpha = 0.4 + 0.6 * Math.max(0, Math.min(1, ball.confidence));
      ctx.fill();
      ctx.globalAlpha = 1;
      ctx.strokeStyle = "#1a1a1a";
      ctx.lineWidth = 1.2;
      ctx.stroke();
      const vx = ball.vx || 0, vy = ball.vy || 0;
      if (Math.hypot(vx, vy) > 0.1) {
        ctx.strokeStyle = BALL_COLOUR;
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        ctx.moveTo(px(ball.x), py(ball.y));
        ctx.lineTo(px(ball.x + 0.5 * vx), py(ball.y + 0.5 * vy));
        ctx.stroke();
      }
    } else {
      ctx.strokeStyle = "#ffffff";
      ctx.lineWidth = 1.5;
      ctx.stroke();
    }
    if (ball.z > 0.2) {
      ctx.fillStyle = "#ffffff";
      ctx.font = "11px system-ui, sans-serif";
      ctx.textAlign = "left";
      ctx.textBaseline = "middle";
      ctx.fillText("z " + ball.z.toFixed(1) + " m", px(ball.x) + r + 3, py(ball.y));
    }
  }

  function draw(snapshot) {
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#15181b";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    const f = tribots.field;
    if (!f) return;
    ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    drawField(f, snapshot);
    if (!snapshot) return;

    // the white points each robot saw, where its believed pose puts them
    ctx.fillStyle = "rgba(120,220,255,0.85)";
    for (const robot of snapshot.robots) {
      if (!robot.active || !robot.line_points) continue;
      for (const [x, y] of robot.line_points) ctx.fillRect(px(x) - 1.5, py(y) - 1.5, 3, 3);
    }

    // each robot's own idea of the ball: faint dots
    for (const robot of snapshot.robots) {
      const b = robot.believed_ball;
      if (!b || !robot.active) continue;
      ctx.fillStyle = "rgba(255,140,0,0.45)";
      ctx.beginPath();
      ctx.arc(px(b.x), py(b.y), Math.max(2, len(0.06)), 0, 2 * Math.PI);
      ctx.fill();
    }

    // simulator truth: thin outlines (opponents are known only from it)
    const drawnTruth = new Set();
    const truth = snapshot.truth;
    if (truth) {
      for (const robot of truth.robots) {
        drawnTruth.add(robot.team + "-" + robot.number);
        if (robot.team === snapshot.team) drawTrueRobot(robot.team, robot.number, robot.x, robot.y, robot.phi);
        else drawOpponent(robot);
      }
    }
    for (const robot of snapshot.robots) {
      if (robot.truth && !drawnTruth.has(robot.team + "-" + robot.number)) {
        drawTrueRobot(robot.team, robot.number, robot.truth.x, robot.truth.y, robot.truth.phi);
      }
    }
    // believed poses, filled
    for (const robot of snapshot.robots) drawRobot(robot);

    if (snapshot.ball) drawBall(snapshot.ball, true);
    if (truth && truth.ball) drawBall(truth.ball, false);

    // which way the team plays
    const own = snapshot.team;
    const ownGoalLeft = defenderOfMinusX(snapshot) === own;
    ctx.fillStyle = "rgba(255,255,255,0.75)";
    ctx.font = "12px system-ui, sans-serif";
    ctx.textAlign = ownGoalLeft ? "left" : "right";
    ctx.textBaseline = "top";
    const hl = f.length / 2 + f.border, hw = f.width / 2 + f.border;
    ctx.fillText(own + " defends this goal", ownGoalLeft ? px(-hl) + 6 : px(hl) - 6, py(hw) + 4);
  }

  // ---------------------------------------------------------------- tables and header

  function fmtAge(s) {
    if (s < 1) return Math.round(s * 1000) + " ms";
    if (s < 100) return s.toFixed(1) + " s";
    return Math.round(s) + " s";
  }

  function fmtTime(t) {
    const m = Math.floor(t / 60);
    const s = t - 60 * m;
    return m + ":" + (s < 10 ? "0" : "") + s.toFixed(1);
  }

  function cells(row, n) {
    while (row.cells.length < n) row.insertCell();
    return row.cells;
  }

  function setCell(cell, text, cls) {
    if (cell.textContent !== text) cell.textContent = text;
    const c = cls || "";
    if (cell.className !== c) cell.className = c;
  }

  function syncRows(tbody, items, idOf, fill) {
    const keep = new Set();
    let previous = null;
    for (const item of items) {
      const id = idOf(item);
      keep.add(id);
      let row = document.getElementById(id);
      if (!row) {
        row = document.createElement("tr");
        row.id = id;
      }
      const wanted = previous ? previous.nextSibling : tbody.firstChild;
      if (row !== wanted) tbody.insertBefore(row, wanted);
      fill(row, item);
      previous = row;
    }
    for (const row of Array.from(tbody.rows)) if (!keep.has(row.id)) row.remove();
  }

  function fillRobotRow(row, r) {
    row.dataset.x = r.x.toFixed(3);
    row.dataset.y = r.y.toFixed(3);
    row.dataset.phi = r.phi.toFixed(3);
    row.className = (r.active ? "" : "inactive ") + (r.age_s > STALE_AGE_S ? "stale" : "");
    const c = cells(row, 7);
    let num = String(r.number);
    if (r.captain) num += " \u2605";
    if (r.ball_possession) num += " \u25cf";
    setCell(c[0], num, "num " + r.team);
    setCell(c[1], r.role, "left");
    setCell(c[2], r.behavior, "behavior");
    c[2].title = r.behavior;
    setCell(c[3], fmtAge(r.age_s), "age");
    setCell(c[4], r.pose_quality.toFixed(2), r.pose_quality < 0.5 ? "bad" : "");
    setCell(c[5], r.cycles + " / " + r.deadline_misses + (r.realtime_priority ? " RT" : ""), r.deadline_misses > 0 ? "bad" : "");
    c[5].title = r.realtime_priority
      ? "the loop runs at real-time priority " + r.realtime_priority + " (SCHED_FIFO)"
      : "the loop runs at normal priority (see the robot's log)";
    setCell(c[6], r.compute_ms_p50.toFixed(1) + " / " + r.compute_ms_p99.toFixed(1), "");
  }

  // ---------------------------------------------------------------- links: health and impairment

  const LOSS_WINDOW_MS = 5000; // the "loss 5 s" column: dropped share of what was sent in this window
  const DIRS = { robot_to_coach: "up", coach_to_robot: "down" };
  const linkHistory = {}; // row id -> [[ms, sent, dropped]], oldest first
  const lc = { key: null, versions: "", busy: false, robots: "" }; // the control form's state
  tribots.links = { share: {}, total: {}, status: "", requests: 0, errors: 0 };

  function recentShare(id, l) {
    const now = performance.now();
    const h = linkHistory[id] || (linkHistory[id] = []);
    const last = h[h.length - 1];
    if (!last || last[1] !== l.sent || last[2] !== l.dropped_by_impairment) h.push([now, l.sent, l.dropped_by_impairment]);
    while (h.length > 2 && h[1][0] <= now - LOSS_WINDOW_MS) h.shift();
    const first = h[0], newest = h[h.length - 1];
    const sent = newest[1] - first[1];
    if (sent < 0) { h.splice(0, h.length - 1); return null; } // the counters restarted
    return sent > 0 ? (newest[2] - first[2]) / sent : null;
  }

  function pct(x) {
    return x === null || x === undefined ? "\u2013" : (100 * x).toFixed(x > 0 && x < 0.1 ? 1 : 0) + "%";
  }

  function describeImpairment(c) {
    if (!c) return "\u2013";
    const parts = [];
    if (c.loss > 0) parts.push("loss " + pct(c.loss));
    if (c.burst_p > 0) parts.push("GE p" + c.burst_p + " r" + c.burst_r + (c.burst_loss < 1 ? " l" + c.burst_loss : ""));
    if (c.delay_ms > 0 || c.jitter_ms > 0) {
      const dist = c.jitter_ms > 0 && c.jitter_distribution !== "normal" ? " " + c.jitter_distribution.slice(0, 3) : "";
      parts.push(Math.round(c.delay_ms) + (c.jitter_ms > 0 ? "\u00b1" + Math.round(c.jitter_ms) : "") + " ms" + dist);
    }
    if (c.duplicate > 0) parts.push("dup " + pct(c.duplicate));
    if (c.reorder > 0) parts.push("reord " + pct(c.reorder) + "/" + Math.round(c.reorder_ms) + "ms");
    if (c.rate_pps) parts.push("\u2264" + c.rate_pps + "/s");
    if (c.rate_bytes_s) parts.push("\u2264" + c.rate_bytes_s + "B/s");
    if (c.outage_start_s !== null && c.outage_start_s !== undefined && c.outage_s > 0) parts.push("cut@" + c.outage_start_s + "s+" + c.outage_s + "s");
    return parts.length ? parts.join(", ") : "perfect";
  }

  function fillLinkRow(row, l) {
    const id = row.id;
    const share = recentShare(id, l);
    const total = l.sent > 0 ? l.dropped_by_impairment / l.sent : 0;
    row.dataset.lossShare = share === null ? "" : share.toFixed(4);
    row.dataset.droppedShare = total.toFixed(4);
    tribots.links.share[id] = share;
    tribots.links.total[id] = total;
    const up = l.direction === "robot_to_coach";
    // the robot counts what it sends up and tells with its state: old when the state is old
    const stale = up && l.state_age_s !== null && l.state_age_s !== undefined && l.state_age_s > STALE_AGE_S;
    row.className = (up ? "link-up" : "link-down") + (stale ? " stale" : "");
    row.title = stale ? "the robot's counters of this direction come with its state, which is " + fmtAge(l.state_age_s) + " old" : "";
    const c = cells(row, 12);
    setCell(c[0], up ? String(l.robot) : "", "num");
    setCell(c[1], up ? "\u2191 up" : "\u2193 down", "left");
    c[1].title = up ? "robot \u2192 coach" : "coach \u2192 robot";
    setCell(c[2], String(l.sent), "");
    setCell(c[3], String(l.delivered), "");
    setCell(c[4], String(l.dropped_by_impairment), l.dropped_by_impairment > 0 ? "bad" : "");
    c[4].title = pct(total) + " of all sent";
    setCell(c[5], pct(share), share > 0 ? "bad loss" : "loss");
    setCell(c[6], String(l.rate_limited ?? 0), l.rate_limited > 0 ? "bad" : "");
    setCell(c[7], String(l.rejected), l.rejected > 0 ? "bad" : "");
    setCell(c[8], String(l.retransmitted), "");
    const lat = (x) => (x === null || x === undefined ? "\u2013" : x < 10 ? x.toFixed(1) : String(Math.round(x)));
    setCell(c[9], lat(l.latency_ms_p50) + " / " + lat(l.latency_ms_p99), "");
    const age = l.state_age_s;
    setCell(c[10], up ? (age === null || age === undefined ? "\u2013" : fmtAge(age)) : "", up && age > STALE_AGE_S ? "bad" : "");
    // the coach's measure of the uplink: lost datagrams (gaps in their numbers) and how long it
    // waits before it takes the robot for gone (longer on a lossy link)
    c[10].title = up && l.quiet_limit_s ? "taken for gone after " + l.quiet_limit_s.toFixed(2) + " s of silence; measured uplink loss " + pct(l.loss_measured) : "";
    let text = describeImpairment(l.impairment);
    let cls = "left impairment";
    if (l.outage_remaining_s > 0) {
      text = "OUTAGE " + l.outage_remaining_s.toFixed(1) + " s; " + text;
      cls += " bad";
    }
    if (l.impairment && !l.impairment_applied) {
      text += " (pending)";
      cls += " pending";
    }
    setCell(c[11], text, cls);
    c[11].title = l.impairment ? "version " + l.impairment_version + (l.impairment_applied ? "" : ", not yet confirmed by the robot") : "";
  }

  // the control form: loads the chosen link's impairment, and PUTs the whole form on a change

  const SLIDERS = {
    loss: (v) => pct(v),
    delay_ms: (v) => Math.round(v) + " ms",
    jitter_ms: (v) => Math.round(v) + " ms",
  };
  const SLIDER_IDS = { loss: "lc-loss", delay_ms: "lc-delay", jitter_ms: "lc-jitter" };
  const NUMBERS = ["burst_p", "burst_r", "burst_loss", "duplicate", "reorder", "reorder_ms", "rate_burst_s", "outage_s"];
  const OPTIONAL = ["rate_pps", "rate_bytes_s", "outage_start_s"]; // empty: none
  const DEFAULTS = { loss: 0, burst_p: 0, burst_r: 1, burst_loss: 1, delay_ms: 0, jitter_ms: 0, jitter_distribution: "normal",
    duplicate: 0, reorder: 0, reorder_ms: 100, outage_start_s: null, outage_s: 0, rate_pps: null, rate_bytes_s: null, rate_burst_s: 0.2 };

  function showSliders() {
    for (const [k, fmt] of Object.entries(SLIDERS)) $(SLIDER_IDS[k] + "-out").textContent = fmt(Number($(SLIDER_IDS[k]).value));
  }

  function loadForm(c) {
    c = Object.assign({}, DEFAULTS, c || {});
    for (const k of Object.keys(SLIDERS)) $(SLIDER_IDS[k]).value = String(c[k]);
    for (const k of NUMBERS) $("lc-" + k).value = String(c[k]);
    for (const k of OPTIONAL) $("lc-" + k).value = c[k] === null || c[k] === undefined ? "" : String(c[k]);
    $("lc-jitter_distribution").value = c.jitter_distribution;
    showSliders();
  }

  function formConfig() {
    const c = { jitter_distribution: $("lc-jitter_distribution").value };
    for (const k of Object.keys(SLIDERS)) c[k] = Number($(SLIDER_IDS[k]).value);
    for (const k of NUMBERS) {
      const v = $("lc-" + k).value;
      c[k] = v === "" ? DEFAULTS[k] : Number(v);
    }
    for (const k of OPTIONAL) {
      const v = $("lc-" + k).value;
      c[k] = v === "" ? null : Number(v);
    }
    return c;
  }

  function target() {
    return { robot: $("lc-robot").value, direction: $("lc-direction").value };
  }

  function targetLinks(links) {
    const t = target();
    return links.filter((l) => (t.robot === "all" || String(l.robot) === t.robot) && (t.direction === "both" || DIRS[l.direction] === t.direction));
  }

  function setStatus(text, bad) {
    const el = $("lc-status");
    el.textContent = text;
    el.className = bad ? "bad" : "";
    tribots.links.status = text;
  }

  function errorText(status, body) {
    const d = body && body.detail;
    if (Array.isArray(d)) return d.map((e) => (e.loc || []).slice(1).join(".") + ": " + e.msg).join("; ");
    return d ? String(d) : "HTTP " + status;
  }

  async function send(method, url, body) {
    const headers = { "Content-Type": "application/json", "X-Tribots-Source": "dashboard" };
    const token = window.localStorage && localStorage.getItem("tribotsToken"); // for a coach that wants a bearer token
    if (token) headers.Authorization = "Bearer " + token;
    tribots.links.requests += 1;
    const response = await fetch(url, { method, headers, body: JSON.stringify(body) });
    let data = null;
    try { data = await response.json(); } catch (err) { data = null; }
    if (!response.ok) {
      tribots.links.errors += 1;
      throw new Error(method + " " + url + ": " + errorText(response.status, data));
    }
    return data;
  }

  async function applyForm() {
    const t = target();
    const config = formConfig();
    const urls = t.robot === "all"
      ? ["/api/links/impairment?direction=" + t.direction]
      : (t.direction === "both" ? ["up", "down"] : [t.direction]).map((d) => "/api/links/" + t.robot + "/" + d + "/impairment");
    lc.busy = true;
    try {
      let views = [];
      for (const url of urls) views = views.concat(await send("PUT", url, config)); // validation is the same for each
      const pending = views.filter((v) => !v.applied).length;
      setStatus((t.robot === "all" ? "all robots" : "robot " + t.robot) + ", " + t.direction + ": " + describeImpairment(config) +
        (pending ? " (up: pushed to the robot, waiting for it to confirm)" : ""), false);
    } catch (err) {
      setStatus(err.message, true);
    } finally {
      lc.busy = false;
    }
  }

  async function outageNow(robot) {
    const seconds = Number($("lc-outage-seconds").value);
    const direction = $("lc-outage-direction").value;
    try {
      await send("POST", "/api/links/" + robot + "/outage", { seconds, direction });
      setStatus("robot " + robot + ": outage of " + seconds + " s, " + direction, false);
    } catch (err) {
      setStatus(err.message, true);
    }
  }

  function renderLinkControls(links) {
    const robots = Array.from(new Set(links.map((l) => l.robot))).sort((a, b) => a - b);
    const key = robots.join(",");
    if (key !== lc.robots) {
      lc.robots = key;
      const select = $("lc-robot");
      const chosen = select.value;
      select.replaceChildren(new Option("all robots", "all"), ...robots.map((n) => new Option("robot " + n, String(n))));
      select.value = robots.includes(Number(chosen)) ? chosen : "all";
      $("lc-outage-buttons").replaceChildren(...robots.map((n) => {
        const b = document.createElement("button");
        b.type = "button";
        b.id = "lc-outage-" + n;
        b.textContent = "robot " + n;
        b.title = "cut robot " + n + "'s link now";
        b.addEventListener("click", () => outageNow(n));
        return b;
      }));
    }
    // load the form when the chosen link changes, or when its impairment was changed elsewhere
    const chosen = targetLinks(links);
    const t = target();
    const formKey = t.robot + "/" + t.direction;
    const versions = chosen.map((l) => l.robot + DIRS[l.direction] + ":" + l.impairment_version).join(",");
    const editing = document.activeElement && document.activeElement.closest && document.activeElement.closest("#link-controls");
    if (formKey !== lc.key || (versions !== lc.versions && !editing && !lc.busy)) {
      lc.key = formKey;
      lc.versions = versions;
      loadForm(chosen.length ? chosen[0].impairment : null);
    }
  }

  for (const k of Object.keys(SLIDERS)) {
    $(SLIDER_IDS[k]).addEventListener("input", showSliders);
    $(SLIDER_IDS[k]).addEventListener("change", applyForm);
  }
  for (const k of NUMBERS.concat(OPTIONAL, ["jitter_distribution"])) $("lc-" + k).addEventListener("change", applyForm);
  for (const id of ["lc-robot", "lc-direction"]) $(id).addEventListener("change", () => {
    lc.key = null; // reload the form from the newly chosen link
    if (tribots.last) renderLinkControls(tribots.last.links);
  });
  $("lc-perfect").addEventListener("click", () => {
    loadForm(DEFAULTS);
    applyForm();
  });

  let lastHistoryKey = "";

  function renderReferee(ref) {
    $("referee-last").textContent = ref.last || "-";
    $("referee-target").textContent = ref.target ? "(" + ref.target + ")" : "";
    $("referee-phase").textContent = ref.phase || "-";
    const history = ref.history || [];
    const newest = history.length ? history[history.length - 1] : null;
    const key = history.length + ":" + (newest ? newest.time + newest.command : "");
    if (key === lastHistoryKey) return;
    lastHistoryKey = key;
    const list = $("referee-history");
    list.replaceChildren();
    for (const event of history.slice(-15).reverse()) {
      const li = document.createElement("li");
      const b = document.createElement("b");
      b.textContent = event.command;
      li.append(fmtTime(event.time) + " ", b, event.target ? " \u2192 " + event.target : "");
      list.append(li);
    }
  }

  // ---------------------------------------------------------------- behaviour tree (Figure 10)

  const HOLD_MS = 1000; // a gain or loss of control stays marked this long
  const bt = {
    selected: null, // robot number shown
    structures: {}, // version -> list of nodes (from /api/robots/<n>/behavior)
    fetching: {}, // robot -> true while a request is out
    nextFetch: {}, // robot -> earliest time of the next request
    detail: {}, // robot -> why the server has no tree for it (404)
    shown: null, // version drawn in #bt-tree
    spans: [], // node index -> its span
    items: [], // node index -> its <li> (folded in compact mode unless in play)
    compactTouched: false, // the user set the compact box: keep the choice
    leaf: null, // the active leaf last scrolled to
    userScrolled: -1e9, // when the user last scrolled the tree box
    changes: {}, // robot -> {key, gained: Map(index -> ms), lost: Map(index -> ms)}
  };
  tribots.tree = { robot: null, version: null, nodes: 0, active: [], gained: [], lost: [], folded: 0 };

  function noteChanges(robot) {
    const a = robot.tree;
    if (!a) return;
    let c = bt.changes[robot.number];
    if (!c) c = bt.changes[robot.number] = { key: "", gained: new Map(), lost: new Map() };
    const key = a.version + ":" + a.cycle;
    if (key === c.key) return; // the same state, pushed again
    c.key = key;
    const now = performance.now();
    for (const i of a.gained) c.gained.set(i, now);
    for (const i of a.lost) c.lost.set(i, now);
  }

  async function fetchStructure(number) {
    if (bt.fetching[number] || performance.now() < (bt.nextFetch[number] || 0)) return;
    bt.fetching[number] = true;
    bt.nextFetch[number] = performance.now() + 1000;
    try {
      const response = await fetch("/api/robots/" + number + "/behavior", { cache: "no-store" });
      const body = await response.json();
      if (!response.ok) {
        bt.detail[number] = body.detail || "HTTP " + response.status;
      } else {
        delete bt.detail[number];
        if (body.complete) bt.structures[body.version] = body.nodes;
        else bt.detail[number] = "waiting for the tree's structure (" + body.parts_received + " of " + (body.parts_total || "?") + " parts)";
      }
    } catch (err) {
      bt.detail[number] = "the tree could not be loaded";
    } finally {
      bt.fetching[number] = false;
    }
    if (tribots.last) renderTree(tribots.last);
  }

  function nodeSpan(node) {
    const span = document.createElement("span");
    span.id = "bt-node-" + node.index;
    span.className = "bt-node";
    span.dataset.index = String(node.index);
    const mark = document.createElement("b");
    mark.className = "bt-mark";
    mark.textContent = "\u00a0";
    span.append(mark, node.name);
    if (node.description) {
      const kind = document.createElement("span");
      kind.className = "bt-kind";
      kind.textContent = "(" + node.description + ")";
      span.append(kind);
    }
    if (node.label) {
      const label = document.createElement("span");
      label.className = "bt-label";
      label.textContent = "{" + node.label + "}";
      span.append(label);
    }
    span.title = node.kind + (node.label ? ", " + node.label : "");
    return span;
  }

  function buildTree(nodes) {
    const root = $("bt-tree");
    root.replaceChildren();
    bt.spans = [];
    bt.items = [];
    bt.leaf = null;
    const below = nodes.map(() => 0); // descendants of each node (parents come first)
    for (let i = nodes.length - 1; i > 0; i--) if (nodes[i].parent >= 0) below[nodes[i].parent] += below[i] + 1;
    const lists = []; // node index -> the <ul> of its options
    for (const node of nodes) {
      const li = document.createElement("li");
      const span = nodeSpan(node);
      bt.spans[node.index] = span;
      bt.items[node.index] = li;
      li.append(span);
      const parent = node.parent < 0 ? root : lists[node.parent];
      if (!parent) continue; // not a tree: never from the coach, which checks
      parent.append(li);
      if (below[node.index] > 0) {
        const more = document.createElement("span");
        more.className = "bt-more";
        more.textContent = "\u25b8 " + below[node.index] + " folded";
        const ul = document.createElement("ul");
        li.append(more, ul);
        lists[node.index] = ul;
      }
    }
    if (!bt.compactTouched) $("bt-compact").checked = nodes.length > 30;
  }

  function scrollToLeaf(span) {
    // keep the intention in sight in the tree's box, unless the user is looking elsewhere
    const box = $("bt-tree");
    if (performance.now() - bt.userScrolled < 5000) return;
    const top = span.offsetTop, bottom = top + span.offsetHeight;
    if (top < box.scrollTop || bottom > box.scrollTop + box.clientHeight) {
      box.scrollTop = Math.max(0, top - box.clientHeight / 3);
    }
  }

  function selectRobot(number) {
    bt.selected = number;
    if (tribots.last) renderTree(tribots.last);
  }

  function renderTabs(robots) {
    const tabs = $("bt-tabs");
    const wanted = robots.map((r) => "bt-tab-" + r.number);
    if (Array.from(tabs.children).map((b) => b.id).join() !== wanted.join()) {
      tabs.replaceChildren();
      for (const r of robots) {
        const b = document.createElement("button");
        b.id = "bt-tab-" + r.number;
        b.type = "button";
        b.setAttribute("role", "tab");
        b.addEventListener("click", () => selectRobot(r.number));
        tabs.append(b);
      }
    }
    for (const r of robots) {
      const b = $("bt-tab-" + r.number);
      const leaf = r.behavior ? r.behavior.split("/").pop() : "";
      const text = "#" + r.number + (r.tree ? "" : " (no tree)");
      if (b.dataset.text !== text + leaf) {
        b.dataset.text = text + leaf;
        b.replaceChildren(text);
        if (r.tree && leaf) {
          const s = document.createElement("span");
          s.className = "bt-leaf";
          s.textContent = leaf;
          b.append(s);
        }
      }
      b.disabled = !r.tree;
      b.title = r.tree ? r.behavior : "robot " + r.number + "'s behaviour has no behaviour tree";
      b.classList.toggle("selected", r.number === bt.selected);
      b.setAttribute("aria-selected", r.number === bt.selected ? "true" : "false");
    }
  }

  function renderTree(snapshot) {
    const robots = snapshot.robots.slice().sort((a, b) => a.number - b.number);
    for (const r of robots) noteChanges(r);
    const withTree = robots.filter((r) => r.tree);
    if (!robots.some((r) => r.number === bt.selected && r.tree) && withTree.length) bt.selected = withTree[0].number;
    renderTabs(robots);
    for (const row of $("robot-rows").rows) row.classList.toggle("bt-selected", row.id === "robot-" + snapshot.team + "-" + bt.selected);
    const robot = robots.find((r) => r.number === bt.selected);
    const status = $("bt-status");
    const json = $("bt-json");
    const info = tribots.tree;
    info.robot = robot ? robot.number : null;
    $("bt-title").textContent = robot ? "robot " + robot.number : "";
    if (robot) {
      json.href = "/api/robots/" + robot.number + "/behavior";
      json.classList.remove("hidden");
    } else json.classList.add("hidden");
    const activity = robot && robot.tree;
    const nodes = activity ? bt.structures[activity.version] : null;
    if (!activity || !nodes) {
      if (bt.shown !== null) {
        $("bt-tree").replaceChildren();
        bt.shown = null;
        bt.spans = [];
      }
      Object.assign(info, { version: null, nodes: 0, active: [], gained: [], lost: [], folded: 0 });
      if (!robot) status.textContent = withTree.length || robots.length ? "" : "no robot heard from yet";
      else if (!activity) status.textContent = "robot " + robot.number + "'s behaviour has no behaviour tree";
      else {
        status.textContent = bt.detail[robot.number] || "loading the tree\u2026";
        fetchStructure(robot.number);
      }
      return;
    }
    if (bt.shown !== activity.version) {
      buildTree(nodes);
      bt.shown = activity.version;
    }
    const c = bt.changes[robot.number];
    const now = performance.now();
    const recent = (m, i) => m && m.has(i) && now - m.get(i) < HOLD_MS;
    const onPath = new Set(activity.active);
    const compact = $("bt-compact").checked;
    const names = { active: [], gained: [], lost: [] };
    for (const node of nodes) {
      const span = bt.spans[node.index];
      if (!span) continue;
      let cls = "bt-node", mark = "\u00a0";
      const i = node.index;
      if (onPath.has(i)) {
        names.active.push(node.name);
        if (recent(c && c.gained, i)) {
          cls += " bt-active bt-gained";
          mark = "+";
          names.gained.push(node.name);
        } else {
          cls += " bt-active";
          mark = "*";
        }
      } else if (recent(c && c.lost, i)) {
        cls += " bt-lost";
        mark = "\u2212";
        names.lost.push(node.name);
      }
      if (span.className !== cls) span.className = cls;
      if (span.firstChild.textContent !== mark) span.firstChild.textContent = mark;
      const li = bt.items[i];
      const folded = compact && cls === "bt-node" && li.lastChild.tagName === "UL";
      if (li.classList.contains("bt-folded") !== folded) li.classList.toggle("bt-folded", folded);
    }
    const leafIndex = activity.active.length ? activity.active[activity.active.length - 1] : null;
    if (leafIndex !== bt.leaf && bt.spans[leafIndex]) {
      bt.leaf = leafIndex;
      scrollToLeaf(bt.spans[leafIndex]);
    }
    Object.assign(info, { version: activity.version, nodes: nodes.length, folded: $("bt-tree").querySelectorAll("li.bt-folded").length }, names);
    status.textContent = "cycle " + activity.cycle + ", " + activity.cycles + " cycles in the last state, " +
      fmtAge(robot.age_s) + " old" + (activity.truncated ? ", more changes than shown" : "");
  }

  $("bt-compact").addEventListener("change", () => {
    bt.compactTouched = true;
    if (tribots.last) renderTree(tribots.last);
  });
  for (const type of ["wheel", "touchstart", "mousedown", "keydown"]) {
    $("bt-tree").addEventListener(type, () => { bt.userScrolled = performance.now(); }, { passive: true });
  }

  $("robot-rows").addEventListener("click", (event) => {
    const row = event.target.closest("tr");
    const m = row && /^robot-\w+-(\d+)$/.exec(row.id);
    if (m) selectRobot(Number(m[1]));
  });

  function render(snapshot) {
    draw(snapshot);
    const score = snapshot.score || {};
    $("score-blue").textContent = String(score.blue ?? 0);
    $("score-yellow").textContent = String(score.yellow ?? 0);
    $("game-time").textContent = fmtTime(snapshot.time);
    $("half").textContent = snapshot.second_half ? "2nd half" : "1st half";
    $("mode").textContent = snapshot.mode;
    const teamName = $("team-name");
    teamName.textContent = snapshot.team;
    teamName.className = "team-" + snapshot.team;
    renderReferee(snapshot.referee);

    const robots = snapshot.robots.slice().sort((a, b) => a.number - b.number);
    syncRows($("robot-rows"), robots, (r) => "robot-" + r.team + "-" + r.number, fillRobotRow);
    const dirOrder = { robot_to_coach: 0, coach_to_robot: 1 };
    const links = snapshot.links.slice().sort((a, b) => a.robot - b.robot || dirOrder[a.direction] - dirOrder[b.direction]);
    syncRows($("link-rows"), links, (l) => "link-" + l.robot + "-" + l.direction, fillLinkRow);
    renderLinkControls(links);
    renderTree(snapshot);
  }

  // ---------------------------------------------------------------- strategy

  // The strategy panel: the team's parameters from /api/strategy; a change PUTs that one
  // parameter (the coach validates it, pushes it to the robots and logs it). window.tribots.strategy
  // holds the last parameters and version the page saw.
  const ST_FIELDS = ["pass_readiness", "aggressiveness", "defensive_line", "set_piece_distance", "kick_speed"];
  const ST_UNITS = { defensive_line: " m", set_piece_distance: " m", kick_speed: " m/s" };
  tribots.strategy = { version: null, parameters: null };

  function showStrategy(view) {
    tribots.strategy = { version: view.version, parameters: view.parameters };
    $("st-version").textContent = "v" + view.version;
    for (const f of ST_FIELDS) {
      const input = $("st-" + f);
      if (document.activeElement !== input) input.value = view.parameters[f];
      $("st-" + f + "-out").textContent = Number(view.parameters[f]).toFixed(2).replace(/\.?0+$/, "") + (ST_UNITS[f] || "");
    }
    if (document.activeElement !== $("st-formation")) $("st-formation").value = view.parameters.formation;
    const last = view.changes.length ? view.changes[view.changes.length - 1] : null;
    $("st-status").textContent = last
      ? "v" + last.version + " by " + last.source.split(" ")[0] + ": " + Object.entries(last.changes).map(([k, v]) => k + " " + v[0] + " \u2192 " + v[1]).join(", ")
      : "the defaults (never changed)";
  }

  async function loadStrategy() {
    try {
      const r = await fetch("/api/strategy");
      if (r.ok) showStrategy(await r.json());
    } catch (err) { /* the coach may have no strategy (a plain dashboard source) */ }
  }

  async function changeStrategy(name, value) {
    try {
      showStrategy(await send("PUT", "/api/strategy", { [name]: value }));
    } catch (err) {
      $("st-status").textContent = String(err.message || err);
      loadStrategy();
    }
  }

  for (const f of ST_FIELDS) {
    $("st-" + f).addEventListener("input", (e) => {
      $("st-" + f + "-out").textContent = e.target.value + (ST_UNITS[f] || "");
    });
    $("st-" + f).addEventListener("change", (e) => changeStrategy(f, Number(e.target.value)));
  }
  $("st-formation").addEventListener("change", (e) => changeStrategy("formation", e.target.value));
  setInterval(loadStrategy, 2000); // changes made elsewhere (REST, another page) show up

  // ---------------------------------------------------------------- referee by hand

  // start, stop and any set piece, POSTed to /api/referee: the coach sends them to its robots as
  // a RefBox's commands (for a game of real robots, or to step in)
  async function giveReferee(command, target) {
    try {
      const got = await send("POST", "/api/referee", { command, target });
      $("rf-status").textContent = "sent " + got.command + " (" + got.target + ")";
    } catch (err) {
      $("rf-status").textContent = String(err.message || err);
    }
  }
  for (const b of document.querySelectorAll("#referee-by-hand button[data-ref]")) {
    b.addEventListener("click", () => giveReferee(b.dataset.ref, "both"));
  }
  $("rf-give").addEventListener("click", () => {
    const piece = $("rf-piece").value;
    giveReferee(piece, piece === "DROP_BALL" || piece === "PARK" ? "both" : $("rf-target").value);
  });

  // ---------------------------------------------------------------- go

  if (window.ResizeObserver) new ResizeObserver(resize).observe(canvas.parentElement);
  window.addEventListener("resize", resize);
  resize();
  loadConfig();
  loadField();
  loadStrategy();
  connect();
})();
