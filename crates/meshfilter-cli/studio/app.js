// meshfilter studio: the page. It draws the mesh (three.js), keeps the
// user's choices (command, parameters, picked sets, normal edits) as one
// state object, and asks the server to run the command on every change.
// Only one run is in flight at a time; changes made meanwhile are sent as
// one request when it returns (the latest state wins, nothing stale is
// queued). Everything it loads comes from the server that served it.

import * as THREE from '/three.js';

// ---------------------------------------------------------------- parameters
// Each command's controls come from the server (GET /api/knobs): flag name
// (as on the command line), label, kind ('select' with its options, '' for
// the command's default; 'bool'; 'number' with the slider range and the
// accepted limit; 'list' of numbers), so that the page holds no parameter
// table of its own. A blank number means "the command's default" (the
// flag is left out).
let PARAMS = { smooth: [], denoise: [], integrate: [] };

// ---------------------------------------------------------------- state
const state = {
  command: 'smooth',
  params: { smooth: {}, denoise: {}, integrate: {} },
  fixedVertices: new Set(),
  fixedFaces: new Set(),
  creases: new Map(), // "a,b" (a < b) -> [a, b]
  designFaces: new Set(),
  edits: [], // {faces, axis, angle}
};
const history = [];

// What the tests read: the latest run, its latency, the number of draws.
const studio = { ready: false, runs: 0, draws: 0, busy: false, lastLatencyMs: null, latencies: [], lastHeader: null, lastError: null, state };
window.studio = studio;

const $ = (id) => document.getElementById(id);

function snapshot() {
  return JSON.stringify({
    command: state.command, params: state.params,
    fixedVertices: [...state.fixedVertices], fixedFaces: [...state.fixedFaces],
    creases: [...state.creases.values()], designFaces: [...state.designFaces], edits: state.edits,
  });
}
function restore(text) {
  const s = JSON.parse(text);
  state.command = s.command; state.params = s.params;
  state.fixedVertices = new Set(s.fixedVertices); state.fixedFaces = new Set(s.fixedFaces);
  state.creases = new Map(s.creases.map(([a, b]) => [`${a},${b}`, [a, b]]));
  state.designFaces = new Set(s.designFaces); state.edits = s.edits;
}
// Every user change goes through here: remember the state before it.
function change(apply) {
  history.push(snapshot());
  if (history.length > 200) history.shift();
  apply();
  refresh();
}

function requestBody(extra = {}) {
  return {
    command: state.command,
    params: state.params[state.command],
    fixed_vertices: [...state.fixedVertices],
    fixed_faces: [...state.fixedFaces],
    creases: [...state.creases.values()],
    normal_edits: state.command === 'integrate' ? state.edits : [],
    generation: mesh.generation,
    ...extra,
  };
}

// ---------------------------------------------------------------- server
async function postJson(path, body) {
  const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const text = await r.text();
  let value;
  try { value = JSON.parse(text); } catch { value = { error: text }; }
  if (!r.ok) throw new Error(value.error || `${r.status}`);
  return value;
}

// A framed answer: u32 JSON length, JSON, padding to 4 bytes, data.
function unframe(buffer) {
  const n = new DataView(buffer).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
  const offset = (4 + n + 3) & ~3;
  return { header, offset };
}

// ---------------------------------------------------------------- scene
const canvas = $('view');
// No multisampling: it quadruples the fragment work, and on a machine
// without a GPU (SwiftShader) that is most of a redraw.
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f2);
const camera = new THREE.PerspectiveCamera(35, 1, 0.001, 1000);
const controls = new THREE.OrbitControls(camera, canvas);
scene.add(new THREE.HemisphereLight(0xffffff, 0x556070, 1.6));
const light = new THREE.DirectionalLight(0xffffff, 1.6);
scene.add(light);

const mesh = { generation: 0, vertices: 0, faces: 0, triangles: null, owner: null, original: null, current: null, faceStart: null, faceVerts: null };
let geometry = null, surface = null, wire = null, overlays = new THREE.Group();
scene.add(overlays);
const material = new THREE.MeshLambertMaterial({ color: 0xc9c4b8, flatShading: true, side: THREE.DoubleSide, vertexColors: false });
const wireMaterial = new THREE.MeshBasicMaterial({ color: 0x333333, wireframe: true, transparent: true, opacity: 0.25 });

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
}
function draw() {
  resize();
  light.position.copy(camera.position);
  renderer.render(scene, camera);
  studio.draws++;
}
controls.addEventListener('change', draw);
window.addEventListener('resize', draw);

async function loadMesh() {
  const r = await fetch('/api/mesh');
  const buffer = await r.arrayBuffer();
  const { header, offset } = unframe(buffer);
  mesh.generation = header.generation;
  studio.generation = header.generation;
  mesh.vertices = header.vertices; mesh.faces = header.faces;
  const V = header.vertices, T = header.triangles;
  mesh.original = new Float32Array(buffer.slice(offset, offset + 12 * V));
  mesh.triangles = new Uint32Array(buffer.slice(offset + 12 * V, offset + 12 * V + 12 * T));
  mesh.owner = new Uint32Array(buffer.slice(offset + 12 * V + 12 * T, offset + 12 * V + 16 * T));
  mesh.current = mesh.original.slice();
  mesh.name = header.name;
  // Closed: back faces are never seen, so they are not drawn.
  material.side = header.closed ? THREE.FrontSide : THREE.DoubleSide;
  material.needsUpdate = true;
  // The faces' own vertex lists (a face is its fan of triangles).
  mesh.faceTriangles = new Uint32Array(mesh.faces + 1);
  for (let t = 0; t < T; t++) mesh.faceTriangles[mesh.owner[t] + 1]++;
  for (let f = 0; f < mesh.faces; f++) mesh.faceTriangles[f + 1] += mesh.faceTriangles[f];
  if (geometry) { surface.geometry.dispose(); scene.remove(surface); scene.remove(wire); }
  geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(mesh.current, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * V).fill(1), 3));
  geometry.setIndex(new THREE.BufferAttribute(mesh.triangles, 1));
  surface = new THREE.Mesh(geometry, material);
  wire = new THREE.Mesh(geometry, wireMaterial);
  wire.visible = $('wireframe').checked;
  scene.add(surface); scene.add(wire);
  mesh.originalNormals = faceNormals(mesh.original);
  frame();
  $('mesh-info').textContent = `${header.name}: ${V} vertices, ${header.faces} faces`;
  const info = await (await fetch('/api/info')).json();
  $('save-name').value = `result.${info.format}`;
  $('mesh-info').title = info.path;
  mesh.info = info;
}

function frame() {
  geometry.computeBoundingSphere();
  const s = geometry.boundingSphere;
  controls.target.copy(s.center);
  camera.position.copy(s.center).add(new THREE.Vector3(0.6, 0.5, 1.0).normalize().multiplyScalar(3.2 * s.radius));
  camera.near = s.radius / 100; camera.far = s.radius * 100;
  camera.updateProjectionMatrix();
  controls.update();
  draw();
}

// Per-triangle unit normals of positions p (for colour maps, picking).
function faceNormals(p) {
  const tri = mesh.triangles, T = tri.length / 3, n = new Float32Array(3 * T);
  for (let t = 0; t < T; t++) {
    const a = 3 * tri[3 * t], b = 3 * tri[3 * t + 1], c = 3 * tri[3 * t + 2];
    const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
    const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
    let x = uy * vz - uz * vy, y = uz * vx - ux * vz, z = ux * vy - uy * vx;
    const l = Math.hypot(x, y, z) || 1;
    n[3 * t] = x / l; n[3 * t + 1] = y / l; n[3 * t + 2] = z / l;
  }
  return n;
}

// ---------------------------------------------------------------- colour maps
function ramp(t) { // 0..1 -> blue, cyan, yellow, red
  t = Math.min(1, Math.max(0, t));
  const stops = [[0.23, 0.30, 0.75], [0.35, 0.75, 0.85], [0.95, 0.85, 0.35], [0.80, 0.15, 0.15]];
  const x = t * 3, i = Math.min(2, Math.floor(x)), f = x - i;
  return stops[i].map((c, k) => c + f * (stops[i + 1][k] - c));
}
function diverging(t) { // -1..1 -> blue, white, red
  t = Math.min(1, Math.max(-1, t));
  return t < 0 ? [1 + t * 0.75, 1 + t * 0.6, 1] : [1, 1 - t * 0.7, 1 - t * 0.75];
}
function vertexValues(kind) {
  const V = mesh.vertices, p = mesh.current, o = mesh.original, out = new Float32Array(V);
  if (kind === 'displacement') {
    for (let v = 0; v < V; v++) out[v] = Math.hypot(p[3 * v] - o[3 * v], p[3 * v + 1] - o[3 * v + 1], p[3 * v + 2] - o[3 * v + 2]);
    return out;
  }
  const tri = mesh.triangles, T = tri.length / 3;
  if (kind === 'normal-error') {
    // The angle between each face's normal and the original's, averaged
    // over the faces around each vertex.
    const n = faceNormals(p), n0 = mesh.originalNormals, count = new Float32Array(V);
    for (let t = 0; t < T; t++) {
      const d = n[3 * t] * n0[3 * t] + n[3 * t + 1] * n0[3 * t + 1] + n[3 * t + 2] * n0[3 * t + 2];
      const angle = Math.acos(Math.min(1, Math.max(-1, d))) * 180 / Math.PI;
      for (let k = 0; k < 3; k++) { out[tri[3 * t + k]] += angle; count[tri[3 * t + k]]++; }
    }
    for (let v = 0; v < V; v++) out[v] = count[v] ? out[v] / count[v] : 0;
    return out;
  }
  // Mean curvature, umbrella estimate: H ≈ (Δx · n) / (2 h²), with Δx the
  // mean of the neighbours minus the vertex, n the area-weighted vertex
  // normal and h the mean length of its edges.
  const sum = new Float32Array(3 * V), deg = new Float32Array(V), len = new Float32Array(V), nrm = new Float32Array(3 * V);
  const fn = faceNormals(p);
  for (let t = 0; t < T; t++) {
    for (let k = 0; k < 3; k++) {
      const a = tri[3 * t + k], b = tri[3 * t + (k + 1) % 3];
      const l = Math.hypot(p[3 * b] - p[3 * a], p[3 * b + 1] - p[3 * a + 1], p[3 * b + 2] - p[3 * a + 2]);
      for (const [i, j] of [[a, b], [b, a]]) {
        sum[3 * i] += p[3 * j]; sum[3 * i + 1] += p[3 * j + 1]; sum[3 * i + 2] += p[3 * j + 2];
        deg[i]++; len[i] += l;
      }
      nrm[3 * a] += fn[3 * t]; nrm[3 * a + 1] += fn[3 * t + 1]; nrm[3 * a + 2] += fn[3 * t + 2];
    }
  }
  for (let v = 0; v < V; v++) {
    if (!deg[v]) continue;
    const dx = sum[3 * v] / deg[v] - p[3 * v], dy = sum[3 * v + 1] / deg[v] - p[3 * v + 1], dz = sum[3 * v + 2] / deg[v] - p[3 * v + 2];
    const l = Math.hypot(nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]) || 1, h = len[v] / deg[v] || 1;
    out[v] = -(dx * nrm[3 * v] + dy * nrm[3 * v + 1] + dz * nrm[3 * v + 2]) / l / (2 * h * h);
  }
  return out;
}
function applyColours() {
  const kind = $('colour').value;
  material.vertexColors = kind !== 'none';
  material.needsUpdate = true;
  if (kind === 'none') { $('colour-legend').textContent = ''; return; }
  const values = vertexValues(kind), colours = geometry.getAttribute('color').array;
  const sorted = Float32Array.from(values).map(Math.abs).sort();
  const scale = kind === 'normal-error' ? 30 : (sorted[Math.floor(0.98 * (sorted.length - 1))] || 1);
  for (let v = 0; v < values.length; v++) {
    const c = kind === 'curvature' ? diverging(values[v] / scale) : ramp(values[v] / scale);
    colours[3 * v] = c[0]; colours[3 * v + 1] = c[1]; colours[3 * v + 2] = c[2];
  }
  geometry.getAttribute('color').needsUpdate = true;
  const unit = kind === 'normal-error' ? '°' : '';
  $('colour-legend').textContent = kind === 'curvature'
    ? `blue concave … white flat … red convex (±${scale.toPrecision(3)})`
    : `blue 0 … red ${scale.toPrecision(3)}${unit}`;
}

function showPositions() {
  const src = $('show').value === 'original' ? mesh.original : mesh.current;
  geometry.getAttribute('position').array.set(src);
  geometry.getAttribute('position').needsUpdate = true;
  if (!material.flatShading) geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  applyColours();
  drawOverlays();
  draw();
}

// ---------------------------------------------------------------- overlays
function drawOverlays() {
  overlays.clear();
  const p = geometry.getAttribute('position').array;
  const points = (set, colour) => {
    if (!set.size) return;
    const g = new THREE.BufferGeometry(), a = new Float32Array(3 * set.size);
    let i = 0;
    for (const v of set) { a[i++] = p[3 * v]; a[i++] = p[3 * v + 1]; a[i++] = p[3 * v + 2]; }
    g.setAttribute('position', new THREE.BufferAttribute(a, 3));
    overlays.add(new THREE.Points(g, new THREE.PointsMaterial({ color: colour, size: 7, sizeAttenuation: false, depthTest: false })));
  };
  const faces = (set, colour) => {
    if (!set.size) return;
    const index = [];
    for (const f of set) for (let t = mesh.faceTriangles[f]; t < mesh.faceTriangles[f + 1]; t++) index.push(mesh.triangles[3 * t], mesh.triangles[3 * t + 1], mesh.triangles[3 * t + 2]);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', geometry.getAttribute('position'));
    g.setIndex(index);
    overlays.add(new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.55, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: -2 })));
  };
  faces(state.fixedFaces, 0x2255dd);
  faces(state.designFaces, 0x22aa44);
  points(state.fixedVertices, 0xdd2222);
  if (state.creases.size) {
    const a = new Float32Array(6 * state.creases.size);
    let i = 0;
    for (const [u, v] of state.creases.values()) for (const w of [u, v]) { a[i++] = p[3 * w]; a[i++] = p[3 * w + 1]; a[i++] = p[3 * w + 2]; }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(a, 3));
    overlays.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xffaa00, depthTest: false })));
  }
  $('pick-counts').textContent = `${state.fixedVertices.size} fixed vertices, ${state.fixedFaces.size} fixed faces, ${state.creases.size} crease edges, ${state.designFaces.size} faces to rotate`;
}

// ---------------------------------------------------------------- picking
const raycaster = new THREE.Raycaster();
function pickMode() { return document.querySelector('input[name=pick]:checked').value; }
function setPickMode(mode) {
  const orbit = mode === 'none';
  controls.mouseButtons = orbit
    ? { LEFT: THREE.MOUSE.ROTATE, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.PAN }
    : { LEFT: null, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.ROTATE };
}
function ndc(x, y) {
  const r = canvas.getBoundingClientRect();
  return new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
}
function hit(x, y) {
  raycaster.setFromCamera(ndc(x, y), camera);
  const h = raycaster.intersectObject(surface, false)[0];
  return h ? { point: h.point, triangle: h.faceIndex } : null;
}
function isFaceEdge(f, a, b) {
  // Consecutive corners of face f (its fan triangles share corner 0).
  const t0 = mesh.faceTriangles[f], t1 = mesh.faceTriangles[f + 1], ring = [mesh.triangles[3 * t0]];
  for (let t = t0; t < t1; t++) ring.push(mesh.triangles[3 * t + 1]);
  ring.push(mesh.triangles[3 * (t1 - 1) + 2]);
  for (let i = 0; i < ring.length; i++) {
    const u = ring[i], v = ring[(i + 1) % ring.length];
    if ((u === a && v === b) || (u === b && v === a)) return true;
  }
  return false;
}
function pickAt(x, y, remove) {
  const mode = pickMode(), h = hit(x, y);
  if (!h) return;
  const p = geometry.getAttribute('position').array, t = h.triangle, f = mesh.owner[t];
  const corners = [0, 1, 2].map((k) => mesh.triangles[3 * t + k]);
  const at = (v) => new THREE.Vector3(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
  change(() => {
    if (mode === 'vertices') {
      const v = corners.reduce((best, c) => (at(c).distanceTo(h.point) < at(best).distanceTo(h.point) ? c : best));
      remove ? state.fixedVertices.delete(v) : state.fixedVertices.add(v);
    } else if (mode === 'faces' || mode === 'design') {
      const set = mode === 'faces' ? state.fixedFaces : state.designFaces;
      remove ? set.delete(f) : set.add(f);
    } else if (mode === 'creases') {
      const line = new THREE.Line3(), q = new THREE.Vector3();
      let best = null, dist = Infinity;
      for (let k = 0; k < 3; k++) {
        const a = corners[k], b = corners[(k + 1) % 3];
        if (!isFaceEdge(f, a, b)) continue;
        line.set(at(a), at(b)); line.closestPointToPoint(h.point, true, q);
        if (q.distanceTo(h.point) < dist) { dist = q.distanceTo(h.point); best = a < b ? [a, b] : [b, a]; }
      }
      if (best) remove ? state.creases.delete(`${best}`) : state.creases.set(`${best}`, best);
    }
  });
}
// Box selection: the vertices (or faces, by their centroid) drawn inside
// the box and facing the camera.
function pickBox(x0, y0, x1, y1, remove) {
  const mode = pickMode(), p = geometry.getAttribute('position').array;
  const a = ndc(Math.min(x0, x1), Math.max(y0, y1)), b = ndc(Math.max(x0, x1), Math.min(y0, y1));
  const m = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
  const e = m.elements, inside = (x, y, z) => {
    const w = e[3] * x + e[7] * y + e[11] * z + e[15];
    const sx = (e[0] * x + e[4] * y + e[8] * z + e[12]) / w, sy = (e[1] * x + e[5] * y + e[9] * z + e[13]) / w;
    return w > 0 && sx >= a.x && sx <= b.x && sy >= a.y && sy <= b.y;
  };
  const eye = camera.position, n = faceNormals(p), facing = new Uint8Array(mesh.vertices);
  const T = mesh.triangles.length / 3, faceFacing = new Uint8Array(mesh.faces);
  for (let t = 0; t < T; t++) {
    const c = 3 * mesh.triangles[3 * t];
    const d = (eye.x - p[c]) * n[3 * t] + (eye.y - p[c + 1]) * n[3 * t + 1] + (eye.z - p[c + 2]) * n[3 * t + 2];
    if (d > 0) { faceFacing[mesh.owner[t]] = 1; for (let k = 0; k < 3; k++) facing[mesh.triangles[3 * t + k]] = 1; }
  }
  change(() => {
    if (mode === 'vertices') {
      for (let v = 0; v < mesh.vertices; v++) if (facing[v] && inside(p[3 * v], p[3 * v + 1], p[3 * v + 2])) remove ? state.fixedVertices.delete(v) : state.fixedVertices.add(v);
    } else if (mode === 'faces' || mode === 'design') {
      const set = mode === 'faces' ? state.fixedFaces : state.designFaces;
      for (let f = 0; f < mesh.faces; f++) {
        if (!faceFacing[f]) continue;
        const t = mesh.faceTriangles[f], c = [0, 1, 2].map((k) => 3 * mesh.triangles[3 * t + k]);
        const x = (p[c[0]] + p[c[1]] + p[c[2]]) / 3, y = (p[c[0] + 1] + p[c[1] + 1] + p[c[2] + 1]) / 3, z = (p[c[0] + 2] + p[c[1] + 2] + p[c[2] + 2]) / 3;
        if (inside(x, y, z)) remove ? set.delete(f) : set.add(f);
      }
    }
  });
}
let drag = null;
canvas.addEventListener('pointerdown', (ev) => {
  if (ev.button !== 0 || pickMode() === 'none') return;
  drag = { x: ev.clientX, y: ev.clientY, shift: ev.shiftKey };
});
window.addEventListener('pointermove', (ev) => {
  if (!drag) return;
  const box = $('box'), r = canvas.parentElement.getBoundingClientRect();
  Object.assign(box.style, { display: 'block', left: `${Math.min(drag.x, ev.clientX) - r.left}px`, top: `${Math.min(drag.y, ev.clientY) - r.top}px`, width: `${Math.abs(ev.clientX - drag.x)}px`, height: `${Math.abs(ev.clientY - drag.y)}px` });
});
window.addEventListener('pointerup', (ev) => {
  if (!drag) return;
  $('box').style.display = 'none';
  const moved = Math.hypot(ev.clientX - drag.x, ev.clientY - drag.y) > 4;
  if (moved) pickBox(drag.x, drag.y, ev.clientX, ev.clientY, drag.shift);
  else pickAt(ev.clientX, ev.clientY, drag.shift);
  drag = null;
});

// ---------------------------------------------------------------- controls
function buildParams() {
  const box = $('params');
  box.textContent = '';
  for (const p of PARAMS[state.command]) {
    const row = document.createElement('div');
    row.className = 'param';
    const label = document.createElement('label');
    label.textContent = p.label;
    row.append(label);
    const values = state.params[state.command];
    if (p.kind === 'select') {
      const s = document.createElement('select');
      s.dataset.flag = p.flag;
      for (const o of p.options) s.append(new Option(o === '' ? '(default)' : o, o));
      s.value = values[p.flag] ?? '';
      s.addEventListener('change', () => change(() => { values[p.flag] = s.value || null; }));
      row.append(s);
    } else if (p.kind === 'list') {
      const t = document.createElement('input');
      t.type = 'text'; t.dataset.flag = p.flag; t.placeholder = 'λ1, λ2, …';
      t.value = (values[p.flag] || []).join(', ');
      t.addEventListener('change', () => change(() => {
        const list = t.value.split(',').map((x) => x.trim()).filter((x) => x !== '').map(Number);
        values[p.flag] = list.length ? list : null;
      }));
      row.append(t);
    } else if (p.kind === 'bool') {
      const c = document.createElement('input');
      c.type = 'checkbox'; c.dataset.flag = p.flag; c.checked = !!values[p.flag];
      c.addEventListener('change', () => change(() => { values[p.flag] = c.checked; }));
      row.append(c);
    } else {
      const range = document.createElement('input'), num = document.createElement('input');
      range.type = 'range'; num.type = 'number';
      for (const el of [range, num]) { el.min = p.min; el.max = p.max; el.step = p.step; }
      num.dataset.flag = p.flag;
      const v = values[p.flag];
      num.value = v ?? ''; range.value = v ?? p.min; num.placeholder = '—'; num.title = 'blank: the command\'s default';
      range.addEventListener('input', () => { num.value = range.value; change(() => { values[p.flag] = Number(range.value); }); });
      num.addEventListener('input', () => {
        if (num.value !== '') range.value = num.value;
        change(() => { values[p.flag] = num.value === '' ? null : Number(num.value); });
      });
      row.append(range, num);
    }
    box.append(row);
  }
}

// Only one run in flight; changes meanwhile send the latest state once.
let pending = false, runSeq = 0;
function refresh() {
  drawOverlays();
  transferStale = true;
  scheduleRun();
}
// The transfer plot follows each run, so that the server has one job at a
// time (a redraw is what the user waits for).
let transferStale = true;
function scheduleRun() {
  if (studio.busy) { pending = true; return; }
  run();
}
async function run() {
  studio.busy = true;
  pending = false;
  const id = ++runSeq, sent = performance.now();
  try {
    const r = await fetch('/api/run', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(requestBody({ id })) });
    if (r.status === 409) { const e = await r.json(); throw new Error(e.error); }
    if (!r.ok) { const e = await r.json().catch(() => ({ error: `${r.status}` })); throw new Error(e.error); }
    const buffer = await r.arrayBuffer();
    const received = performance.now();
    const { header, offset } = unframe(buffer);
    const data = header.precision === 'f64' ? new Float64Array(buffer, offset) : new Float32Array(buffer, offset);
    mesh.current.set(data);
    showPositions();
    const drawn = performance.now();
    // On screen: the frame after this one has been presented.
    await new Promise((resolve) => requestAnimationFrame(() => resolve()));
    const latency = performance.now() - sent;
    studio.lastTimings = { server: 1000 * header.seconds, transfer: received - sent - 1000 * header.seconds, draw: drawn - received, present: performance.now() - drawn };
    studio.lastLatencyMs = latency; studio.latencies.push(latency);
    studio.lastHeader = header; studio.lastError = null; studio.runs++;
    setStatus(`${state.command}: ${(1000 * header.seconds).toFixed(0)} ms on the server, ${latency.toFixed(0)} ms to the screen; ${header.moved} vertices moved (at most ${header.max_displacement.toFixed(3)} mean edge lengths), ${header.flipped_faces} faces flipped` + (header.volume_change_percent == null ? '' : `, volume ${header.volume_change_percent.toFixed(3)} %`));
    $('command-line').textContent = header.command;
  } catch (e) {
    studio.lastError = String(e.message || e);
    setStatus(studio.lastError, true);
  } finally {
    studio.busy = false;
    if (pending) run();
    else if (transferStale) { transferStale = false; updateTransfer(); }
  }
}
function setStatus(text, error = false) {
  $('status').textContent = text;
  $('status').className = error ? 'error' : '';
}

// ---------------------------------------------------------------- transfer plot
let transferSeq = 0;
async function updateTransfer() {
  const seq = ++transferSeq;
  let t;
  try { t = await postJson('/api/transfer', requestBody()); } catch (e) { t = { k: [], curves: [] }; }
  if (seq !== transferSeq) return;
  const c = $('transfer'), g = c.getContext('2d'), W = c.width, H = c.height, m = 24;
  g.clearRect(0, 0, W, H);
  let lo = -0.2, hi = 1.1;
  for (const curve of t.curves) for (const f of curve.f) { lo = Math.min(lo, f); hi = Math.max(hi, f); }
  lo = Math.max(lo, -1.5); hi = Math.min(hi, 1.5);
  const X = (k) => m + (k / 2) * (W - m - 6), Y = (f) => H - m - ((f - lo) / (hi - lo)) * (H - m - 6);
  g.strokeStyle = '#999'; g.lineWidth = 1; g.beginPath();
  g.moveTo(X(0), Y(0)); g.lineTo(X(2), Y(0)); g.moveTo(X(0), Y(lo)); g.lineTo(X(0), Y(hi)); g.stroke();
  g.fillStyle = '#666'; g.font = '10px sans-serif';
  g.fillText('0', X(0) - 3, H - 8); g.fillText('1', X(1) - 3, H - 8); g.fillText('2', X(2) - 6, H - 8); g.fillText('k', X(1.9), Y(0) - 4);
  g.fillText('1', 4, Y(1) + 3); g.fillText('0', 4, Y(0) + 3);
  g.setLineDash([3, 3]); g.beginPath(); g.moveTo(X(0), Y(1)); g.lineTo(X(2), Y(1)); g.stroke(); g.setLineDash([]);
  const colours = ['#c33', '#36c'];
  t.curves.forEach((curve, i) => {
    g.strokeStyle = colours[i % 2]; g.lineWidth = 1.6; g.beginPath();
    curve.f.forEach((f, j) => { const x = X(t.k[j]), y = Y(Math.max(lo, Math.min(hi, f))); j ? g.lineTo(x, y) : g.moveTo(x, y); });
    g.stroke();
    g.fillStyle = colours[i % 2];
    g.fillText(`f(k), ${curve.signal}, ${curve.steps} steps`, m + 6, 12 + 12 * i);
  });
  updatePlan();
}

// ---------------------------------------------------------------- plan
// What denoise will run, as the library resolved it (POST /api/plan, the
// JSON of `meshfilter denoise --plan`): the page shows it, it decides nothing.
let planSeq = 0;
async function updatePlan() {
  const seq = ++planSeq, el = $('plan');
  if (state.command !== 'denoise') { el.textContent = ''; return; }
  let text;
  try { text = planText(await postJson('/api/plan', requestBody())); } catch (e) { text = `plan: ${e.message}`; }
  if (seq === planSeq) el.textContent = text;
}
function planText(p) {
  const lines = [`preset: ${p.preset ?? 'none (the organic defaults under the knobs given)'}`];
  if (p.auto) lines.push(`auto chose ${p.auto.chose} on a sample of ${p.auto.judged_faces} faces`);
  else if (p.runs.length === 2) lines.push('auto: runs both candidates and keeps one');
  for (const r of p.runs) {
    const w = r.normal_weights, n = r.normal_filter, v = r.phase2;
    const scales = [w.spatial_sigma && `spatial σ ${w.spatial_sigma}`, w.range_sigma && `range σ ${w.range_sigma}`,
      w.radius && `radius ${w.radius}`].filter(Boolean).join(', ');
    const phase2 = v.integrate === 'steps' ? `${v.vertex_filter.steps} ${v.vertex_update} vertex steps`
      : `ψ solved (ε ${v.fidelity}, ${v.solver})`;
    lines.push(`${r.preset ?? 'custom'}: ${r.rounds} × (${n.steps} ${n.kind} normal steps, ${w.mode} weights` +
      `${scales ? ` (${scales})` : ''}, ${w.neighbours} neighbours; ${phase2})${r.choose_scale ? '; chooses its spatial scale' : ''}`);
  }
  return lines.join('\n');
}

// ---------------------------------------------------------------- wiring
function wire_() {
  $('command').addEventListener('change', () => change(() => { state.command = $('command').value; buildParams(); }));
  $('shading').addEventListener('change', () => { material.flatShading = $('shading').value === 'flat'; material.needsUpdate = true; showPositions(); });
  $('wireframe').addEventListener('change', () => { wire.visible = $('wireframe').checked; draw(); });
  $('colour').addEventListener('change', () => { applyColours(); draw(); });
  $('show').addEventListener('change', showPositions);
  $('reset-view').addEventListener('click', frame);
  for (const r of document.querySelectorAll('input[name=pick]')) r.addEventListener('change', () => setPickMode(pickMode()));
  $('clear-picks').addEventListener('click', () => change(() => {
    state.fixedVertices.clear(); state.fixedFaces.clear(); state.creases.clear(); state.designFaces.clear(); state.edits = [];
  }));
  $('angle-range').addEventListener('input', () => { $('angle').value = $('angle-range').value; });
  $('angle').addEventListener('input', () => { $('angle-range').value = $('angle').value; });
  $('rotate').addEventListener('click', () => {
    if (!state.designFaces.size) { setStatus('pick the faces to rotate first ("faces to rotate")', true); return; }
    const axis = ['x', 'y', 'z'].map((c) => Number($(`axis-${c}`).value));
    if (!(Math.hypot(...axis) > 0)) { setStatus('the rotation axis must not be zero', true); return; }
    change(() => {
      state.edits.push({ faces: [...state.designFaces], axis, angle: Number($('angle').value) });
      state.command = 'integrate';
      $('command').value = 'integrate';
      buildParams();
    });
    $('edits').textContent = `${state.edits.length} rotation(s) of face normals`;
  });
  $('undo').addEventListener('click', () => {
    const last = history.pop();
    if (!last) return;
    restore(last);
    $('command').value = state.command;
    buildParams();
    $('edits').textContent = state.edits.length ? `${state.edits.length} rotation(s) of face normals` : '';
    refresh();
  });
  $('compare').addEventListener('click', async () => {
    try {
      const c = await postJson('/api/compare', {});
      const rows = [['mean normal angle error', `${c.mean_angle_deg.toFixed(3)}°`], ['E_v (area-weighted RMS)', c.ev.toExponential(3)],
        ['mean distance', c.mean_dist.toExponential(3)], ['Hausdorff distance', c.hausdorff.toExponential(3)],
        ['volume change', c.volume_change_percent == null ? 'n/a (open)' : `${c.volume_change_percent.toFixed(3)} %`],
        ['tangential drift (RMS)', c.tangential_rms.toExponential(3)], ['flipped faces', c.flipped_faces], ['degenerate faces', c.degenerate_faces]];
      $('metrics').innerHTML = '';
      for (const [k, v] of rows) { const tr = $('metrics').insertRow(); tr.insertCell().textContent = k; tr.insertCell().textContent = v; }
    } catch (e) { setStatus(String(e.message || e), true); }
  });
  $('save').addEventListener('click', async () => {
    try {
      const s = await postJson('/api/save', requestBody({ name: $('save-name').value, overwrite: $('overwrite').checked, allow_collapse: $('allow-collapse').checked }));
      $('saved').textContent = `wrote ${s.written.join(', ')}`;
      $('command-line').textContent = s.command;
      studio.saved = s;
    } catch (e) { setStatus(String(e.message || e), true); studio.saveError = String(e.message || e); }
  });
  $('upload').addEventListener('change', async () => {
    const file = $('upload').files[0];
    if (!file) return;
    setStatus(`uploading ${file.name}…`);
    const r = await fetch('/api/upload', { method: 'POST', headers: { 'X-File-Name': encodeURIComponent(file.name) }, body: file });
    const v = await r.json().catch(() => ({ error: `${r.status}` }));
    if (!r.ok) { setStatus(v.error, true); return; }
    history.length = 0;
    state.fixedVertices.clear(); state.fixedFaces.clear(); state.creases.clear(); state.designFaces.clear(); state.edits = [];
    await loadMesh();
    refresh();
  });
}

async function start() {
  PARAMS = await (await fetch('/api/knobs')).json();
  wire_();
  buildParams();
  setPickMode('none');
  await loadMesh();
  drawOverlays();
  await updateTransfer();
  studio.ready = true;
  scheduleRun();
}
start().catch((e) => setStatus(`could not start: ${e.message || e}`, true));
