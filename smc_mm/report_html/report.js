// report.html: one meshcat replay and its time series under one time cursor.
// window.smcReport exposes the state for the browser tests (case, time, cursor positions).
(function () {
  "use strict";
  const status = document.getElementById("status");
  const report = (window.smcReport = { ready: false, case: -1, time: 0, cursors: [] });

  async function inflate(id) {
    const text = document.getElementById(id).textContent.trim();
    const raw = atob(text);
    const bytes = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    return await new Response(stream).text();
  }

  function bytesOf(b64) {
    const raw = atob(b64);
    const out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    return out;
  }

  const pane = document.getElementById("meshcat-pane");
  const viewer = (window.viewer = new MeshCat.Viewer(pane));
  const THREE = MeshCat.THREE;
  // meshcat sizes its canvas to the window's height; the report's pane is shorter
  const paneSize = viewer.set_3d_pane_size.bind(viewer);
  viewer.set_3d_pane_size = (w, h) =>
    paneSize(w === undefined ? pane.clientWidth : w, h === undefined ? pane.clientHeight : h);
  viewer.set_3d_pane_size();
  const slider = document.getElementById("time");
  const label = document.getElementById("time-label");
  const select = document.getElementById("case");
  const follow = document.getElementById("follow");
  let data = null;
  let current = null;
  let plotDivs = [];
  let lastCursor = -1;
  let lastDraw = 0;
  const follower = window.smcFollower(viewer);

  function seekTo(t) {
    const a = viewer.animator;
    a.pause();
    t = Math.max(0, Math.min(current.duration, t));
    a.seek(t);
    a.display_progress(t);
    setCursor(t, true);
  }
  report.seek = seekTo;

  function setCursor(t, force) {
    report.time = t;
    slider.value = t;
    label.textContent = "t = " + (t + current.t0).toFixed(3) + " s";
    const now = performance.now();
    if (!force && now - lastDraw < 60) return;
    if (Math.abs(t - lastCursor) < 1e-9 && !force) return;
    lastDraw = now;
    lastCursor = t;
    const x = t + current.t0;
    report.cursors = [];
    for (const div of plotDivs) {
      Plotly.relayout(div, { "shapes[0].x0": x, "shapes[0].x1": x });
      report.cursors.push(x);
    }
  }

  function drawPlots(c) {
    const host = document.getElementById("plots");
    for (const div of plotDivs) Plotly.purge(div);
    host.innerHTML = "";
    plotDivs = [];
    for (const p of c.panels) {
      const div = document.createElement("div");
      div.className = "plot";
      div.id = "plot-" + p.id;
      host.appendChild(div);
      const traces = p.traces.map((tr) => ({
        x: tr.x, y: tr.y, name: tr.name, type: "scatter", mode: "lines",
        line: { color: tr.color, dash: tr.dash, width: tr.dash === "solid" ? 1.6 : 1 },
        legendgroup: tr.group, showlegend: tr.dash === "solid" || tr.group === tr.name,
        hovertemplate: "%{y:.4g}<extra>" + tr.name + "</extra>",
      }));
      const x = c.t0;
      const layout = {
        title: { text: p.title, font: { size: 13 }, x: 0.01, xanchor: "left" },
        margin: { l: 62, r: 8, t: 28, b: 34 },
        xaxis: { title: { text: "time [s]", standoff: 2 } },
        yaxis: { title: { text: p.yaxis } },
        hovermode: "x",
        legend: { font: { size: 11 } },
        shapes: [{ type: "line", xref: "x", yref: "paper", x0: x, x1: x, y0: 0, y1: 1,
                   line: { color: "#000", width: 1.5 } }],
      };
      Plotly.newPlot(div, traces, layout, { displaylogo: false, responsive: true });
      div.on("plotly_click", (ev) => {
        if (ev.points && ev.points.length) seekTo(ev.points[0].x - current.t0);
      });
      plotDivs.push(div);
    }
  }

  function loadCase(i) {
    const c = data.cases[i];
    current = c;
    viewer.handle_command({ type: "delete", path: "/meshcat/smc_mm" });
    for (const k of c.commands) viewer.handle_command_bytearray(bytesOf(data.commands[k]));
    viewer.animator.pause();
    slider.max = c.duration;
    slider.step = 1 / c.fps;
    follower.reset();
    drawPlots(c);
    report.case = i;
    select.value = String(i);
    for (const row of document.querySelectorAll("tr[data-case]")) {
      row.classList.toggle("current", row.dataset.case === String(i));
    }
    seekTo(0);
  }
  report.loadCase = loadCase;

  function followBase() {
    follower.step(follow.checked, current.base_node);
  }

  function tick() {
    if (current) {
      const a = viewer.animator;
      if (a.playing) setCursor(a.time, false);
      followBase();
      document.getElementById("play").textContent = a.playing ? "pause" : "play";
    }
    requestAnimationFrame(tick);
  }

  function sortable(table) {
    const heads = table.querySelectorAll("th");
    heads.forEach((th, col) => {
      th.addEventListener("click", () => {
        const body = table.tBodies[0];
        const rows = Array.from(body.rows);
        const dir = th.dataset.dir === "asc" ? -1 : 1;
        heads.forEach((h) => delete h.dataset.dir);
        th.dataset.dir = dir === 1 ? "asc" : "desc";
        const key = (r) => {
          const cell = r.cells[col];
          const v = cell.dataset.v !== undefined ? cell.dataset.v : cell.textContent;
          const n = parseFloat(v);
          return isNaN(n) ? v : n;
        };
        rows.sort((a, b) => {
          const x = key(a), y = key(b);
          if (typeof x === "number" && typeof y === "number") return dir * (x - y);
          return dir * String(x).localeCompare(String(y));
        });
        rows.forEach((r) => body.appendChild(r));
      });
    });
  }

  function openKept(caseId) {
    const i = data.cases.findIndex((c) => c.case_id === caseId);
    if (i < 0) return false;
    loadCase(i);
    window.scrollTo({ top: 0 });
    return true;
  }
  report.openKept = openKept;

  function drawSweep(sw) {
    const hover = (r) => sw.hover.map((k) => k + " = " + r[k]).join("<br>");
    for (const hm of sw.heatmaps) {
      const div = document.getElementById("heat-" + hm.id);
      const trace = {
        type: "heatmap", x: hm.x, y: hm.y, z: hm.z, colorscale: "Viridis",
        customdata: hm.text, hovertemplate: "%{customdata}<extra></extra>",
        colorbar: { title: { text: hm.unit } },
      };
      if (hm.show_values) { trace.texttemplate = "%{z:.3g}"; trace.textfont = { size: 11 }; }
      const traces = [trace];
      if (hm.marks.x.length) {
        traces.push({ type: "scatter", mode: "markers+text", x: hm.marks.x, y: hm.marks.y,
          text: hm.marks.text, textposition: "top center", hoverinfo: "skip",
          marker: { symbol: "circle-open", size: 16, color: "white", line: { width: 2 } },
          textfont: { color: "white", size: 10 }, showlegend: false });
      }
      Plotly.newPlot(div, traces, {
        title: { text: hm.title, font: { size: 13 } },
        xaxis: { title: { text: hm.xname }, type: "category" },
        yaxis: { title: { text: hm.yname }, type: "category" },
        margin: { l: 60, r: 10, t: 34, b: 46 },
      }, { displaylogo: false, responsive: true });
      div.on("plotly_click", (ev) => {
        const p = ev.points && ev.points[0];
        if (p && p.customdata && hm.kept) {
          const id = hm.kept[p.y + "|" + p.x];
          if (id) openKept(id);
        }
      });
    }
    if (sw.pareto) {
      const pr = sw.pareto;
      const div = document.getElementById("pareto");
      const rows = sw.rows;
      const pts = rows.filter((r) => r._x !== null && r._y !== null);
      const front = pts.filter((r) => r._front).sort((a, b) => a._x - b._x);
      Plotly.newPlot(div, [
        { type: "scatter", mode: "markers", name: "cases", x: pts.map((r) => r._x),
          y: pts.map((r) => r._y), text: pts.map(hover), customdata: pts.map((r) => r.case_id),
          hovertemplate: "%{text}<extra></extra>",
          marker: { color: pts.map((r) => (r._kept ? "#d62728" : "#999")), size: 7 } },
        { type: "scatter", mode: "lines+markers+text", name: "Pareto front",
          x: front.map((r) => r._x), y: front.map((r) => r._y), text: front.map((r) => r._label),
          customdata: front.map((r) => r.case_id), textposition: "top right",
          hovertemplate: "%{text}<extra></extra>", textfont: { size: 10 },
          line: { color: "#1f77b4" } },
      ], {
        title: { text: pr.title, font: { size: 13 } },
        xaxis: { title: { text: pr.xname }, type: "log" },
        yaxis: { title: { text: pr.yname }, type: "log" },
        margin: { l: 70, r: 10, t: 34, b: 46 },
        legend: { x: 1, xanchor: "right", y: 1 },
      }, { displaylogo: false, responsive: true });
      div.on("plotly_click", (ev) => {
        const p = ev.points && ev.points[0];
        if (p && p.customdata) openKept(p.customdata);
      });
    }
  }

  async function main() {
    await (async () => { (0, eval)(await inflate("plotly-gz")); })();
    data = JSON.parse(await inflate("report-data"));
    report.data = data;
    data.cases.forEach((c, i) => {
      const o = document.createElement("option");
      o.value = String(i);
      o.textContent = c.label;
      select.appendChild(o);
    });
    select.addEventListener("change", () => loadCase(parseInt(select.value, 10)));
    slider.addEventListener("input", () => seekTo(parseFloat(slider.value)));
    document.getElementById("play").addEventListener("click", () => {
      const a = viewer.animator;
      if (a.playing) a.pause(); else a.play();
    });
    for (const row of document.querySelectorAll("tr[data-case]")) {
      row.addEventListener("click", () => loadCase(parseInt(row.dataset.case, 10)));
    }
    for (const t of document.querySelectorAll("table.sortable")) sortable(t);
    for (const row of document.querySelectorAll("tr[data-kept]")) {
      row.addEventListener("click", () => openKept(row.dataset.kept));
    }
    if (data.sweep) drawSweep(data.sweep);
    if (data.cases.length) loadCase(0);
    requestAnimationFrame(tick);
    status.textContent = "";
    report.ready = true;
  }

  main().catch((err) => {
    status.textContent = "report failed to load: " + err;
    throw err;
  });
})();
