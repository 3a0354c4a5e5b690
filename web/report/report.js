// facecap's report: plots of a result folder's tables, drawn on canvases with no library.
// facecap writes the tables into the page (window.FACECAP_REPORT_DATA) so it opens from disk.
//   data.tables[name] = { header: [...], columns: { column: [numbers or strings] } }
//   data.truth[name]  = the same for the take's truth/ files, when it has them
//   data.summary      = summary.json;  data.stills = [{ frame, caption, jpeg (base64) }]
const data = window.FACECAP_REPORT_DATA;
const palette = ['#3b82f6', '#ef4444', '#10b981', '#f59e0b', '#8b5cf6', '#ec4899', '#14b8a6',
  '#84cc16', '#f97316', '#6366f1', '#06b6d4', '#a855f7'];
const DEG = 180 / Math.PI;

function el(tag, attributes = {}, text = '') {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, value);
  if (text) node.textContent = text;
  return node;
}

function niceStep(range, count) {
  const raw = range / Math.max(count, 1);
  const power = 10 ** Math.floor(Math.log10(raw));
  for (const m of [1, 2, 2.5, 5, 10]) if (raw <= m * power) return m * power;
  return 10 * power;
}

// Draws line series on a canvas: { series: [{ x, y, label, colour, dashed, step }],
// bands: [{ from, to, colour }] (horizontal), yLabel, xLabel }.
function plot(canvas, spec) {
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.clientWidth;
  const height = canvas.clientHeight;
  canvas.width = width * ratio;
  canvas.height = height * ratio;
  const g = canvas.getContext('2d');
  g.scale(ratio, ratio);
  g.fillStyle = '#ffffff';
  g.fillRect(0, 0, width, height);
  const left = 56;
  const right = 12;
  const top = 10;
  const bottom = 34;
  let xMin = Infinity; let xMax = -Infinity; let yMin = Infinity; let yMax = -Infinity;
  for (const s of spec.series) {
    for (let i = 0; i < s.x.length; i += 1) {
      if (!Number.isFinite(s.y[i])) continue;
      xMin = Math.min(xMin, s.x[i]); xMax = Math.max(xMax, s.x[i]);
      yMin = Math.min(yMin, s.y[i]); yMax = Math.max(yMax, s.y[i]);
    }
  }
  for (const b of spec.bands || []) { yMin = Math.min(yMin, b.from); yMax = Math.max(yMax, b.to); }
  if (!Number.isFinite(xMin)) { xMin = 0; xMax = 1; yMin = 0; yMax = 1; }
  if (spec.fromZero) yMin = Math.min(0, yMin);
  if (yMax - yMin < 1e-9) { yMin -= 1; yMax += 1; }
  if (xMax - xMin < 1e-9) xMax = xMin + 1;
  const pad = 0.05 * (yMax - yMin);
  yMin -= pad; yMax += pad;
  const px = (x) => left + ((x - xMin) / (xMax - xMin)) * (width - left - right);
  const py = (y) => top + (1 - (y - yMin) / (yMax - yMin)) * (height - top - bottom);
  for (const b of spec.bands || []) {
    g.fillStyle = b.colour;
    g.fillRect(left, py(b.to), width - left - right, py(b.from) - py(b.to));
  }
  g.strokeStyle = '#e5e7eb'; g.fillStyle = '#374151'; g.lineWidth = 1;
  g.font = '11px system-ui, sans-serif';
  const yStep = niceStep(yMax - yMin, 5);
  for (let y = Math.ceil(yMin / yStep) * yStep; y <= yMax; y += yStep) {
    g.beginPath(); g.moveTo(left, py(y)); g.lineTo(width - right, py(y)); g.stroke();
    g.textAlign = 'right'; g.fillText(Number(y.toPrecision(4)).toString(), left - 4, py(y) + 4);
  }
  const xStep = niceStep(xMax - xMin, 8);
  for (let x = Math.ceil(xMin / xStep) * xStep; x <= xMax; x += xStep) {
    g.textAlign = 'center'; g.fillText(Number(x.toPrecision(4)).toString(), px(x), height - bottom + 14);
  }
  g.fillText(spec.xLabel || 'time (s)', (left + width - right) / 2, height - 4);
  g.save(); g.translate(12, (top + height - bottom) / 2); g.rotate(-Math.PI / 2);
  g.textAlign = 'center'; g.fillText(spec.yLabel || '', 0, 0); g.restore();
  g.strokeStyle = '#9ca3af';
  g.strokeRect(left, top, width - left - right, height - top - bottom);
  spec.series.forEach((s, index) => {
    g.strokeStyle = s.colour || palette[index % palette.length];
    g.lineWidth = s.width || 1.5;
    g.setLineDash(s.dashed ? [4, 3] : []);
    g.beginPath();
    let drawing = false;
    for (let i = 0; i < s.x.length; i += 1) {
      if (!Number.isFinite(s.y[i])) { drawing = false; continue; }
      const x = px(s.x[i]); const y = py(s.y[i]);
      if (!drawing) { g.moveTo(x, y); drawing = true; } else if (s.step) {
        g.lineTo(x, py(s.y[i - 1])); g.lineTo(x, y);
      } else { g.lineTo(x, y); }
    }
    g.stroke();
  });
  g.setLineDash([]);
}

function section(title, note = '') {
  const container = document.getElementById('content');
  const box = el('section');
  box.appendChild(el('h2', {}, title));
  if (note) box.appendChild(el('p', { class: 'note' }, note));
  container.appendChild(box);
  return box;
}

function addPlot(box, spec) {
  const figure = el('figure');
  const canvas = el('canvas', { class: 'plot' });
  figure.appendChild(canvas);
  const legend = el('figcaption');
  spec.series.forEach((s, index) => {
    if (!s.label) return;
    const item = el('span', { class: 'key' }, s.label);
    item.style.borderColor = s.colour || palette[index % palette.length];
    if (s.dashed) item.style.borderStyle = 'dashed';
    legend.appendChild(item);
  });
  figure.appendChild(legend);
  box.appendChild(figure);
  plot(canvas, spec);
  return canvas;
}

const tables = data.tables || {};
const truth = data.truth || {};
const column = (table, name) => (table && table.columns[name]) || null;
const times = (table) => column(table, 'time_s') || column(table, 'frame') || [];

function summarySection() {
  const box = section('Summary');
  const list = el('dl');
  const summary = data.summary || {};
  const show = (label, value) => {
    if (value === undefined || value === null) return;
    list.appendChild(el('dt', {}, label));
    list.appendChild(el('dd', {}, typeof value === 'object' ? JSON.stringify(value) : String(value)));
  };
  show('frames', summary.frames);
  show('discarded frames', summary.discarded_frames);
  show('cases', summary.cases);
  show('recoveries', summary.recoveries);
  show('reprojection RMS (px)', summary.reprojection_rms_px);
  show('errors against truth', summary.errors);
  box.appendChild(list);
}

function detectionSection() {
  const frames = tables['frames.csv'];
  if (!frames) return;
  const box = section('Detections per camera', 'Markers found in each camera image, per frame.');
  const series = frames.header.filter((h) => h.startsWith('detections_'))
    .map((h) => ({ x: times(frames), y: frames.columns[h], label: h.slice('detections_'.length) }));
  addPlot(box, { series, yLabel: 'detections' });
  if (column(frames, 'reproj_rms_px')) {
    const reprojection = section('Reprojection error', 'RMS over the frame\'s 3-D points.');
    addPlot(reprojection, { series: [{ x: times(frames), y: frames.columns.reproj_rms_px, label: 'RMS (px)' }], yLabel: 'px' });
  }
}

function poseSection() {
  const pose = tables['head_pose.csv'];
  if (!pose) return;
  const truePose = truth['head_pose.csv'];
  const rotation = section('Head rotation', 'rig_from_face as a rotation vector, in degrees; truth dashed.');
  const translation = section('Head translation', 'rig_from_face translation in mm; truth dashed.');
  const rotationSeries = [];
  const translationSeries = [];
  ['rx', 'ry', 'rz'].forEach((name, i) => {
    rotationSeries.push({ x: times(pose), y: pose.columns[name].map((v) => v * DEG), label: name, colour: palette[i] });
    if (truePose) rotationSeries.push({ x: times(truePose), y: truePose.columns[name].map((v) => v * DEG), colour: palette[i], dashed: true });
  });
  ['tx_mm', 'ty_mm', 'tz_mm'].forEach((name, i) => {
    translationSeries.push({ x: times(pose), y: pose.columns[name], label: name, colour: palette[i] });
    if (truePose) translationSeries.push({ x: times(truePose), y: truePose.columns[name], colour: palette[i], dashed: true });
  });
  addPlot(rotation, { series: rotationSeries, yLabel: 'deg' });
  addPlot(translation, { series: translationSeries, yLabel: 'mm' });
  if (column(pose, 'case')) {
    const cases = section('Tracking case per frame', '1 kinematic prediction, 2 congruent triangle, 3 statistic method, 0 discarded.');
    addPlot(cases, { series: [{ x: times(pose), y: pose.columns.case, label: 'case', step: true }], yLabel: 'case' });
  }
}

function muscleSection() {
  const muscles = tables['muscles.csv'];
  if (!muscles) return;
  const trueMuscles = truth['muscles.csv'];
  const names = muscles.header.filter((h) => h !== 'frame' && h !== 'time_s' && !h.endsWith('_residual_mm') && h !== 'fit_residual_mm');
  const box = section('Muscle contractions', 'Solved contraction of every muscle and the mouth opening; truth dashed.');
  const series = [];
  names.forEach((name, i) => {
    series.push({ x: times(muscles), y: muscles.columns[name], label: name, colour: palette[i % palette.length] });
    if (trueMuscles && trueMuscles.columns[name]) {
      series.push({ x: times(trueMuscles), y: trueMuscles.columns[name], colour: palette[i % palette.length], dashed: true, width: 1 });
    }
  });
  addPlot(box, { series, yLabel: 'contraction' });
  if (trueMuscles) {
    const errors = section('Muscle error against truth', 'RMS over muscles of solved minus true contraction.');
    const rms = times(muscles).map((_, f) => {
      let sum = 0; let n = 0;
      for (const name of names) {
        const a = muscles.columns[name][f]; const b = trueMuscles.columns[name] ? trueMuscles.columns[name][f] : NaN;
        if (Number.isFinite(a) && Number.isFinite(b)) { sum += (a - b) ** 2; n += 1; }
      }
      return n ? Math.sqrt(sum / n) : NaN;
    });
    addPlot(errors, { series: [{ x: times(muscles), y: rms, label: 'RMS error' }], yLabel: 'contraction', fromZero: true });
  }
}

function eyeSection() {
  const eyes = tables['eyes.csv'];
  if (!eyes) return;
  const box = section('Eye openness', 'd_e\'/d_e per eye; bands: closed below 0.6, semi-open to 0.8, open above (paper 5.2).');
  const series = [
    { x: times(eyes), y: eyes.columns.left_ratio, label: 'left' },
    { x: times(eyes), y: eyes.columns.right_ratio, label: 'right' },
  ];
  const trueEyes = truth['eyes.csv'];
  if (trueEyes) {
    series.push({ x: times(trueEyes), y: trueEyes.columns.left_ratio, colour: palette[0], dashed: true, label: 'truth' });
    series.push({ x: times(trueEyes), y: trueEyes.columns.right_ratio, colour: palette[1], dashed: true });
  }
  addPlot(box, {
    series,
    yLabel: 'ratio',
    bands: [{ from: 0, to: 0.6, colour: '#fee2e2' }, { from: 0.6, to: 0.8, colour: '#fef3c7' }, { from: 0.8, to: 1.2, colour: '#dcfce7' }],
  });
}

// markers.csv is long (frame, marker, x, y, z, status): regroup by marker.
function markerSection() {
  const markers = tables['markers.csv'];
  if (!markers) return;
  const names = [...new Set(markers.columns.marker)];
  const box = section('Marker trajectories', 'Position of one marker in the rig frame; gaps where it was missing.');
  const select = el('select');
  names.forEach((name) => select.appendChild(el('option', { value: name }, name)));
  box.appendChild(select);
  const trueMarkers = truth['markers.csv'];
  const draw = () => {
    const name = select.value;
    const rows = markers.columns.marker.map((m, i) => (m === name ? i : -1)).filter((i) => i >= 0);
    const series = ['x_mm', 'y_mm', 'z_mm'].map((c, k) => ({ x: rows.map((i) => markers.columns.time_s[i]), y: rows.map((i) => markers.columns[c][i]), label: c, colour: palette[k] }));
    if (box.querySelector('figure')) box.removeChild(box.querySelector('figure'));
    addPlot(box, { series, yLabel: 'mm' });
  };
  select.addEventListener('change', draw);
  draw();
  if (trueMarkers) {
    const errors = section('Marker error against truth', 'RMS over the frame\'s tracked markers of the distance to the true position.');
    const truthByKey = new Map();
    trueMarkers.columns.marker.forEach((m, i) => truthByKey.set(`${trueMarkers.columns.frame[i]}|${m}`, i));
    const sums = new Map();
    markers.columns.marker.forEach((m, i) => {
      const frame = markers.columns.frame[i];
      const j = truthByKey.get(`${frame}|${m}`);
      if (j === undefined || !Number.isFinite(markers.columns.x_mm[i])) return;
      const d2 = ['x_mm', 'y_mm', 'z_mm'].reduce((s, c) => s + (markers.columns[c][i] - trueMarkers.columns[c][j]) ** 2, 0);
      const entry = sums.get(frame) || [0, 0];
      entry[0] += d2; entry[1] += 1;
      sums.set(frame, entry);
    });
    const frames = [...sums.keys()].sort((a, b) => a - b);
    const fps = (data.summary && data.summary.fps) || 30;
    addPlot(errors, { series: [{ x: frames.map((f) => f / fps), y: frames.map((f) => Math.sqrt(sums.get(f)[0] / sums.get(f)[1])), label: 'RMS (mm)' }], yLabel: 'mm', fromZero: true });
  }
}

function stillsSection() {
  if (!data.stills || data.stills.length === 0) return;
  const box = section('Stills from face.mp4', 'Camera 0 with the tracked markers, beside the re-animated face.');
  for (const still of data.stills) {
    const figure = el('figure', { class: 'still' });
    figure.appendChild(el('img', { src: `data:image/jpeg;base64,${still.jpeg}`, alt: still.caption }));
    figure.appendChild(el('figcaption', {}, `frame ${still.frame}: ${still.caption}`));
    box.appendChild(figure);
  }
}

summarySection();
detectionSection();
poseSection();
muscleSection();
eyeSection();
markerSection();
stillsSection();
document.body.dataset.ready = 'true';
