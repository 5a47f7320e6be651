// The bluedart page: submits a mesh to this server's API (proto/openapi.yaml), follows the job,
// then shows the samples in 3D coloured by class (or by their own colours, when the job's
// `attributes` gave them) over the input mesh (with output=mesh: over the remeshed surface
// and its edges as a wireframe, with a switch back to the input), the spectrum figure the
// server renders (the CLI's SVG), the run figures and download links. Everything it loads
// comes from this server; a bearer token, when given, goes in the Authorization header.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';

// Class colours (the legend's, app.css): 0 smooth, 1 sharp, 2 corner; corners drawn largest.
const kClasses = [
  { name: 'smooth', color: '#1f77b4', size: 3 },
  { name: 'sharp', color: '#ff7f0e', size: 4 },
  { name: 'corner', color: '#d62728', size: 8 },
];
const kPollMs = 1000;
// The remesh's edges (output=mesh), a colour no class uses.
const kWireColour = '#2ca02c';
const kPointFormats = ['glb', 'ply', 'drc', 'xyz'];
const kMeshFormats = ['glb', 'ply', 'obj', 'off'];

const $ = (id) => document.getElementById(id);

function authHeaders() {
  const token = $('token').value.trim();
  return token ? { Authorization: `Bearer ${token}` } : {};
}

// The API's error body {"error": {"code", "message"}} as text, or the HTTP status when the
// answer is not one.
async function apiError(response) {
  const text = await response.text();
  try {
    const body = JSON.parse(text);
    if (body && body.error && typeof body.error.message === 'string') {
      return `${body.error.message} (${body.error.code}, HTTP ${response.status})`;
    }
  } catch (_) { /* not JSON */ }
  return `HTTP ${response.status} ${response.statusText}`;
}

async function api(path, options = {}) {
  const response = await fetch(path, { ...options, headers: { ...authHeaders(), ...(options.headers || {}) } });
  if (!response.ok) throw new Error(await apiError(response));
  return response;
}

function showError(message) {
  $('error').textContent = message;
  $('error').hidden = false;
  document.body.dataset.state = 'error';
}

function setProgress(status) {
  $('progress-panel').hidden = false;
  $('progress').value = status.progress;
  $('progress-text').textContent = `${status.state}, ${status.stage}: ${Math.round(status.progress * 100)} %`;
}

// --- 3D view --------------------------------------------------------------------------------

const view = {
  renderer: null, scene: null, camera: null, controls: null,
  render() { if (this.renderer) this.renderer.render(this.scene, this.camera); },
};

function setUpView() {
  const canvas = $('view');
  view.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  view.renderer.setPixelRatio(1);
  view.renderer.setSize(canvas.width, canvas.height, false);
  view.renderer.setClearColor('#f3f3f3');
  view.camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.01, 1000);
  view.controls = new OrbitControls(view.camera, canvas);
  view.controls.addEventListener('change', () => view.render());
}

function clearScene() {
  view.scene = new THREE.Scene();
  view.scene.add(new THREE.AmbientLight('#ffffff', 1.2));
  const light = new THREE.DirectionalLight('#ffffff', 2.0);
  light.position.set(1, 2, 3);
  view.camera.add(light);
  view.scene.add(view.camera);
}

// sRGB-encoded byte -> linear value (IEC 61966-2-1, as glTF defines it), as a table.
const kSrgbToLinear = Float32Array.from({ length: 256 }, (_, i) => {
  const c = i / 255;
  return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
});

// Binary little-endian PLY of the points (GET .../points?format=ply): x y z nx ny nz float,
// class uchar, radius float, and with the job's `attributes` red green blue uchar (sRGB), UVs,
// face index and barycentrics; read by the header's property list. `colors` (linear RGB, as
// three.js's vertex colours want them) is null when the points have none.
function parsePointsPly(buffer) {
  const bytes = new Uint8Array(buffer);
  const marker = 'end_header\n';
  let end = -1;
  for (let i = 0; i + marker.length <= Math.min(bytes.length, 1 << 20); ++i) {
    if (bytes[i] === 0x65 && String.fromCharCode(...bytes.subarray(i, i + marker.length)) === marker) { end = i + marker.length; break; }
  }
  if (end < 0) throw new Error('points: no PLY header');
  const header = new TextDecoder().decode(bytes.subarray(0, end)).split('\n');
  const types = {
    char: ['getInt8', 1], int8: ['getInt8', 1], uchar: ['getUint8', 1], uint8: ['getUint8', 1],
    short: ['getInt16', 2], int16: ['getInt16', 2], ushort: ['getUint16', 2], uint16: ['getUint16', 2],
    int: ['getInt32', 4], int32: ['getInt32', 4], uint: ['getUint32', 4], uint32: ['getUint32', 4],
    float: ['getFloat32', 4], float32: ['getFloat32', 4], double: ['getFloat64', 8], float64: ['getFloat64', 8],
  };
  let count = 0;
  let inVertex = false;
  const properties = [];
  for (const line of header) {
    const words = line.trim().split(/\s+/);
    if (words[0] === 'element') { inVertex = words[1] === 'vertex'; if (inVertex) count = Number(words[2]); }
    if (words[0] === 'property' && inVertex) {
      if (!types[words[1]]) throw new Error(`points: PLY property type '${words[1]}' is not read by this page`);
      properties.push({ type: words[1], name: words[2] });
    }
  }
  let stride = 0;
  const offset = {};
  for (const property of properties) {
    const [getter, size] = types[property.type];
    offset[property.name] = { at: stride, getter };
    stride += size;
  }
  const data = new DataView(buffer, end);
  const read = (i, name) => {
    const field = offset[name];
    return data[field.getter](i * stride + field.at, true);
  };
  const hasColors = Boolean(offset.red && offset.green && offset.blue);
  // sRGB bytes through the table; a float colour (0..1, sRGB as PLY tools write it) by formula.
  const linear = (value, field) => {
    if (field.getter === 'getUint8') return kSrgbToLinear[value];
    const c = Math.min(Math.max(value, 0), 1);
    return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
  };
  const points = {
    positions: new Float32Array(count * 3),
    classes: new Uint8Array(count),
    colors: hasColors ? new Float32Array(count * 3) : null,
  };
  for (let i = 0; i < count; ++i) {
    points.positions[3 * i] = read(i, 'x');
    points.positions[3 * i + 1] = read(i, 'y');
    points.positions[3 * i + 2] = read(i, 'z');
    points.classes[i] = offset.class ? read(i, 'class') : 0;
    if (hasColors) {
      points.colors[3 * i] = linear(read(i, 'red'), offset.red);
      points.colors[3 * i + 1] = linear(read(i, 'green'), offset.green);
      points.colors[3 * i + 2] = linear(read(i, 'blue'), offset.blue);
    }
  }
  return points;
}

// OFF text: counts, vertices, polygons (fanned into triangles); GET .../mesh?format=off too.
function parseOff(text) {
  const words = text.replace(/#[^\n]*/g, ' ').trim().split(/\s+/);
  let at = /^[A-Z]*OFF$/.test(words[0]) ? 1 : 0;
  const vertexCount = Number(words[at++]); const faceCount = Number(words[at++]); at++;
  const positions = [];
  for (let i = 0; i < vertexCount; ++i) positions.push(Number(words[at++]), Number(words[at++]), Number(words[at++]));
  const indices = [];
  for (let f = 0; f < faceCount; ++f) {
    const n = Number(words[at++]); const corners = [];
    for (let k = 0; k < n; ++k) corners.push(Number(words[at++]));
    for (let k = 1; k + 1 < n; ++k) indices.push(corners[0], corners[k], corners[k + 1]);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  geometry.setIndex(indices);
  return geometry;
}

// The input mesh as a three.js object, when it is a format the page reads (not Draco).
async function inputObject(file, buffer) {
  const name = file.name.toLowerCase();
  const material = new THREE.MeshStandardMaterial({
    color: '#b9b9b9', roughness: 0.85, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
  const text = () => new TextDecoder().decode(buffer);
  const head = new TextDecoder().decode(new Uint8Array(buffer, 0, Math.min(buffer.byteLength, 64)));
  const meshOf = (geometry) => {
    if (!geometry.getAttribute('normal')) geometry.computeVertexNormals();
    return new THREE.Mesh(geometry, material);
  };
  if (head.startsWith('glTF') || name.endsWith('.gltf') || name.endsWith('.glb')) {
    const gltf = await new GLTFLoader().parseAsync(buffer, '');
    gltf.scene.traverse((node) => { if (node.isMesh) node.material = material; });
    return gltf.scene;
  }
  if (head.startsWith('ply')) return meshOf(new PLYLoader().parse(buffer));
  if (/^\s*[A-Z]*OFF\b/.test(head) || name.endsWith('.off')) return meshOf(parseOff(text()));
  if (name.endsWith('.obj')) {
    const group = new OBJLoader().parse(text());
    group.traverse((node) => { if (node.isMesh) node.material = material; });
    return group;
  }
  return null;
}

// One THREE.Points per class (corners drawn largest), each with two materials: its class
// colour, and (when the points have colours) the points' own colours. The renderer's output is
// sRGB, three.js's working space linear, so the linear vertex colours display as the asset's.
function pointsObjects(points) {
  const group = new THREE.Group();
  kClasses.forEach((cls, index) => {
    const positions = [];
    const colors = [];
    for (let i = 0; i < points.classes.length; ++i) {
      if (points.classes[i] !== index) continue;
      positions.push(points.positions[3 * i], points.positions[3 * i + 1], points.positions[3 * i + 2]);
      if (points.colors) colors.push(points.colors[3 * i], points.colors[3 * i + 1], points.colors[3 * i + 2]);
    }
    if (positions.length === 0) return;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    const byClass = new THREE.PointsMaterial({ color: cls.color, size: cls.size, sizeAttenuation: false });
    const object = new THREE.Points(geometry, byClass);
    object.userData.byClass = byClass;
    if (points.colors) {
      geometry.setAttribute('color', new THREE.Float32BufferAttribute(colors, 3));
      object.userData.byColour = new THREE.PointsMaterial({ vertexColors: true, size: cls.size, sizeAttenuation: false });
    }
    object.renderOrder = index;
    group.add(object);
  });
  return group;
}

// True when every RGB triple of `colors` is the same.
function uniformColour(colors) {
  for (let i = 3; i < colors.length; ++i) {
    if (colors[i] !== colors[i % 3]) return false;
  }
  return true;
}

// Draws the points by their own colours or by class.
function colourPoints(cloud, byColour) {
  for (const object of cloud.children) {
    object.material = byColour && object.userData.byColour ? object.userData.byColour : object.userData.byClass;
  }
  document.body.dataset.colouring = byColour ? 'colour' : 'class';
  view.render();
}

// The remesh of an output=mesh job: its surface, shaded and pushed back a little so that its
// edges and the points stay in front, and its edges as lines.
function remeshObjects(geometry) {
  geometry.computeVertexNormals();
  const group = new THREE.Group();
  group.add(new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
    color: '#d8d8d8', roughness: 0.9, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  })));
  group.add(new THREE.LineSegments(new THREE.WireframeGeometry(geometry),
                                   new THREE.LineBasicMaterial({ color: kWireColour, depthWrite: false })));
  // Drawn before the points and without writing depth, so that a point wins over the edges
  // meeting at its vertex (both are tested against the surface only).
  for (const child of group.children) child.renderOrder = -1;
  return group;
}

// Shows the remesh (surface and edges) or the input mesh under the points.
function showRemesh(remesh, input, on) {
  remesh.visible = on;
  if (input) input.visible = !on;
  document.body.dataset.wireframe = on ? 'on' : 'off';
  view.render();
}

function frame(object) {
  const box = new THREE.Box3().setFromObject(object);
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-6);
  const distance = radius / Math.sin(THREE.MathUtils.degToRad(view.camera.fov / 2));
  view.camera.near = distance / 100;
  view.camera.far = distance * 100;
  view.camera.position.copy(center).add(new THREE.Vector3(0.9, 0.7, 1.0).normalize().multiplyScalar(distance));
  view.camera.updateProjectionMatrix();
  view.controls.target.copy(center);
  view.controls.update();
}

async function showPoints(id, file, buffer, status) {
  const response = await api(`/v1/jobs/${id}/points?format=ply`);
  const points = parsePointsPly(await response.arrayBuffer());
  clearScene();
  const cloud = pointsObjects(points);
  view.scene.add(cloud);
  // The colour switch is offered when the points carry colours; they are shown by them first
  // unless every point has the same colour (one untextured material): the classes say more.
  const toggle = $('by-colour');
  $('colour-switch').hidden = !points.colors;
  toggle.checked = Boolean(points.colors) && !uniformColour(points.colors);
  toggle.onchange = () => colourPoints(cloud, toggle.checked);
  colourPoints(cloud, toggle.checked);
  let note = 'drag to orbit, scroll to zoom';
  let mesh = null;
  try {
    mesh = await inputObject(file, buffer);
    if (mesh) view.scene.add(mesh); else note += '; the input mesh is not shown (Draco is not read by this page)';
  } catch (error) {
    note += `; the input mesh is not shown (${error.message})`;
  }
  // output=mesh: the remesh's surface and edges, on first, with a switch back to the input.
  const isMesh = status.result.output === 'mesh';
  const wireSwitch = $('show-wireframe');
  $('wireframe-switch').hidden = !isMesh;
  delete document.body.dataset.wireframe;
  if (isMesh) {
    const text = await (await api(`/v1/jobs/${id}/mesh?format=off`)).text();
    const remesh = remeshObjects(parseOff(text));
    view.scene.add(remesh);
    wireSwitch.checked = true;
    wireSwitch.onchange = () => showRemesh(remesh, mesh, wireSwitch.checked);
    showRemesh(remesh, mesh, true);
    note += `; the remesh: ${status.result.mesh.vertices} vertices, ${status.result.mesh.faces} triangles`;
  }
  $('view-note').textContent = note;
  frame(cloud);
  view.render();
}

// --- figures and downloads ------------------------------------------------------------------

function fillTable(table, rows) {
  table.replaceChildren(...rows.map(([label, value]) => {
    const tr = document.createElement('tr');
    for (const text of [label, value]) {
      const td = document.createElement('td');
      td.textContent = text;
      tr.append(td);
    }
    return tr;
  }));
}

const fixed = (value, digits = 3) => (value === null || value === undefined ? 'n/a' : Number(value).toFixed(digits));

function showRunFigures(status) {
  const r = status.result;
  const t = status.timings;
  $('count-smooth').textContent = r.per_class.smooth;
  $('count-sharp').textContent = r.per_class.sharp;
  $('count-corner').textContent = r.per_class.corner;
  fillTable($('run-figures'), [
    ['points', `${r.count} of ${r.requested} requested${r.truncated ? ' (truncated)' : ''}`],
    ['input', `${r.input_format}, ${r.input_vertices} vertices, ${r.input_faces} faces`],
    ['surface area', fixed(r.surface_area, 4)],
    ['R_min', fixed(r.min_radius, 5)],
    ['radius scale', fixed(r.radius_scale)],
    ['passes', String(r.passes)],
    ['M_sub', `${r.subdivision_levels} levels, ${r.sub_vertices} vertices${r.subdivision_budget_limited ? ' (budget)' : ''}`],
    ['rho', fixed(r.rho)],
    ['seed', String(status.options.seed)],
    ['attributes', `${(r.attributes || []).join(', ') || 'none'} (asked: ${status.options.attributes})${r.texture_lookups ? `, ${r.texture_lookups} texture lookups` : ''}`],
    ...meshFigures(r.mesh),
    ...(r.warnings || []).map((warning) => ['warning', warning]),
    ['time', `decode ${fixed(t.decode_ms, 0)} ms, sample ${fixed(t.sample_ms, 0)} ms, attributes ${fixed(t.attributes_ms, 0)} ms, spectrum ${fixed(t.spectrum_ms, 0)} ms, encode ${fixed(t.encode_ms, 0)} ms`],
  ]);
}

// The remesh report's rows (none for a point-set job).
function meshFigures(m) {
  if (!m) return [];
  const histogram = m.angle_histogram.map((count, bin) => (count ? `${bin * 10}-${bin * 10 + 10}: ${count}` : null)).filter(Boolean).join(', ');
  const topology = (t) => `${t.components} component(s), Euler ${t.euler}, ${t.boundary_loops} boundary loop(s)`;
  return [
    ['mesh', `${m.vertices} vertices, ${m.faces} triangles, ${m.manifold ? 'two-manifold' : 'not manifold'}`],
    ['angles', `${fixed(m.min_angle_degrees, 1)} to ${fixed(m.max_angle_degrees, 1)} deg, ${m.angles_below_30} below 30 (${m.angles_below_30_at_sharp_corners} at sharp corners, ${m.angles_below_30_away_from_sharp_corners} in triangles away from them)`],
    ['angle histogram', histogram],
    ['Hausdorff', `${fixed(m.hausdorff, 5)} (${fixed(100 * m.hausdorff_over_diagonal, 3)} % of the diagonal)`],
    ['repairs', `${m.repairs.added_vertices} vertices added, ${m.repairs.inserted_vertices} inserted, ${m.repairs.snapped_vertices} snapped to features, ${m.repairs.dropped_triangles} triangles dropped, ${m.repairs.filled_holes} holes filled`],
    ['improvement', `${m.flips} flips, ${m.smoothing_moves} smoothing moves, angle repair ${m.angle_repair_moves} moves and ${m.angle_repair_flips} flips`],
    ['count rounds', `${m.count_rounds}${m.count_rounds > 1 ? ' (the samples drawn again with a lowered target: the repairs had added vertices)' : ''}`],
    ['topology', `input ${topology(m.topology.input)}; output ${topology(m.topology.output)}`],
  ];
}

function setUpDownloads(id, status) {
  const written = status.result.attributes || [];
  $('downloads-carry').textContent = `Each point: position, normal, class, radius${written.length ? `, ${written.join(', ')}` : ''} (attributes ${status.options.attributes}; choose before sampling).`;
  for (const format of kPointFormats) {
    const link = $(`download-${format}`);
    link.href = `/v1/jobs/${id}/points?format=${format}`;
    link.download = `${id}.${format}`;
    link.textContent = `${id.slice(0, 8)}.${format}`;
  }
  const isMesh = status.result.output === 'mesh';
  $('mesh-downloads').hidden = !isMesh;
  for (const format of kMeshFormats) {
    const link = $(`download-mesh-${format}`);
    link.href = isMesh ? `/v1/jobs/${id}/mesh?format=${format}` : '';
    link.download = `${id}.mesh.${format}`;
    link.textContent = `${id.slice(0, 8)}.mesh.${format}`;
  }
}

// With a token the browser cannot add the header to a plain link: fetch and save instead.
function interceptDownloads() {
  const ids = [...kPointFormats.map((f) => `download-${f}`), ...kMeshFormats.map((f) => `download-mesh-${f}`)];
  for (const id of ids) {
    $(id).addEventListener('click', async (event) => {
      if (!$('token').value.trim()) return;
      event.preventDefault();
      const link = event.currentTarget;
      try {
        const blob = await (await api(link.getAttribute('href'))).blob();
        const save = document.createElement('a');
        save.href = URL.createObjectURL(blob);
        save.download = link.download;
        save.click();
        setTimeout(() => URL.revokeObjectURL(save.href), 10000);
      } catch (error) {
        showError(error.message);
      }
    });
  }
}

async function showSpectrum(id) {
  const [json, svg] = await Promise.all([
    api(`/v1/jobs/${id}/spectrum`).then((r) => r.json()),
    api(`/v1/jobs/${id}/spectrum.svg`).then((r) => r.blob()),
  ]);
  const image = $('spectrum-svg');
  const loaded = new Promise((resolve, reject) => { image.onload = resolve; image.onerror = () => reject(new Error('the spectrum figure did not load')); });
  image.src = URL.createObjectURL(svg);
  const a = json.average;
  fillTable($('spectrum-figures'), [
    ['runs', String(json.runs.length)],
    ['rho (d_min / d_max)', fixed(a.rho)],
    ['mean NN distance', `${fixed(a.mean_nn_distance)} d_max`],
    ['low-frequency energy', fixed(a.low_frequency_energy)],
    ['peak', `${fixed(a.peak_height, 2)} at ${fixed(a.peak_frequency, 2)} / d_max`],
    ['anisotropy', `${fixed(a.anisotropy_mean_db, 1)} dB`],
    ['coverage ratio', fixed(a.coverage_ratio, 2)],
  ]);
  $('spectrum-panel').hidden = false;
  await loaded;
}

// --- the job --------------------------------------------------------------------------------

// Long polls: the server answers at each change of state or stage, else after kPollMs (so the
// bar's progress moves at least that often). A server whose waiters are all taken answers at
// once (X-Bluedart-Wait: busy): then pause before asking again, never spin.
async function waitForJob(status) {
  while (status.state === 'queued' || status.state === 'running') {
    setProgress(status);
    const response = await api(`/v1/jobs/${status.id}?wait=${kPollMs}ms`);
    if (response.headers.get('X-Bluedart-Wait') === 'busy') {
      await new Promise((resolve) => setTimeout(resolve, 250));
    }
    status = await response.json();
  }
  setProgress(status);
  return status;
}

async function submit(event) {
  event.preventDefault();
  const file = $('mesh-file').files[0];
  if (!file) { showError('choose a mesh file first'); return; }
  $('error').hidden = true;
  $('progress-panel').hidden = true;
  $('result').hidden = true;
  $('spectrum-panel').hidden = true;
  $('submit').disabled = true;
  document.body.dataset.state = 'running';
  try {
    const buffer = await file.arrayBuffer();
    const query = new URLSearchParams({
      samples: $('samples').value, seed: $('seed').value,
      adaptive: String(!$('uniform').checked), exact: String($('exact').checked),
      spectrum: String($('spectrum').checked), attributes: $('attributes').value,
    });
    if ($('output').value === 'mesh') query.set('output', 'mesh');
    if ($('spectrum').checked) query.set('runs', $('runs').value);
    const accepted = await (await api(`/v1/jobs?${query}`, {
      method: 'POST', body: buffer, headers: { 'Content-Type': 'application/octet-stream' },
    })).json();
    const status = await waitForJob(accepted);
    if (status.state !== 'succeeded') {
      throw new Error(status.error ? `${status.error.message} (${status.error.code})` : `job ${status.state}`);
    }
    $('result').hidden = false;
    showRunFigures(status);
    setUpDownloads(status.id, status);
    await showPoints(status.id, file, buffer, status);
    if (status.result.has_spectrum) await showSpectrum(status.id);
    document.body.dataset.state = 'done';
    document.body.dataset.job = status.id;
  } catch (error) {
    showError(error.message);
  } finally {
    $('submit').disabled = false;
  }
}

function setUpDrop() {
  const zone = $('drop-zone');
  const input = $('mesh-file');
  const label = () => { $('drop-text').textContent = input.files[0] ? `${input.files[0].name} (${input.files[0].size} bytes)` : 'Choose or drop a mesh'; };
  zone.addEventListener('dragover', (event) => { event.preventDefault(); zone.classList.add('dragging'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('dragging'));
  zone.addEventListener('drop', (event) => {
    event.preventDefault();
    zone.classList.remove('dragging');
    if (event.dataTransfer.files.length > 0) { input.files = event.dataTransfer.files; label(); }
  });
  input.addEventListener('change', label);
}

setUpView();
setUpDrop();
interceptDownloads();
$('job-form').addEventListener('submit', submit);
document.body.dataset.state = 'ready';
