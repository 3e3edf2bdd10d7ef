// muav report page: reads the JSON in #report-data and builds the page of its kind with
// uPlot (plots) and three.js (the 3-D animation). Works offline: everything is inlined.
"use strict";

(function () {
  const page = JSON.parse(document.getElementById("report-data").textContent);
  const main = document.getElementById("main");

  // Okabe–Ito, as in the PNG figures; beyond seven lines the dash pattern changes.
  const PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];
  const DASHES = [[], [10, 6], [2, 5], [22, 6]];

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") e.textContent = v;
      else e.setAttribute(k, v);
    }
    for (const c of children || []) e.appendChild(c);
    return e;
  }

  function fmt(v, digits) {
    if (v === null || v === undefined || Number.isNaN(v)) return "—";
    if (typeof v !== "number") return String(v);
    if (Number.isInteger(v) && Math.abs(v) < 1e9 && digits === undefined) return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) return v.toExponential(digits === undefined ? 3 : digits);
    return v.toFixed(digits === undefined ? 4 : digits);
  }

  function table(id, head, rows) {
    const t = el("table", { id: id });
    t.appendChild(el("tr", {}, head.map((h) => el("th", { text: h }))));
    for (const r of rows) t.appendChild(el("tr", {}, r.map((c) => el("td", { text: c }))));
    return t;
  }

  for (const n of page.notes) document.getElementById("notes").appendChild(el("p", { text: n }));

  // ---- line plots (uPlot) -------------------------------------------------------------------

  // A vertical line at the animation time, drawn by every time-series plot.
  const cursorTime = { t: null };
  const timePlots = [];

  function timeLinePlugin() {
    return {
      hooks: {
        draw: [
          (u) => {
            if (cursorTime.t === null) return;
            const x = u.valToPos(cursorTime.t, "x", true);
            const ctx = u.ctx;
            ctx.save();
            ctx.strokeStyle = "rgba(200,0,0,0.75)";
            ctx.lineWidth = 1.5 * devicePixelRatio;
            ctx.beginPath();
            ctx.moveTo(x, u.bbox.top);
            ctx.lineTo(x, u.bbox.top + u.bbox.height);
            ctx.stroke();
            ctx.restore();
          },
        ],
      },
    };
  }

  // The vertical range of a plot: the data with 5 % margins; constant data get ±10 % around
  // their value (±1 around zero), as in the figures.
  function paddedRange(u, lo, hi) {
    if (lo === null || hi === null || !Number.isFinite(lo) || !Number.isFinite(hi)) return [0, 1];
    const mid = 0.5 * (lo + hi);
    const half = 0.5 * (hi - lo);
    if (half <= 1e-9 * Math.abs(mid) || half < 1e-100) {
      const h = mid === 0 ? 1 : 0.1 * Math.abs(mid);
      return [mid - h, mid + h];
    }
    return [mid - 1.1 * half, mid + 1.1 * half];
  }

  // Tick labels with as many decimals as the tick spacing needs.
  function tickLabels(u, splits) {
    if (splits.length < 2) return splits.map((v) => fmt(v));
    const step = Math.abs(splits[1] - splits[0]);
    const big = Math.max(...splits.map(Math.abs));
    if (big >= 1e5 || (big > 0 && big < 1e-3)) return splits.map((v) => (v === 0 ? "0" : v.toExponential(2)));
    const decimals = Math.min(8, Math.max(0, Math.ceil(-Math.log10(step) + 1e-9)));
    return splits.map((v) => v.toFixed(decimals));
  }

  // series: [{label, values, dashed}]; opts: {yRange: [lo, hi], width, height, sync}
  function linePlot(parent, title, xLabel, yLabel, xs, series, opts) {
    opts = opts || {};
    const box = el("div", { class: "plot" });
    if (title) box.appendChild(el("div", { class: "plot-title", text: title }));
    parent.appendChild(box);
    const many = series.length > PALETTE.length;
    const uSeries = [{ label: xLabel, value: (u, v) => fmt(v, 3) }].concat(
      series.map((s, i) => ({
        label: s.label,
        stroke: PALETTE[i % PALETTE.length],
        width: 2,
        dash: s.dashed ? [10, 6] : many ? DASHES[Math.floor(i / PALETTE.length) % DASHES.length] : [],
        value: (u, v) => fmt(v),
        spanGaps: false,
      }))
    );
    const width = opts.width || Math.max(380, parent.clientWidth - 10);
    const scales = { x: { time: false }, y: { range: opts.yRange ? () => opts.yRange : paddedRange } };
    const u = new uPlot(
      {
        width: width,
        height: opts.height || 220,
        scales: scales,
        series: uSeries,
        axes: [{ label: xLabel, values: tickLabels }, { label: yLabel, size: 78, values: tickLabels }],
        cursor: opts.sync ? { sync: { key: opts.sync } } : {},
        legend: { live: true },
        plugins: opts.timeLine ? [timeLinePlugin()] : [],
      },
      [xs].concat(series.map((s) => s.values)),
      box
    );
    u.root.dataset.series = series.map((s) => s.label).join("|");
    if (opts.timeLine) timePlots.push(u);
    return u;
  }

  // ---- heatmaps (uPlot axes and cursor, cells drawn in its draw hook) -----------------------

  const RDBU = ["#053061", "#2166ac", "#4393c3", "#92c5de", "#d1e5f0", "#f7f7f7", "#fddbc7", "#f4a582", "#d6604d", "#b2182b", "#67001f"];
  const VIRIDIS = ["#440154", "#472d7b", "#3b528b", "#2c728e", "#21908c", "#27ad81", "#5dc863", "#aadc32", "#fde725"];

  function hexRgb(h) {
    return [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16));
  }

  function colourAt(anchors, t) {
    t = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0));
    const s = t * (anchors.length - 1);
    const k = Math.min(Math.floor(s), anchors.length - 2);
    const f = s - k;
    const a = hexRgb(anchors[k]);
    const b = hexRgb(anchors[k + 1]);
    const c = a.map((p, i) => Math.round(p + f * (b[i] - p)));
    return "rgb(" + c.join(",") + ")";
  }

  function edges(grid) {
    const n = grid.length;
    if (n === 1) {
      const h = grid[0] === 0 ? 0.5 : 0.5 * Math.abs(grid[0]);
      return [grid[0] - h, grid[0] + h];
    }
    const e = [grid[0] - 0.5 * (grid[1] - grid[0])];
    for (let i = 0; i + 1 < n; i++) e.push(0.5 * (grid[i] + grid[i + 1]));
    e.push(grid[n - 1] + 0.5 * (grid[n - 1] - grid[n - 2]));
    return e;
  }

  // h: {x, y, values (row-major, y slow), marked, x_label, y_label, value_label,
  //     x_names, y_names, diverging, mark_label}; describe(i, j) → hover text
  function heatmap(parent, h, describe) {
    const xe = edges(h.x);
    const ye = edges(h.y);
    const finite = h.values.filter((v, k) => Number.isFinite(v) && !(h.marked && h.marked[k]));
    const all = finite.length ? finite : h.values.filter(Number.isFinite);
    let lo = Math.min(...all);
    let hi = Math.max(...all);
    if (!all.length) [lo, hi] = [0, 1];
    let colour;
    if (h.diverging) {
      const lim = Math.max(Math.abs(lo), Math.abs(hi)) || 1;
      [lo, hi] = [-lim, lim];
      colour = (v) => colourAt(RDBU, (v - lo) / (hi - lo));
    } else {
      if (hi <= lo) hi = lo + 1;
      colour = (v) => colourAt(VIRIDIS, (v - lo) / (hi - lo));
    }
    const nx = h.x.length;
    const named = (names, grid) =>
      names && names.length
        ? { splits: () => grid, values: (u, splits) => splits.map((s) => names[grid.indexOf(s)] || "") }
        : {};
    const hover = el("div", { id: "hover", text: "Move over the map for a cell's value." });
    const box = el("div", { class: "card" });
    parent.appendChild(box);
    const size = Math.min(900, Math.max(420, parent.clientWidth - 40));
    const u = new uPlot(
      {
        width: size,
        height: Math.round(size * 0.72),
        scales: { x: { time: false, range: () => [xe[0], xe[xe.length - 1]] }, y: { range: () => [ye[0], ye[ye.length - 1]] } },
        series: [{}, { label: h.value_label, stroke: "transparent", points: { show: false } }],
        legend: { show: false },
        axes: [
          Object.assign({ label: h.x_label, rotate: h.x_names && h.x_names.length ? -60 : 0, size: h.x_names && h.x_names.length ? 90 : 50 }, named(h.x_names, h.x)),
          Object.assign({ label: h.y_label, size: h.y_names && h.y_names.length ? 90 : 70 }, named(h.y_names, h.y)),
        ],
        cursor: { drag: { x: true, y: true }, points: { show: false } },
        hooks: {
          draw: [
            (u) => {
              const ctx = u.ctx;
              ctx.save();
              for (let k = 0; k < h.values.length; k++) {
                const i = k % nx;
                const j = Math.floor(k / nx);
                const x0 = u.valToPos(xe[i], "x", true);
                const x1 = u.valToPos(xe[i + 1], "x", true);
                const y0 = u.valToPos(ye[j], "y", true);
                const y1 = u.valToPos(ye[j + 1], "y", true);
                ctx.fillStyle = Number.isFinite(h.values[k]) ? colour(h.values[k]) : "#9e9e9e";
                ctx.fillRect(Math.min(x0, x1), Math.min(y0, y1), Math.abs(x1 - x0) + 0.5, Math.abs(y1 - y0) + 0.5);
                if (h.marked && h.marked[k]) {
                  const r = Math.max(2, 0.28 * Math.min(Math.abs(x1 - x0), Math.abs(y1 - y0)));
                  ctx.beginPath();
                  ctx.arc(0.5 * (x0 + x1), 0.5 * (y0 + y1), r, 0, 2 * Math.PI);
                  ctx.fillStyle = "#fff";
                  ctx.fill();
                  ctx.lineWidth = Math.max(1, r / 3);
                  ctx.strokeStyle = "#000";
                  ctx.stroke();
                }
              }
              ctx.restore();
            },
          ],
          setCursor: [
            (u) => {
              const { left, top } = u.cursor;
              if (left === undefined || left < 0) return;
              const xv = u.posToVal(left, "x");
              const yv = u.posToVal(top, "y");
              const i = xe.findIndex((e, k) => k + 1 < xe.length && xv >= e && xv < xe[k + 1]);
              const j = ye.findIndex((e, k) => k + 1 < ye.length && yv >= e && yv < ye[k + 1]);
              if (i >= 0 && j >= 0) hover.textContent = describe(i, j, j * nx + i);
            },
          ],
        },
      },
      [[h.x[0], h.x[h.x.length - 1]], [null, null]],
      box
    );
    u.root.dataset.series = "heatmap";
    box.appendChild(colourScale(lo, hi, h.diverging ? RDBU : VIRIDIS, h.value_label, h.marked && h.marked.some((m) => m) ? h.mark_label : null));
    box.appendChild(hover);
    return u;
  }

  function colourScale(lo, hi, anchors, label, markLabel) {
    const c = el("canvas", { width: 240, height: 14 });
    const ctx = c.getContext("2d");
    for (let x = 0; x < 240; x++) {
      ctx.fillStyle = colourAt(anchors, x / 239);
      ctx.fillRect(x, 0, 1, 14);
    }
    const parts = [el("span", { text: label + ": " + fmt(lo, 3) }), c, el("span", { text: fmt(hi, 3) })];
    if (markLabel) parts.push(el("span", { text: "  ◯ " + markLabel }));
    return el("div", { class: "scale" }, parts);
  }

  // ---- 3-D animation (three.js) -------------------------------------------------------------

  function animation(parent, a, onFrame) {
    const card = el("div", { class: "card", id: "scene-card" });
    parent.appendChild(card);
    const canvas = el("canvas", { id: "scene" });
    card.appendChild(canvas);
    const play = el("button", { id: "play", text: "Play" });
    const speed = el("select", { id: "speed" }, [0.1, 0.25, 0.5, 1, 2, 4].map((s) => el("option", { value: s, text: s + "×" })));
    speed.value = "1";
    const slider = el("input", { id: "time", type: "range", min: 0, max: a.t.length - 1, step: 1, value: 0 });
    const readout = el("span", { class: "readout", id: "readout" });
    card.appendChild(el("div", { class: "controls" }, [play, el("label", { text: "speed " }, [speed]), slider, readout]));
    card.appendChild(el("div", { class: "legend-note", text: "Drag to orbit, scroll to zoom, right-drag to pan. Grey: vehicle and rotors; blue: arm links; orange: tip and its trail; red arrow: contact force on the tip." }));

    let renderer;
    try {
      renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      card.insertBefore(el("p", { text: "This browser offers no WebGL: the 3-D view is not available." }), canvas);
      return null;
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f6f8);
    const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.AmbientLight(0xffffff, 0.7));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, -4, 6);
    scene.add(sun);

    const np = a.n_points;
    const P = (k, p) => new THREE.Vector3(a.points[3 * (k * np + p)], a.points[3 * (k * np + p) + 1], a.points[3 * (k * np + p) + 2]);
    // Scene extent: every point of the run.
    const lo = new THREE.Vector3(Infinity, Infinity, Infinity);
    const hi = new THREE.Vector3(-Infinity, -Infinity, -Infinity);
    for (let k = 0; k < a.t.length; k++)
      for (let p = 0; p < np; p++) {
        const v = P(k, p);
        lo.min(v);
        hi.max(v);
      }
    const centre = lo.clone().add(hi).multiplyScalar(0.5);
    const span = Math.max(hi.clone().sub(lo).length(), 4 * a.body_radius, 0.5);

    const grid = new THREE.GridHelper(Math.ceil(2 * span), Math.ceil(2 * span) * 4, 0xb0b0b0, 0xdddddd);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(centre.x, centre.y, Math.min(0, lo.z - 0.05));
    scene.add(grid);
    scene.add(new THREE.AxesHelper(0.3));

    if (a.wall) {
      const n = new THREE.Vector3(...a.wall.normal).normalize();
      const wall = new THREE.Mesh(
        new THREE.PlaneGeometry(1.5 * span, 1.5 * span),
        new THREE.MeshStandardMaterial({ color: 0x8899aa, transparent: true, opacity: 0.22, side: THREE.DoubleSide, depthWrite: false })
      );
      wall.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
      const foot = new THREE.Vector3(...a.wall.point);
      foot.add(centre.clone().sub(foot).projectOnPlane(n));
      wall.position.copy(foot);
      scene.add(wall);
    }

    const surfaceMaterial = new THREE.MeshStandardMaterial({ color: 0x8899aa, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false });
    for (const s of a.surfaces || []) {
      let mesh;
      const p = new THREE.Vector3(...s.point);
      if (s.kind === "sphere") {
        mesh = new THREE.Mesh(new THREE.SphereGeometry(s.radius, 32, 20), surfaceMaterial);
      } else if (s.kind === "cylinder") {
        mesh = new THREE.Mesh(new THREE.CylinderGeometry(s.radius, s.radius, 1.5 * span, 40, 1, true), surfaceMaterial);
        const u = new THREE.Vector3(...s.direction).normalize();
        mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), u);
        p.add(centre.clone().sub(p).projectOnVector(u));
      } else if (s.kind === "box") {
        const h = s.half_extents;
        mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]), surfaceMaterial);
        const m = new THREE.Matrix4();
        const c = s.axes;
        m.set(c[0], c[3], c[6], 0, c[1], c[4], c[7], 0, c[2], c[5], c[8], 0, 0, 0, 0, 1);
        mesh.quaternion.setFromRotationMatrix(m);
      } else {
        const n = new THREE.Vector3(...s.direction).normalize();
        mesh = new THREE.Mesh(new THREE.PlaneGeometry(1.5 * span, 1.5 * span), surfaceMaterial);
        mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
        p.add(centre.clone().sub(p).projectOnPlane(n));
      }
      mesh.position.copy(p);
      scene.add(mesh);
    }

    // The vehicle: a body box and the rotor discs, posed by the base position and quaternion.
    const vehicle = new THREE.Group();
    const grey = new THREE.MeshStandardMaterial({ color: 0x555555, metalness: 0.2, roughness: 0.6 });
    const r = a.body_radius;
    vehicle.add(new THREE.Mesh(new THREE.BoxGeometry(0.5 * r, 0.5 * r, 0.18 * r), grey));
    for (const rp of a.rotors) {
      const hub = new THREE.Vector3(...rp);
      const boom = new THREE.Mesh(new THREE.CylinderGeometry(0.03 * r, 0.03 * r, hub.length(), 8), grey);
      boom.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), hub.clone().normalize());
      boom.position.copy(hub.clone().multiplyScalar(0.5));
      vehicle.add(boom);
      const disc = new THREE.Mesh(
        new THREE.CylinderGeometry(a.rotor_radius, a.rotor_radius, 0.01 * r, 32),
        new THREE.MeshStandardMaterial({ color: 0x333333, transparent: true, opacity: 0.45 })
      );
      disc.rotation.x = Math.PI / 2;
      disc.position.copy(hub);
      vehicle.add(disc);
    }
    scene.add(vehicle);

    const blue = new THREE.MeshStandardMaterial({ color: 0x0072b2 });
    const links = a.segments.map(() => {
      const m = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 12), blue);
      scene.add(m);
      return m;
    });
    const joints = a.joint_points.map(() => {
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.035 * r, 16, 12), blue);
      scene.add(m);
      return m;
    });
    const tip = new THREE.Mesh(new THREE.SphereGeometry(0.05 * r, 20, 14), new THREE.MeshStandardMaterial({ color: 0xd55e00 }));
    scene.add(tip);
    const trailPos = new Float32Array(3 * a.t.length);
    for (let k = 0; k < a.t.length; k++) trailPos.set(P(k, a.tip_point).toArray(), 3 * k);
    const trailGeo = new THREE.BufferGeometry();
    trailGeo.setAttribute("position", new THREE.BufferAttribute(trailPos, 3));
    scene.add(new THREE.Line(trailGeo, new THREE.LineBasicMaterial({ color: 0xd55e00 })));
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xcc0000);
    scene.add(arrow);

    camera.position.copy(centre.clone().add(new THREE.Vector3(-0.7 * span, -1.2 * span, 0.55 * span)));
    const controls = new THREE.OrbitControls(camera, canvas);
    controls.target.copy(centre);
    controls.update();

    const Y = new THREE.Vector3(0, 1, 0);
    function setFrame(k) {
      vehicle.position.copy(P(k, 0));
      vehicle.quaternion.set(a.base_quat[4 * k], a.base_quat[4 * k + 1], a.base_quat[4 * k + 2], a.base_quat[4 * k + 3]);
      a.segments.forEach(([p, q], s) => {
        const from = P(k, p);
        const d = P(k, q).sub(from);
        const len = Math.max(d.length(), 1e-6);
        const m = links[s];
        m.scale.set(0.022 * r, len, 0.022 * r);
        m.quaternion.setFromUnitVectors(Y, d.clone().divideScalar(len));
        m.position.copy(from.add(d.multiplyScalar(0.5)));
      });
      a.joint_points.forEach((p, s) => joints[s].position.copy(P(k, p)));
      const tp = P(k, a.tip_point);
      tip.position.copy(tp);
      trailGeo.setDrawRange(0, k + 1);
      const f = a.force ? a.force[k] : 0;
      const fd = a.force_directions;
      if ((a.wall || fd) && f > 1e-6) {
        const dir = fd ? new THREE.Vector3(fd[3 * k], fd[3 * k + 1], fd[3 * k + 2]) : new THREE.Vector3(...a.force_direction);
        arrow.visible = true;
        arrow.position.copy(tp);
        arrow.setDirection(dir);
        const len = (0.5 * r * f) / a.force_scale;
        arrow.setLength(len, 0.3 * len, 0.15 * len);
      } else arrow.visible = false;
      readout.textContent = "t = " + a.t[k].toFixed(3) + " s";
      onFrame(a.t[k]);
    }

    function resize() {
      const w = canvas.clientWidth;
      const h = canvas.clientHeight;
      if (canvas.width !== Math.round(w * renderer.getPixelRatio()) || canvas.height !== Math.round(h * renderer.getPixelRatio())) {
        renderer.setSize(w, h, false);
        camera.aspect = w / h;
        camera.updateProjectionMatrix();
      }
    }

    let playing = false;
    let simTime = a.t[0];
    let last = null;
    let frame = 0;
    function show(k) {
      frame = k;
      slider.value = k;
      simTime = a.t[k];
      setFrame(k);
    }
    function tick(now) {
      if (playing) {
        if (last !== null) simTime += ((now - last) / 1000) * parseFloat(speed.value);
        last = now;
        if (simTime >= a.t[a.t.length - 1]) {
          simTime = a.t[a.t.length - 1];
          playing = false;
          play.textContent = "Play";
        }
        let k = frame;
        while (k + 1 < a.t.length && a.t[k + 1] <= simTime) k++;
        if (k !== frame) {
          frame = k;
          slider.value = k;
          setFrame(k);
        }
      }
      resize();
      controls.update();
      renderer.render(scene, camera);
      requestAnimationFrame(tick);
    }
    play.addEventListener("click", () => {
      playing = !playing;
      last = null;
      if (playing && frame >= a.t.length - 1) show(0);
      play.textContent = playing ? "Pause" : "Play";
    });
    slider.addEventListener("input", () => {
      playing = false;
      play.textContent = "Play";
      show(parseInt(slider.value, 10));
    });
    show(0);
    requestAnimationFrame(tick);
    return { show: show };
  }

  // ---- the three kinds ---------------------------------------------------------------------

  function simulatePage(d) {
    const row = el("div", { class: "row" });
    main.appendChild(row);
    let redrawQueued = false;
    const onFrame = (t) => {
      cursorTime.t = t;
      if (!redrawQueued) {
        redrawQueued = true;
        requestAnimationFrame(() => {
          redrawQueued = false;
          timePlots.forEach((u) => u.redraw(false, false));
        });
      }
    };
    // The 3-D view and, under it, the measured and predicted values stay in view beside
    // the plots.
    const side = el("div", { id: "side-col" });
    row.appendChild(side);
    const plots = el("div", { class: "card", id: "plots-card" });
    const anim = animation(side, d.animation, onFrame);
    row.appendChild(plots);
    for (const p of d.plots) {
      const series = p.series.map((s) => ({ label: s.label, values: d.columns[s.column], dashed: s.dashed }));
      linePlot(plots, p.title, "t [s]", p.y_label, d.t, series, { sync: "time", timeLine: true, height: 190 });
    }
    if (anim) {
      // Clicking a plot moves the animation to that time.
      timePlots.forEach((u) =>
        u.over.addEventListener("click", () => {
          const t = u.posToVal(u.cursor.left, "x");
          let k = 0;
          while (k + 1 < d.animation.t.length && d.animation.t[k + 1] <= t) k++;
          anim.show(k);
        })
      );
    }
    side.appendChild(
      el("div", { class: "card", id: "summary-card" }, [
        el("h2", { text: "Measured and predicted" }),
        table(
          "summary-table",
          ["quantity", "measured", "predicted", "unit"],
          d.summary.map((r) => [r.quantity, fmt(r.measured), r.predicted === null ? "—" : fmt(r.predicted), r.unit])
        ),
      ])
    );
  }

  function lyapunovPage(d) {
    main.appendChild(el("h2", { text: "Convergence of the running estimates" }));
    const conv = el("div", { class: "card" });
    main.appendChild(conv);
    const series = d.exponents.map((values, i) => ({ label: d.labels[i], values: values }));
    linePlot(conv, "", "t [s]", "λ [1/s]", d.t, series, { yRange: d.y_range, height: 380 });
    conv.appendChild(el("div", { class: "legend-note", text: "Click a legend entry to hide or show an exponent; drag to zoom, double-click to zoom out. The vertical range leaves out the first " + fmt(d.y_range_from, 2) + " s." }));
    main.appendChild(el("h2", { text: "Spectrum" }));
    main.appendChild(
      el("div", { class: "card" }, [
        table(
          "spectrum-table",
          ["exponent", "value [1/s]", "dominant state", "largest weights"],
          d.table.map((r) => [r.name, fmt(r.value, 6), r.dominant, r.weights])
        ),
        el("p", { id: "sum-trace", text: "Sum of the exponents " + fmt(d.sum, 6) + " 1/s; time-averaged trace of the Jacobian " + (d.trace === null ? "not computed" : fmt(d.trace, 6) + " 1/s") + "; Kaplan–Yorke dimension " + fmt(d.kaplan_yorke, 4) + "." }),
      ])
    );
    if (d.attribution) {
      main.appendChild(el("h2", { text: "Attribution: weight of each state in each exponent's Lyapunov vector" }));
      const h = d.attribution;
      heatmap(main, h, (i, j, k) => h.x_names[i] + " in " + h.y_names[j] + ": weight " + fmt(h.values[k], 3));
    }
  }

  function sweepPage(d) {
    main.appendChild(el("h2", { text: "Stability map" }));
    const h = d.map;
    heatmap(main, h, (i, j, k) => {
      const lost = d.lost_control_s[k];
      return h.x_label + " = " + fmt(h.x[i], 4) + ", " + h.y_label + " = " + fmt(h.y[j], 4) + ": λ1 = " + fmt(h.values[k], 4) + " 1/s" + (lost === null ? "" : ", lost control at t = " + fmt(lost, 3) + " s");
    });
  }

  if (page.kind === "simulate") simulatePage(page.data);
  else if (page.kind === "lyapunov") lyapunovPage(page.data);
  else sweepPage(page.data);
})();
