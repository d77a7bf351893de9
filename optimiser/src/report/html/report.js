// report.html's charts, drawn with uPlot from the data the optimiser embedded (#report-data).
// Each study's charts are kept in window.report.studies[i] (the browser test reads them).
(function () {
  'use strict';
  const DATA = JSON.parse(document.getElementById('report-data').textContent);
  const ST = DATA.style;
  const report = (window.report = { studies: [] });

  // ---- helpers ----
  function decode(e) {
    // Quantised values, second differences (see html.rs).
    const out = new Array(e.d.length);
    let acc = 0,
      slope = 0;
    for (let i = 0; i < e.d.length; i++) {
      slope += e.d[i];
      acc += slope;
      out[i] = acc * e.s;
    }
    return out;
  }
  function num(v, digits) {
    if (v == null || !isFinite(v)) return '-';
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-4 || a >= 1e9)) return v.toExponential((digits || 5) - 1);
    return Number(v.toPrecision(digits || 5)).toString();
  }
  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text != null) e.textContent = text;
    return e;
  }
  function withUnit(name, unit) {
    return unit ? name + ' (' + unit + ')' : name;
  }
  function width(box) {
    return Math.max(320, Math.min(1100, box.clientWidth || 900));
  }
  function extent(values, pad, log) {
    let lo = Infinity,
      hi = -Infinity;
    for (const v of values) {
      if (v == null || !isFinite(v) || (log && v <= 0)) continue;
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
    if (!isFinite(lo)) return [0, 1];
    if (log) return [lo / 1.1, hi * 1.1];
    const p = hi > lo ? pad * (hi - lo) : Math.abs(lo) * 0.1 || 1;
    return [lo - p, hi + p];
  }
  // Log scale only when the values span a decade or more (else a log axis has no ticks).
  function spansDecade(values) {
    const [lo, hi] = extent(values, 0, true);
    return lo > 0 && hi / lo >= 10;
  }

  // Wheel zooms the x axis about the cursor; shift-drag pans it; drag zooms; double click resets.
  function zoomPan() {
    return {
      hooks: {
        ready: (u) => {
          const over = u.over;
          over.addEventListener('wheel', (e) => {
            e.preventDefault();
            const { min, max } = u.scales.x;
            const at = u.posToVal(e.offsetX, 'x');
            const f = e.deltaY < 0 ? 0.8 : 1.25;
            u.setScale('x', { min: at - (at - min) * f, max: at + (max - at) * f });
          });
          over.addEventListener('mousedown', (e) => {
            if (!e.shiftKey) return;
            const x0 = e.clientX,
              { min, max } = u.scales.x,
              per = (max - min) / u.bbox.width * devicePixelRatio;
            const move = (m) => {
              const dx = (m.clientX - x0) * per;
              u.setScale('x', { min: min - dx, max: max - dx });
            };
            const up = () => {
              document.removeEventListener('mousemove', move);
              document.removeEventListener('mouseup', up);
            };
            document.addEventListener('mousemove', move);
            document.addEventListener('mouseup', up);
          });
        },
      },
    };
  }
  const noShiftDrag = {
    bind: {
      mousedown: (u, t, handler) => (e) => {
        if (!e.shiftKey) handler(e);
        return null;
      },
    },
  };

  // A marker path builder for scatter series (mode 2): each point drawn as `shape`.
  function marker(shape, size) {
    return (u, si) => {
      const d = u.data[si];
      const stroke = new Path2D(),
        fill = new Path2D();
      const r = (size / 2) * devicePixelRatio;
      for (let i = 0; i < d[0].length; i++) {
        if (d[0][i] == null || d[1][i] == null) continue;
        const x = u.valToPos(d[0][i], 'x', true),
          y = u.valToPos(d[1][i], 'y', true);
        if (shape === 'cross') {
          stroke.moveTo(x - r, y - r);
          stroke.lineTo(x + r, y + r);
          stroke.moveTo(x - r, y + r);
          stroke.lineTo(x + r, y - r);
        } else if (shape === 'triangle') {
          fill.moveTo(x, y - r);
          fill.lineTo(x + r, y + r * 0.8);
          fill.lineTo(x - r, y + r * 0.8);
          fill.closePath();
        } else {
          fill.moveTo(x + r, y);
          fill.arc(x, y, r, 0, 2 * Math.PI);
        }
      }
      return shape === 'cross' ? { stroke: stroke, fill: null } : { stroke: fill, fill: fill };
    };
  }
  function scatterSeries(label, role, size, hollow) {
    return {
      label: label,
      facets: [{ scale: 'x', auto: false }, { scale: 'y', auto: false }],
      stroke: role.marker,
      fill: hollow ? null : role.marker,
      width: role.shape === 'cross' ? 3 : 1.5,
      paths: marker(role.shape, size),
      points: { show: false },
    };
  }

  // ---- time histories: passive against optimum (and reference), one output at a time ----
  function historiesChart(box, st, h) {
    box.appendChild(el('h3', {}, 'Time histories'));
    box.appendChild(
      el('p', { class: 'hint' }, 'Drag to zoom, mouse wheel to zoom about the cursor, shift-drag to pan, double click to show all. The values under the cursor are in the legend.' + (h.bucket > 1 ? ' Kept as the lowest and highest of every ' + h.bucket + ' samples.' : ''))
    );
    const pick = el('select', { 'aria-label': 'output', class: 'output' });
    h.names.forEach((n, j) => pick.appendChild(el('option', { value: j }, n + ': ' + h.labels[j] + (h.units[j] ? ' [' + h.units[j] + ']' : ''))));
    box.appendChild(pick);
    const holder = el('div', { class: 'chart' });
    box.appendChild(holder);
    const cache = {};
    const column = (which, j) => {
      const key = which + j;
      if (!(key in cache)) cache[key] = h[which] ? decode(h[which][j]) : null;
      return cache[key];
    };
    const kinds = [
      ['passive', 'passive (FMU start values)', ST.passive],
      ['optimum', st.front ? 'compromise' : 'optimum', ST.optimum],
      ['reference', h.reference_label || 'reference', ST.reference],
    ].filter((k) => h[k[0]]);
    let u = null;
    const draw = (j) => {
      const data = [h.t].concat(kinds.map((k) => column(k[0], j)));
      const opts = {
        width: width(box),
        height: 360,
        title: h.names[j] + ': ' + h.labels[j],
        scales: { x: { time: false } },
        axes: [{ label: 't (s)' }, { label: withUnit(h.names[j], h.units[j]), size: 70 }],
        series: [{ label: 't (s)', value: (u, v) => num(v, 6) }].concat(
          kinds.map((k) => ({ label: k[1], stroke: k[2].color, width: 1.5, value: (u, v) => num(v, 6) }))
        ),
        cursor: noShiftDrag,
        plugins: [zoomPan()],
      };
      if (u) u.destroy();
      u = new uPlot(opts, data, holder);
      st.histories = u;
      st.historyOutput = h.names[j];
    };
    pick.addEventListener('change', () => draw(+pick.value));
    draw(0);
    st.showOutput = (name) => {
      const j = h.names.indexOf(name);
      if (j >= 0) {
        pick.value = j;
        draw(j);
      }
      return j >= 0;
    };
  }

  // ---- the Pareto front: hover shows a design, a click its histories beside the compromise's ----
  function frontChart(box, st, s) {
    const f = s.front;
    box.appendChild(el('h3', {}, 'Pareto front'));
    const traced = f.traced ? f.traced.designs : [];
    box.appendChild(
      el('p', { class: 'hint' }, f.points.length + ' feasible non-dominated designs. Hover a design to see it; click to see its time histories beside the compromise\'s (held for the ' + traced.length + ' ringed designs: the extremes, the compromise and designs spread along the front).')
    );
    const row = el('div', { class: 'pair' });
    const holder = el('div', { class: 'chart' });
    const tip = el('div', { class: 'tip', id: 'tip-' + st.index });
    tip.textContent = 'Hover a design of the front.';
    row.appendChild(holder);
    row.appendChild(tip);
    box.appendChild(row);
    const xs = f.points.map((p) => p.objectives[0]),
      ys = f.points.map((p) => p.objectives[1]);
    const marks = s.marks.filter((m) => m.role !== 'optimum' && m.point.objectives.length >= 2);
    const allX = xs.concat(marks.map((m) => m.point.objectives[0])),
      allY = ys.concat(marks.map((m) => m.point.objectives[1]));
    const comp = f.compromise;
    const data = [null, [xs, ys], [traced.map((d) => xs[d]), traced.map((d) => ys[d])], [comp == null ? [] : [xs[comp]], comp == null ? [] : [ys[comp]]], [[], []]];
    const series = [
      null,
      scatterSeries('front', ST.front, 7),
      scatterSeries('histories held', { marker: '#000000', shape: 'circle' }, 13, true),
      scatterSeries('compromise', ST.optimum, 16),
      scatterSeries('picked', ST.picked, 12),
    ];
    for (const m of marks) {
      data.push([[m.point.objectives[0]], [m.point.objectives[1]]]);
      series.push(scatterSeries(m.label + (m.point.feasible ? '' : ' (infeasible)'), ST[m.role], 14));
    }
    const rx = extent(allX, 0.06),
      ry = extent(allY, 0.06);
    const u = new uPlot(
      {
        mode: 2,
        width: Math.min(760, width(box)),
        height: 480,
        scales: { x: { time: false, range: () => rx }, y: { range: () => ry } },
        axes: [{ label: f.axes[0] }, { label: f.axes[1], size: 80 }],
        series: series,
        legend: { live: false },
        cursor: { drag: { x: false, y: false }, points: { show: false } },
      },
      data,
      holder
    );
    st.front = u;
    // The nearest front design to the cursor, within 12 px.
    const nearest = (left, top, only) => {
      let best = null,
        dist = only ? Infinity : 144;
      for (const i of only || f.points.map((_, k) => k)) {
        const dx = u.valToPos(xs[i], 'x') - left,
          dy = u.valToPos(ys[i], 'y') - top;
        if (dx * dx + dy * dy < dist) {
          best = i;
          dist = dx * dx + dy * dy;
        }
      }
      return best;
    };
    const describe = (i) => {
      const p = f.points[i];
      const lines = ['design ' + (i + 1) + ' of ' + f.points.length + (i === comp ? ' (the compromise)' : '')];
      s.params.forEach((n, k) => lines.push(n + ' = ' + num(p.params[k], 7) + (s.param_units[k] ? ' ' + s.param_units[k] : '')));
      f.objectives.forEach((o, k) => lines.push(o + ' = ' + num(p.objectives[k], 6)));
      for (const m of p.metrics) if (f.objectives.indexOf(m[0]) < 0) lines.push(m[0] + ' = ' + num(m[1], 6));
      for (const c of p.constraints) lines.push(c[0] + ': ' + num(c[1], 6) + ' (margin ' + num(c[2], 4) + ')');
      return lines.join('\n');
    };
    st.describe = describe;
    u.over.addEventListener('mousemove', (e) => {
      const i = nearest(e.offsetX, e.offsetY);
      if (i != null) {
        tip.textContent = describe(i);
        st.hovered = i;
      }
    });
    if (f.traced) {
      const cmp = el('div', {});
      box.appendChild(cmp);
      const pickBox = frontHistories(cmp, st, s, f.traced);
      u.over.addEventListener('click', (e) => {
        const i = nearest(e.offsetX, e.offsetY, traced);
        if (i == null) return;
        u.setData(Object.assign(u.data.slice(), { 4: [[xs[i]], [ys[i]]] }));
        pickBox(traced.indexOf(i));
      });
    }
  }

  function frontHistories(box, st, s, tr) {
    box.appendChild(el('h3', {}, 'Picked design against the compromise'));
    const pick = el('select', { 'aria-label': 'output', class: 'output' });
    tr.names.forEach((n, j) => pick.appendChild(el('option', { value: j }, withUnit(n, tr.units[j]))));
    box.appendChild(pick);
    const holder = el('div', { class: 'chart' });
    const note = el('p', { class: 'hint' }, 'Click a ringed design of the front.');
    box.appendChild(note);
    box.appendChild(holder);
    const compIdx = tr.designs.indexOf(s.front.compromise);
    let picked = null,
      u = null;
    const draw = () => {
      if (picked == null) return;
      const j = +pick.value;
      const series = [{ label: 't (s)', value: (u, v) => num(v, 6) }];
      const data = [tr.t];
      if (compIdx >= 0) {
        series.push({ label: 'compromise', stroke: ST.optimum.color, width: 1.5, value: (u, v) => num(v, 6) });
        data.push(decode(tr.columns[compIdx][j]));
      }
      series.push({ label: 'design ' + (tr.designs[picked] + 1), stroke: ST.picked.color, width: 1.5, value: (u, v) => num(v, 6) });
      data.push(decode(tr.columns[picked][j]));
      if (u) u.destroy();
      u = new uPlot(
        {
          width: width(box),
          height: 320,
          scales: { x: { time: false } },
          axes: [{ label: 't (s)' }, { label: withUnit(tr.names[j], tr.units[j]), size: 70 }],
          series: series,
          cursor: noShiftDrag,
          plugins: [zoomPan()],
        },
        data,
        holder
      );
      st.picked = u;
      note.textContent = 'Design ' + (tr.designs[picked] + 1) + ' against the compromise.' + (tr.bucket > 1 ? ' Kept as the lowest and highest of every ' + tr.bucket + ' samples.' : '');
    };
    pick.addEventListener('change', draw);
    st.showPickedOutput = (name) => {
      const j = tr.names.indexOf(name);
      if (j >= 0) {
        pick.value = j;
        draw();
      }
      return j >= 0;
    };
    return (d) => {
      picked = d;
      st.pickedDesign = tr.designs[d];
      draw();
    };
  }

  // ---- the objective map ----
  const VIRIDIS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779', '#6ece58', '#b5de2b', '#fde725'];
  function mapChart(box, st, s) {
    const m = s.map;
    box.appendChild(el('h3', {}, 'Objective map'));
    box.appendChild(el('p', { class: 'hint' }, 'The objective on a ' + m.x.length + '×' + m.y.length + ' grid' + (m.feasible.length ? '; grey where a constraint is violated' : '') + '; the frame is the bounds. Hover for the value.'));
    const row = el('div', { class: 'pair' });
    const holder = el('div', { class: 'chart' });
    const tip = el('div', { class: 'tip', id: 'maptip-' + st.index }, 'Hover the map.');
    row.appendChild(holder);
    row.appendChild(tip);
    box.appendChild(row);
    const zs = [].concat.apply([], m.z).filter((v) => v != null && v > 0);
    const log = spansDecade(zs);
    let zlo = Math.min.apply(null, zs),
      zhi = Math.max.apply(null, zs);
    const t = (v) => (log ? Math.log(v) : v);
    const frac = (v) => (zhi > zlo ? (t(v) - t(zlo)) / (t(zhi) - t(zlo)) : 0.5);
    const dx = m.x[1] - m.x[0],
      dy = m.y[1] - m.y[0];
    // One series per colour band, each cell a rectangle.
    const bands = VIRIDIS.map(() => [[], []]);
    const grey = [[], []];
    m.x.forEach((x, i) =>
      m.y.forEach((y, j) => {
        const v = m.z[i][j];
        if (v != null) {
          const b = Math.min(VIRIDIS.length - 1, Math.floor(frac(v) * VIRIDIS.length));
          bands[b][0].push(x);
          bands[b][1].push(y);
        }
        if (m.feasible.length && !m.feasible[i][j]) {
          grey[0].push(x);
          grey[1].push(y);
        }
      })
    );
    const cells = (u, si) => {
      const d = u.data[si];
      const p = new Path2D();
      for (let k = 0; k < d[0].length; k++) {
        const x0 = u.valToPos(d[0][k] - dx / 2, 'x', true),
          x1 = u.valToPos(d[0][k] + dx / 2, 'x', true);
        const y0 = u.valToPos(d[1][k] - dy / 2, 'y', true),
          y1 = u.valToPos(d[1][k] + dy / 2, 'y', true);
        p.rect(x0, y1, x1 - x0 + 0.5, y0 - y1 + 0.5);
      }
      return { fill: p, stroke: null };
    };
    const cellSeries = (label, color) => ({ label: label, facets: [{ scale: 'x', auto: false }, { scale: 'y', auto: false }], fill: color, stroke: color, paths: cells, points: { show: false } });
    const data = [null],
      series = [null];
    bands.forEach((b, k) => {
      data.push(b);
      series.push(cellSeries(k === 0 ? 'objective (colour bar below)' : '', VIRIDIS[k]));
    });
    data.push(grey);
    series.push(cellSeries('infeasible', ST.infeasible + 'C0'));
    const [b0, b1] = m.bounds;
    data.push([[b0[0], b0[1], b0[1], b0[0], b0[0]], [b1[0], b1[0], b1[1], b1[1], b1[0]]]);
    series.push({ label: 'bounds', facets: [{ scale: 'x', auto: false }, { scale: 'y', auto: false }], stroke: '#ffffff', width: 2, points: { show: false } });
    for (const mk of s.marks) {
      data.push([[mk.point.params[0]], [mk.point.params[1]]]);
      series.push(scatterSeries(mk.label + ' (' + num(mk.point.params[0], 6) + ', ' + num(mk.point.params[1], 6) + ')' + (mk.point.feasible ? '' : ' (infeasible)'), ST[mk.role], 14));
    }
    const rx = [m.x[0] - dx / 2, m.x[m.x.length - 1] + dx / 2],
      ry = [m.y[0] - dy / 2, m.y[m.y.length - 1] + dy / 2];
    const u = new uPlot(
      {
        mode: 2,
        width: Math.min(760, width(box)),
        height: 560,
        scales: { x: { time: false, range: () => rx }, y: { range: () => ry } },
        axes: [{ label: withUnit(m.names[0], m.units[0]) }, { label: withUnit(m.names[1], m.units[1]), size: 80 }],
        series: series,
        legend: { live: false },
        cursor: { drag: { x: false, y: false }, points: { show: false } },
      },
      data,
      holder
    );
    // The legend lists the colour bands once; hide the empty labels.
    u.root.querySelectorAll('.u-legend .u-series').forEach((e, k) => {
      if (k > 1 && k <= VIRIDIS.length) e.style.display = 'none';
    });
    const bar = el('div', { class: 'colourbar' });
    bar.style.background = 'linear-gradient(to right,' + VIRIDIS.join(',') + ')';
    box.appendChild(bar);
    box.appendChild(el('div', { class: 'colourbar-labels' }, 'objective: ' + num(zlo) + ' … ' + num(zhi) + (log ? ' (log colour scale)' : ' (linear colour scale)')));
    u.over.addEventListener('mousemove', (e) => {
      const x = u.posToVal(e.offsetX, 'x'),
        y = u.posToVal(e.offsetY, 'y');
      const i = Math.round((x - m.x[0]) / dx),
        j = Math.round((y - m.y[0]) / dy);
      if (i < 0 || j < 0 || i >= m.x.length || j >= m.y.length) return;
      const v = m.z[i][j];
      tip.textContent =
        m.names[0] + ' = ' + num(m.x[i], 6) + '\n' + m.names[1] + ' = ' + num(m.y[j], 6) + '\nobjective = ' + (v == null ? 'failed' : num(v, 6)) + (m.feasible.length && !m.feasible[i][j] ? '\ninfeasible' : '');
    });
    st.map = u;
  }

  // ---- convergence ----
  function convergenceChart(box, st, s) {
    const c = s.convergence;
    if (!c.generation.length) return;
    box.appendChild(el('h3', {}, 'Convergence'));
    let series, data, axes, scales;
    if (c.kind === 'nsga2') {
      data = [c.generation, c.hypervolume, c.front, c.feasible];
      series = [{ label: 'generation' }, { label: 'hypervolume', stroke: ST.optimum.color, width: 2, scale: 'hv', value: (u, v) => num(v, 6) }, { label: 'front size', stroke: '#777777', width: 1.5, scale: 'n' }, { label: 'feasible', stroke: ST.picked.color, width: 1, dash: [4, 4], scale: 'n' }];
      axes = [{ label: 'generation' }, { label: 'hypervolume', scale: 'hv', size: 80 }, { label: 'designs', scale: 'n', side: 1 }];
      scales = { x: { time: false }, hv: {}, n: {} };
    } else {
      const log = spansDecade(c.best.concat(c.mean));
      data = [c.generation, c.best, c.mean];
      series = [{ label: 'generation' }, { label: 'best', stroke: ST.optimum.color, width: 2, scale: 'y', value: (u, v) => num(v, 6) }, { label: 'population mean', stroke: '#969696', width: 1.5, scale: 'y', value: (u, v) => num(v, 6) }];
      axes = [{ label: 'generation' }, { label: s.objective_axis + (log ? ', log scale' : ''), scale: 'y', size: 80 }];
      scales = { x: { time: false }, y: log ? { distr: 3 } : {} };
      if (c.feasible) {
        data.push(c.feasible);
        series.push({ label: 'feasible', stroke: ST.picked.color, width: 1, dash: [4, 4], scale: 'n' });
        axes.push({ label: 'feasible designs', scale: 'n', side: 1 });
        scales.n = {};
      }
    }
    const holder = el('div', { class: 'chart' });
    box.appendChild(holder);
    st.convergence = new uPlot({ width: width(box), height: 320, scales: scales, axes: axes, series: series, cursor: noShiftDrag, plugins: [zoomPan()] }, data, holder);
  }

  // ---- fits: the measurement against the fitted design's signal, and the residual ----
  function fitChart(box, st, f, k) {
    box.appendChild(el('h3', {}, 'Fit: ' + f.output + ' against ' + f.data));
    box.appendChild(
      el('p', { class: 'hint' }, 'Residual rms over ' + f.window[0] + ' to ' + f.window[1] + ' s: ' + num(f.residual_rms, 6) + (f.unit ? ' ' + f.unit : '') + ', ' + num(100 * f.normalised, 4) + ' % of the measurement\'s rms (' + num(f.measured_rms, 6) + ').' + (f.bucket > 1 ? ' Kept as the lowest and highest of every ' + f.bucket + ' samples.' : ''))
    );
    const holder = el('div', { class: 'chart' });
    box.appendChild(holder);
    const fitted = decode(f.fitted);
    const residual = fitted.map((v, i) => (f.measured[i] == null ? null : v - f.measured[i]));
    const opts = {
      width: width(box),
      height: 360,
      title: f.output + ': measured against fitted',
      scales: { x: { time: false } },
      axes: [{ label: 't (s)' }, { label: withUnit(f.output, f.unit), size: 70 }],
      series: [
        { label: 't (s)', value: (u, v) => num(v, 6) },
        { label: 'measured (' + f.data + ')', stroke: ST.passive.color, width: 1.5, value: (u, v) => num(v, 6) },
        { label: 'fitted (optimum)', stroke: ST.optimum.color, width: 1.5, value: (u, v) => num(v, 6) },
        { label: 'residual', stroke: '#777777', width: 1, dash: [4, 4], value: (u, v) => num(v, 6) },
      ],
      cursor: noShiftDrag,
      plugins: [zoomPan()],
    };
    st.fits = st.fits || [];
    st.fits[k] = new uPlot(opts, [f.t, f.measured, fitted, residual], holder);
  }

  DATA.studies.forEach((s, i) => {
    const box = document.querySelector('.charts[data-study="' + i + '"]');
    const st = { index: i, name: s.name, data: s };
    report.studies.push(st);
    if (!box) return;
    const part = (f) => {
      const b = el('div', { class: 'part' });
      box.appendChild(b);
      f(b);
    };
    if (s.histories) part((b) => historiesChart(b, st, s.histories));
    if (s.front) part((b) => frontChart(b, st, s));
    if (s.map) part((b) => mapChart(b, st, s));
    (s.fits || []).forEach((f, k) => part((b) => fitChart(b, st, f, k)));
    part((b) => convergenceChart(b, st, s));
    // Further sections (e.g. frequency responses) go here, one part() each.
  });
  report.ready = true;
})();
