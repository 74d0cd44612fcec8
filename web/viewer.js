// The trimo live viewer: fused skeletons coloured by each joint's quality,
// sensors with their view frusta, per-client clock and frame figures,
// calibration progress and a plot of one joint's height over time.
import * as THREE from 'three';
import { OrbitControls } from '/OrbitControls.js';

const JOINTS = ['SpineBase', 'SpineMid', 'Neck', 'Head', 'ShoulderLeft',
  'ElbowLeft', 'WristLeft', 'HandLeft', 'ShoulderRight', 'ElbowRight',
  'WristRight', 'HandRight', 'HipLeft', 'KneeLeft', 'AnkleLeft', 'FootLeft',
  'HipRight', 'KneeRight', 'AnkleRight', 'FootRight', 'SpineShoulder',
  'HandTipLeft', 'ThumbLeft', 'HandTipRight', 'ThumbRight'];
const BONES = [[0, 1], [1, 20], [20, 2], [2, 3], [20, 4], [4, 5], [5, 6],
  [6, 7], [7, 21], [6, 22], [20, 8], [8, 9], [9, 10], [10, 11], [11, 23],
  [10, 24], [0, 12], [12, 13], [13, 14], [14, 15], [0, 16], [16, 17],
  [17, 18], [18, 19]];

const view = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true,
  preserveDrawingBuffer: true });
renderer.setSize(window.innerWidth, window.innerHeight);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15181c);
const camera = new THREE.PerspectiveCamera(50,
  window.innerWidth / window.innerHeight, 0.05, 100);
camera.position.set(3.5, 3.0, 4.5);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 1, 0);
controls.update();
scene.add(new THREE.GridHelper(8, 16, 0x556070, 0x30363f));
scene.add(new THREE.AxesHelper(0.5));
scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 2.0));

// Joint colour by its sigma: green (<= 1 cm) to red (>= 6 cm).
function qualityColour(sigma) {
  const f = Math.min(1, Math.max(0, (sigma - 0.01) / 0.05));
  return new THREE.Color().setHSL(0.33 * (1 - f), 0.85, 0.5);
}

const people = new Map();  // id -> {group, spheres, lines}
function personMeshes(id) {
  if (people.has(id)) return people.get(id);
  const group = new THREE.Group();
  const spheres = JOINTS.map(() => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.025, 10, 8),
      new THREE.MeshStandardMaterial({ color: 0x88cc88 }));
    group.add(m);
    return m;
  });
  const positions = new Float32Array(BONES.length * 6);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  const lines = new THREE.LineSegments(geometry,
    new THREE.LineBasicMaterial({ color: 0xcfd8e0 }));
  group.add(lines);
  scene.add(group);
  const p = { group, spheres, lines };
  people.set(id, p);
  return p;
}

const rawLines = new THREE.LineSegments(new THREE.BufferGeometry(),
  new THREE.LineBasicMaterial({ vertexColors: true }));
scene.add(rawLines);

const sensors = new Map();  // id -> group
function sensorMeshes(s) {
  if (sensors.has(s.id)) return sensors.get(s.id);
  const group = new THREE.Group();
  group.add(new THREE.Mesh(new THREE.BoxGeometry(0.25, 0.07, 0.07),
    new THREE.MeshStandardMaterial({ color: 0x4477cc })));
  // The view frustum to 1.5 m, along +z of the sensor.
  const [h, v] = s.fov_deg || [70.6, 60];
  const d = 1.5, x = d * Math.tan(h * Math.PI / 360),
    y = d * Math.tan(v * Math.PI / 360);
  const c = [[x, y], [-x, y], [-x, -y], [x, -y]];
  const pts = [];
  for (const [a, b] of c) pts.push(0, 0, 0, a, b, d);
  for (let i = 0; i < 4; i++) {
    const [a, b] = c[i], [e, f] = c[(i + 1) % 4];
    pts.push(a, b, d, e, f, d);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
  const frustum = new THREE.LineSegments(g,
    new THREE.LineBasicMaterial({ color: 0x4f6fa8 }));
  frustum.name = 'frustum';
  group.add(frustum);
  scene.add(group);
  sensors.set(s.id, group);
  return group;
}

// The plot: a joint's height ("j:INDEX") or a joint angle ("a:NAME", the
// server's inverse kinematics, OpenSim's names).
const ANGLES = ['hip_flexion_r', 'hip_adduction_r', 'hip_rotation_r',
  'knee_angle_r', 'ankle_angle_r', 'hip_flexion_l', 'hip_adduction_l',
  'hip_rotation_l', 'knee_angle_l', 'ankle_angle_l', 'lumbar_extension',
  'lumbar_bending', 'lumbar_rotation', 'neck_flexion', 'neck_bending',
  'arm_flex_r', 'arm_add_r', 'arm_rot_r', 'elbow_flex_r', 'arm_flex_l',
  'arm_add_l', 'arm_rot_l', 'elbow_flex_l', 'pelvis_tilt', 'pelvis_list',
  'pelvis_rotation'];
const jointSelect = document.getElementById('joint');
function optionGroup(label, items, value, selected) {
  const g = document.createElement('optgroup');
  g.label = label;
  items.forEach((name, i) => {
    const o = document.createElement('option');
    o.value = value(name, i); o.textContent = name;
    if (name === selected) o.selected = true;
    g.appendChild(o);
  });
  jointSelect.appendChild(g);
}
optionGroup('joint height', JOINTS, (n, i) => 'j:' + i, 'HandRight');
optionGroup('joint angle', ANGLES, (n) => 'a:' + n, null);
const history = [];  // [t, value] of what is plotted
jointSelect.onchange = () => { history.length = 0; };
// What the plot shows of the first person now, or nothing.
function plotted(person) {
  const [kind, key] = jointSelect.value.split(':');
  if (kind === 'j') return person.joints[Number(key)] ? person.joints[Number(key)][1] : null;
  return person.angles && person.angles[key] !== undefined ? person.angles[key] : null;
}

window.trimoState = null;  // the latest message, for tests and the console
// What is drawn, for tests: a person's joint spheres, the plot's points.
window.trimoViewer = {
  jointPositions(id) {
    const p = people.get(id);
    return p ? p.spheres.map(s => [s.position.x, s.position.y, s.position.z]) : null;
  },
  plotPoints() { return history.length; },
};
function apply(state) {
  window.trimoState = state;
  const seen = new Set();
  for (const p of state.people) {
    seen.add(p.id);
    const m = personMeshes(p.id);
    m.group.visible = true;
    p.joints.forEach((j, i) => {
      const s = m.spheres[i];
      s.visible = !!j;
      if (j) {
        s.position.set(j[0], j[1], j[2]);
        s.material.color = qualityColour(j[3]);
      }
    });
    const pos = m.lines.geometry.attributes.position;
    BONES.forEach(([a, b], k) => {
      const ja = p.joints[a], jb = p.joints[b];
      const A = ja || jb || [0, 0, 0], B = jb || ja || [0, 0, 0];
      pos.setXYZ(2 * k, A[0], A[1], A[2]);
      pos.setXYZ(2 * k + 1, B[0], B[1], B[2]);
    });
    pos.needsUpdate = true;
  }
  for (const [id, m] of people) if (!seen.has(id)) m.group.visible = false;

  // Each sensor's own skeletons, thin and coloured by sensor.
  const showRaw = document.getElementById('raw').checked;
  const raw = state.raw || [];
  rawLines.visible = showRaw;
  if (showRaw) {
    const pos = [], col = [];
    for (const b of raw) {
      const c = new THREE.Color().setHSL((b.sensor * 0.17) % 1, 0.7, 0.6);
      for (const [a, e] of BONES) {
        const ja = b.joints[a], je = b.joints[e];
        if (!ja || !je) continue;
        pos.push(...ja, ...je);
        col.push(c.r, c.g, c.b, c.r, c.g, c.b);
      }
    }
    rawLines.geometry.setAttribute('position',
      new THREE.Float32BufferAttribute(pos, 3));
    rawLines.geometry.setAttribute('color',
      new THREE.Float32BufferAttribute(col, 3));
  }

  const tbody = document.querySelector('#sensors tbody');
  tbody.innerHTML = '';
  const showFrusta = document.getElementById('frusta').checked;
  for (const s of state.sensors) {
    if (s.position) {
      const g = sensorMeshes(s);
      g.position.set(...s.position);
      const [w, x, y, z] = s.rotation_wxyz;
      g.quaternion.set(x, y, z, w);
      g.getObjectByName('frustum').visible = showFrusta;
    }
    const tr = document.createElement('tr');
    const cells = [s.id, s.clock_offset_ms.toFixed(1), s.sync_bound_ms.toFixed(2),
      s.frame_rate_hz.toFixed(1), s.dropped,
      s.residual_mm !== undefined ? s.residual_mm.toFixed(1) : '-'];
    for (const c of cells) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.appendChild(td);
    }
    tbody.appendChild(tr);
  }
  // How sure each person's left/right labelling is (0.5: nothing tells).
  const sides = state.people.map(p => p.side_confidence === undefined ? ''
    : ` person ${p.id}: left/right ${Math.round(100 * p.side_confidence)} % sure` +
      (p.side_switches ? `, turned ${p.side_switches}x` : ''));
  document.getElementById('summary').textContent =
    `${state.sensors.length} sensors, ${state.people.length} people, ` +
    `t = ${state.t_s.toFixed(1)} s;` + sides.join(';');
  document.getElementById('calibration').textContent = state.calibrating
    ? 'calibrating: ' + state.sensors.map(
      s => `${s.id}: ${s.wand_positions || 0}` +
        ` (${Math.round(100 * (s.wand_coverage || 0))} % of its view)`)
      .join(', ') + ' wand positions'
    : (state.calibration_rms_mm !== undefined
      ? `calibrated, residual ${state.calibration_rms_mm.toFixed(1)} mm RMS`
      : 'not calibrated');

  const value = state.people.length ? plotted(state.people[0]) : null;
  if (value !== null) {
    history.push([state.t_s, value]);
    while (history.length && history[history.length - 1][0] - history[0][0] > 10)
      history.shift();
  }
  drawPlot();
}

function drawPlot() {
  const c = document.getElementById('plot'), g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  g.fillStyle = '#9ab';
  const [kind, key] = jointSelect.value.split(':');
  const angle = kind === 'a';
  g.fillText(angle ? `${key} (degrees), last 10 s`
    : `${JOINTS[Number(key)]} height (m), last 10 s`, 8, 14);
  if (history.length < 2) {
    if (angle) g.fillText('no angles yet (2 s after a person appears)', 8, 30);
    return;
  }
  const t1 = history[history.length - 1][0], t0 = t1 - 10;
  const ys = history.map(h => h[1]);
  const margin = angle ? 5 : 0.05;
  const lo = Math.min(...ys) - margin, hi = Math.max(...ys) + margin;
  g.fillText(`${hi.toFixed(angle ? 0 : 2)}`, c.width - 40, 14);
  g.fillText(`${lo.toFixed(angle ? 0 : 2)}`, c.width - 40, c.height - 10);
  g.strokeStyle = '#7cf';
  g.beginPath();
  history.forEach(([t, y], i) => {
    const px = 8 + (t - t0) / 10 * (c.width - 16);
    const py = c.height - 8 - (y - lo) / (hi - lo) * (c.height - 30);
    if (i) g.lineTo(px, py); else g.moveTo(px, py);
  });
  g.stroke();
}

// Reconnects by itself, with a growing pause.
const status = document.getElementById('status');
let wait = 250;
function connect() {
  // The page's own query (its token, if the viewer wants one) goes on.
  const ws = new WebSocket(`ws://${location.host}/ws${location.search}`);
  ws.onopen = () => {
    wait = 250;
    status.textContent = 'live';
    status.className = 'connected';
  };
  ws.onmessage = (e) => apply(JSON.parse(e.data));
  ws.onclose = () => {
    status.textContent = 'reconnecting';
    status.className = 'disconnected';
    setTimeout(connect, wait);
    wait = Math.min(wait * 2, 5000);
  };
}
connect();

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});
(function animate() {
  requestAnimationFrame(animate);
  renderer.render(scene, camera);
})();
