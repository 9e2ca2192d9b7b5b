// The page that `dhik view` writes: reads the embedded JSON (see ARCHITECTURE.md, "The view's
// data"), draws the arm, and moves it from the sliders with its own forward kinematics.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { abcFromMatrix, forwardKinematics, inLengthUnit, unitFactors } from './kinematics.js';
import { ArmScene } from './scene.js';

const data = JSON.parse(document.getElementById('dhik-data').textContent);
const robot = data.robot;
const units = robot.units;
const factor = unitFactors(units);
const n = robot.joints.length;
const jointFactor = robot.joints.map((j) => (j.type === 'revolute' ? factor.angle : factor.length));
const lengthDigits = units.length === 'mm' ? 3 : 6; // the readout shows a micrometre
const angleDigits = units.angle === 'deg' ? 3 : 5;
const fmt = (v, digits = 3) => (Math.abs(v) < 0.5 * 10 ** -digits ? 0 : v).toFixed(digits);
const el = (tag, attrs = {}, text = '') => {
  const e = document.createElement(tag);
  Object.assign(e, attrs);
  if (text) e.textContent = text;
  return e;
};

// --- the scene -----------------------------------------------------------------------------------
const view = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
view.appendChild(renderer.domElement);
const arm = new ArmScene(robot, robot.reach, data.target ? data.target.matrix : null);
const camera = new THREE.PerspectiveCamera(40, 1, 0.001 * arm.size, 100 * arm.size);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
const render = () => renderer.render(arm.scene, camera);
controls.addEventListener('change', render);

function resize() {
  const w = view.clientWidth || 1, h = view.clientHeight || 1;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}
window.addEventListener('resize', resize);

// --- the state: q in the robot's units, as the sliders show it; the FK converts it to SI ------------
let q = new Array(n).fill(0);
const toSI = (values) => values.map((v, i) => v * jointFactor[i]);
const fromSI = (values) => values.map((v, i) => v / jointFactor[i]);
let fk = forwardKinematics(robot, toSI(q));

// Slider range in the robot's units: the limits, or +-180 deg (+-pi rad) for a continuous joint.
const range = (j, i) => (j.limits ? j.limits : [-Math.PI, Math.PI]).map((v) => v / jointFactor[i]);
const jointUnit = (j) => (j.type === 'revolute' ? units.angle : units.length);

const panel = document.getElementById('panel');
panel.append(el('h1', {}, robot.name));
panel.append(el('p', { className: 'small' }, `${robot.convention} D-H, ${units.length} and ${units.angle}`));
if (robot.source) panel.append(el('p', { className: 'small' }, robot.source));

const configurationBox = el('div', { id: 'configurations' });
const pathBox = el('div', { id: 'path' });
const sliderBox = el('div', { id: 'joints' });
const readout = el('pre', { id: 'readout' });
panel.append(configurationBox, pathBox, el('h2', {}, 'Joints'), sliderBox, el('h2', {}, 'Readout'), readout);
panel.append(el('p', { className: 'small' }, 'Drag to orbit, wheel to zoom, right-drag to pan.'));

const sliders = robot.joints.map((j, i) => {
  const [lo, hi] = range(j, i);
  const row = el('label', { className: 'joint' });
  const input = el('input', { type: 'range', min: String(lo), max: String(hi), step: 'any', id: `q${i + 1}` });
  const value = el('span', { className: 'value' });
  input.addEventListener('input', () => {
    q[i] = Number(input.value);
    update();
  });
  row.append(el('span', { className: 'name' }, `J${i + 1}`), input, value);
  sliderBox.append(row);
  return { input, value, unit: jointUnit(j) };
});

function update() {
  fk = forwardKinematics(robot, toSI(q));
  arm.update(fk);
  sliders.forEach((s, i) => {
    s.input.value = String(q[i]);
    s.value.textContent = `${fmt(q[i], 2)} ${s.unit}`;
  });
  const pose = toolPose();
  let text = `q    ${jointValues().map((v) => fmt(v, 2)).join(' ')}\n`;
  text += `xyz  ${pose.slice(0, 3).map((v) => fmt(v, lengthDigits)).join(' ')} ${units.length}\n`;
  text += `ABC  ${pose.slice(3).map((v) => fmt(v, angleDigits)).join(' ')} ${units.angle}\n`;
  text += '     R = RotZ(A) RotY(B) RotX(C)';
  if (data.target) {
    const t = data.target.matrix;
    const d = Math.hypot(t[3] - fk.tool[3], t[7] - fk.tool[7], t[11] - fk.tool[11]);
    text += `\ntarget: ${fmt(d / factor.length, lengthDigits)} ${units.length} away`;
  }
  readout.textContent = text;
  render();
}

const jointValues = () => q.slice();
function toolPose() {
  const abc = abcFromMatrix(fk.tool);
  return [fk.tool[3], fk.tool[7], fk.tool[11]].map((v) => v / factor.length).concat(abc.map((v) => v / factor.angle));
}

// --- configurations (--q, --pose's solution, --configurations, --all) -------------------------------
let current = -1;
const configurationButtons = [];
function selectConfiguration(k) {
  current = k;
  q = fromSI(data.configurations[k].q);
  configurationButtons.forEach((b, i) => b.classList.toggle('current', i === k));
  update();
}
if (data.configurations.length > 0) {
  configurationBox.append(el('h2', {}, `Configurations (${data.configurations.length})`));
  data.configurations.forEach((c, k) => {
    const b = el('button', { className: 'configuration' }, c.within_limits ? c.label : `${c.label} (outside the limits)`);
    b.addEventListener('click', () => selectConfiguration(k));
    configurationBox.append(b);
    configurationButtons.push(b);
  });
}

// --- a path: one configuration per step, with a time slider ---------------------------------------
const path = data.path;
let playing = null;
// Playing runs through the path's own times: each step shows until the next step's time, the last
// for the steps' mean length, and the whole takes 3 s (20 ms a step for long paths). So a step
// twice as long shows twice as long; evenly timed rows (or none: the row numbers) step evenly.
const playMs = path ? Math.max(3000, path.q.length * 20) : 0;
function pathSpan() {
  const steps = path.q.length;
  const span = steps > 1 ? ((path.times[steps - 1] - path.times[0]) * steps) / (steps - 1) : 0;
  return span > 0 && Number.isFinite(span) ? span : 0;
}
/// The step shown at `fraction` in [0, 1) of the playback.
function pathIndexAt(fraction) {
  const steps = path.q.length;
  const span = pathSpan();
  if (span === 0) return Math.min(steps - 1, Math.floor(fraction * steps)); // one time for all: evenly
  const t = path.times[0] + fraction * span;
  let lo = 0;
  let hi = steps - 1; // the last step whose time is at or before t
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (path.times[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}
/// Where in [0, 1) of the playback step k starts.
function pathFractionOf(k) {
  const span = pathSpan();
  return span === 0 ? k / path.q.length : (path.times[k] - path.times[0]) / span;
}
function setPathIndex(k) {
  q = fromSI(path.q[k]);
  pathSlider.value = String(k);
  const time = path.time_label === 'row' ? '' : ` — ${path.time_label} ${path.times[k]}`;
  pathTime.textContent = `${path.labels[k]}${time} (${k + 1}/${path.q.length})`;
  update();
}
const pathSlider = el('input', { type: 'range', min: '0', step: '1', id: 'path-time' });
const pathTime = el('span', { className: 'value' });
if (path) {
  pathSlider.max = String(path.q.length - 1);
  pathSlider.addEventListener('input', () => setPathIndex(Number(pathSlider.value)));
  const play = el('button', {}, 'play');
  play.addEventListener('click', () => {
    if (playing) {
      cancelAnimationFrame(playing);
      playing = null;
      play.textContent = 'play';
      return;
    }
    play.textContent = 'pause';
    const start = performance.now() - pathFractionOf(Number(pathSlider.value)) * playMs;
    const tick = (now) => {
      const fraction = (((now - start) / playMs) % 1 + 1) % 1;
      setPathIndex(pathIndexAt(fraction));
      playing = requestAnimationFrame(tick);
    };
    playing = requestAnimationFrame(tick);
  });
  pathBox.append(el('h2', {}, `Path (${path.q.length} steps)`), pathSlider, play, el('br'), pathTime);
}

// --- start ------------------------------------------------------------------------------------------
document.title = data.title;
resize();
if (data.configurations.length > 0) selectConfiguration(0);
else if (path) setPathIndex(0);
else update();
{
  // Frame the arm: its frames, the tool, the base and the target, seen from the front right, above.
  const box = new THREE.Box3().expandByPoint(new THREE.Vector3());
  const points = fk.frames.concat([fk.tool], data.target ? [data.target.matrix] : []);
  for (const m of points) box.expandByPoint(new THREE.Vector3(m[3], m[7], m[11]));
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  const radius = Math.max(sphere.radius, 0.25 * arm.size);
  const distance = (1.1 * radius) / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  camera.position.copy(sphere.center).add(new THREE.Vector3(1.0, -1.5, 0.75).normalize().multiplyScalar(distance));
  controls.target.copy(sphere.center);
  controls.update();
  render();
}

// --- the test API: values in the robot's units, transforms row-major with lengths in its unit -----
window.dhikView = {
  data,
  setJointValues(values) {
    if (!Array.isArray(values) || values.length !== n) throw new Error(`setJointValues needs ${n} values`);
    q = values.map(Number);
    update();
    return toolPose();
  },
  jointValues,
  frames: () => fk.frames.map((m) => inLengthUnit(m, factor.length)),
  tool: () => inLengthUnit(fk.tool, factor.length),
  toolPose,
  counts: () => arm.counts(),
  configurations: () => data.configurations.map((c) => ({ label: c.label, q: fromSI(c.q) })),
  selectConfiguration,
  currentConfiguration: () => current,
  pathLength: () => (path ? path.q.length : 0),
  setPathIndex,
  /// The step the playback shows at `fraction` in [0, 1) of its length (by the path's times).
  pathIndexAt,
  render,
  /// Where the scene's frame objects (then the tool's) are drawn, as frames() gives them.
  drawnFrames: () => {
    arm.scene.updateMatrixWorld(true);
    return arm.frames.concat([arm.tool]).map((o) => inLengthUnit(o.matrixWorld.clone().transpose().elements, factor.length));
  },
};
window.dhikViewReady = true;
