// The tribots coach dashboard page: draws the field from above and fills the robot and link
// tables from the snapshots pushed over /ws (reconnecting with back-off when the link drops).
// Plain JavaScript, no libraries. For tests, window.tribots holds the number of snapshots
// received (frames) and the last one (last); each robot row has the id robot-<team>-<number>
// and its believed position in data-x / data-y.
"use strict";

(function () {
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
    setCell(c[5], r.cycles + " / " + r.deadline_misses, r.deadline_misses > 0 ? "bad" : "");
    setCell(c[6], r.compute_ms_p50.toFixed(1) + " / " + r.compute_ms_p99.toFixed(1), "");
  }

  function fillLinkRow(row, l) {
    const c = cells(row, 7);
    setCell(c[0], String(l.robot), "");
    setCell(c[1], l.direction === "robot_to_coach" ? "robot \u2192 coach" : "coach \u2192 robot", "left");
    setCell(c[2], String(l.sent), "");
    setCell(c[3], String(l.delivered), "");
    setCell(c[4], String(l.dropped_by_impairment), l.dropped_by_impairment > 0 ? "bad" : "");
    setCell(c[5], String(l.rejected), l.rejected > 0 ? "bad" : "");
    setCell(c[6], String(l.retransmitted), "");
  }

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
  }

  // ---------------------------------------------------------------- go

  if (window.ResizeObserver) new ResizeObserver(resize).observe(canvas.parentElement);
  window.addEventListener("resize", resize);
  resize();
  loadConfig();
  loadField();
  connect();
})();
