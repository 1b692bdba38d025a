// The 3-D view of an elude run (see src/runs/view.rs for the document it reads).
// Base frame, metres, seconds, z up. A pose is 12 numbers: rotation rows, then translation.
import * as THREE from "three";
import { OrbitControls } from "three-orbit";

const data = JSON.parse(document.getElementById('elude-data').textContent);
const T = data.times.length;

// ---------------------------------------------------------------- parameters from the URL
// #t=1.5 (or ?t=1.5) opens paused at t = 1.5 s, #t=end at the end; &speed=2 sets the speed.
const params = new URLSearchParams((location.hash || '').replace(/^#/, '') || location.search.replace(/^\?/, ''));

// ---------------------------------------------------------------- helpers
function matrix(p) {
  const m = new THREE.Matrix4();
  m.set(p[0], p[1], p[2], p[9], p[3], p[4], p[5], p[10], p[6], p[7], p[8], p[11], 0, 0, 0, 1);
  return m;
}
const IDENTITY = [1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0];
function frameMatrix(i, frame) {
  return frame === null || frame === undefined ? new THREE.Matrix4() : matrix(data.frames[i][frame]);
}
function anchored(i, a) {
  return new THREE.Vector3(a.xyz[0], a.xyz[1], a.xyz[2]).applyMatrix4(frameMatrix(i, a.frame));
}
function meshGeometry(vertices, faces) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(vertices.flat(), 3));
  g.setIndex(faces.flat());
  g.computeVertexNormals();
  return g;
}
// Clearance colour: magenta below contact, red at contact, through yellow, to green at three times
// the margin: the largest clearance the obstacle constraints promise (0.2 m without constraints)
// and the self-collision margin (0.05 m without). A link shows whichever clearance, to the obstacles
// or to the arm's other bodies, is nearer contact on its own scale.
const scale = data.margin > 0 ? 3 * data.margin : 0.2;
const selfScale = data.self_margin > 0 ? 3 * data.self_margin : 0.05;
function clearanceColor(c, sc) {
  const known = (v) => v !== null && v !== undefined;
  if (!known(c) && !known(sc)) return new THREE.Color(0x6c8ebf);
  if ((known(c) && c < 0) || (known(sc) && sc < 0)) return new THREE.Color(0xb0006a);
  const s = Math.min(known(c) ? c / scale : 1, known(sc) ? sc / selfScale : 1, 1);
  return new THREE.Color().setHSL((s * 120) / 360, 0.75, 0.45);
}

// ---------------------------------------------------------------- renderer, scene, camera
const holder = document.getElementById('scene');
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
} catch (e) {
  throw new Error('WebGL is not available in this browser: ' + e.message);
}
renderer.setPixelRatio(window.devicePixelRatio || 1);
holder.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f5f7);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 5);
scene.add(sun);

// Bounds of everything that moves or stands, for the camera.
const box = new THREE.Box3();
for (const f of data.frames) for (const p of f) box.expandByPoint(new THREE.Vector3(p[9], p[10], p[11]));
for (const p of data.desired) box.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
for (const o of data.obstacles) {
  for (const s of o.surfaces) {
    const g = new THREE.Box3().setFromArray(s.vertices.flat());
    for (const pose of o.poses) box.union(g.clone().applyMatrix4(matrix(pose)));
  }
}
box.expandByPoint(new THREE.Vector3(0, 0, 0));
const center = box.getCenter(new THREE.Vector3());
const size = box.getSize(new THREE.Vector3());
const radius = Math.max(0.5 * size.length(), 0.1);

let camera;
if (data.planar) {
  camera = new THREE.OrthographicCamera(-1, 1, 1, -1, -100, 100);
  camera.up.set(0, 1, 0);
  camera.position.set(center.x, center.y, 10);
} else {
  camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
  camera.up.set(0, 0, 1);
  const dir = new THREE.Vector3(1.0, -1.6, 0.9).normalize();
  camera.position.copy(center).addScaledVector(dir, radius * 3.0);
}
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(center);
if (data.planar) controls.enableRotate = false;
controls.update();

function resize() {
  const w = holder.clientWidth, h = holder.clientHeight;
  renderer.setSize(w, h);
  if (data.planar) {
    const half = 0.55 * Math.max(size.x, size.y * (w / h), 0.2);
    camera.left = -half; camera.right = half;
    camera.top = half * (h / w); camera.bottom = -half * (h / w);
  } else {
    camera.aspect = w / h;
  }
  camera.updateProjectionMatrix();
  render();
}

// Ground grid in the base's xy plane (1 m / 0.1 m) and the base axes.
const gridSize = 2 * Math.ceil(2 * radius + Math.hypot(center.x, center.y));
const grid = new THREE.GridHelper(gridSize, Math.min(10 * gridSize, 200), 0xb8bcc4, 0xdde0e5);
grid.rotation.x = Math.PI / 2;
grid.position.set(0, 0, data.planar ? -0.05 : 0);
scene.add(grid);
const axes = new THREE.AxesHelper(0.15);
scene.add(axes);

// ---------------------------------------------------------------- the arm
const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 32, 1, true);
const unitSphere = new THREE.SphereGeometry(1, 32, 16);
const up = new THREE.Vector3(0, 1, 0);
const links = data.links.map((link) => {
  const material = new THREE.MeshStandardMaterial({ color: 0x6c8ebf, roughness: 0.55, metalness: 0.05 });
  const parts = link.bodies.map((b) => {
    const group = new THREE.Group();
    group.matrixAutoUpdate = false;
    if (b.kind === 'capsule') {
      const body = new THREE.Mesh(unitCylinder, material);
      const endA = new THREE.Mesh(unitSphere, material);
      const endB = new THREE.Mesh(unitSphere, material);
      endA.scale.setScalar(b.radius); endB.scale.setScalar(b.radius);
      scene.add(body, endA, endB);
      return (i) => {
        const a = anchored(i, b.a), c = anchored(i, b.b);
        endA.position.copy(a); endB.position.copy(c);
        const d = c.clone().sub(a);
        const len = d.length();
        body.visible = len > 1e-9;
        if (body.visible) {
          body.position.copy(a).addScaledVector(d, 0.5);
          body.quaternion.setFromUnitVectors(up, d.divideScalar(len));
          body.scale.set(b.radius, len, b.radius);
        }
      };
    }
    if (b.kind === 'sphere') {
      const ball = new THREE.Mesh(unitSphere, material);
      ball.scale.setScalar(b.radius);
      scene.add(ball);
      return (i) => ball.position.copy(anchored(i, b.center));
    }
    let geometry;
    if (b.kind === 'cylinder') {
      geometry = new THREE.CylinderGeometry(b.radius, b.radius, 2 * b.half_length, 32);
      geometry.rotateX(Math.PI / 2); // three's cylinders run along y; ours along z
    } else if (b.kind === 'box') {
      geometry = new THREE.BoxGeometry(2 * b.half_extents[0], 2 * b.half_extents[1], 2 * b.half_extents[2]);
    } else {
      geometry = meshGeometry(b.vertices, b.faces);
    }
    const mesh = new THREE.Mesh(geometry, material);
    group.add(mesh);
    scene.add(group);
    const local = matrix(b.pose || IDENTITY);
    return (i) => { group.matrix.multiplyMatrices(frameMatrix(i, b.frame), local); };
  });
  return { link, material, parts };
});

// ---------------------------------------------------------------- obstacles
const obstacles = data.obstacles.map((o) => {
  const groups = o.surfaces.map((s) => {
    const solid = s.role !== 'constraint';
    const material = solid
      ? new THREE.MeshStandardMaterial({ color: 0x8a8f98, roughness: 0.8, side: THREE.DoubleSide })
      : new THREE.MeshStandardMaterial({ color: 0xff9a2e, transparent: true, opacity: 0.22, depthWrite: false, side: THREE.DoubleSide });
    const mesh = new THREE.Mesh(meshGeometry(s.vertices, s.faces), material);
    if (!solid) mesh.renderOrder = 2;
    const group = new THREE.Group();
    group.matrixAutoUpdate = false;
    group.add(mesh);
    scene.add(group);
    return { group, poses: solid ? o.poses : (o.constraint_poses || o.poses) };
  });
  return (i) => {
    for (const g of groups) g.group.matrix.copy(matrix(g.poses[Math.min(i, g.poses.length - 1)]));
  };
});

// ---------------------------------------------------------------- paths
function line(points, color) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(points.flat(), 3));
  const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color }));
  scene.add(l);
  return l;
}
line(data.desired, 0x111111);
const traced = line(data.traced, 0xd62728);
const tip = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 8), new THREE.MeshBasicMaterial({ color: 0xd62728 }));
scene.add(tip);

// ---------------------------------------------------------------- legend
document.getElementById('title').textContent = data.title;
const legend = document.getElementById('legend');
function legendRow(css, label) {
  const row = document.createElement('div');
  const sw = document.createElement('span');
  sw.className = 'swatch';
  sw.style.cssText = css;
  row.append(sw, document.createTextNode(label));
  legend.append(row);
}
legendRow('background:#111;height:2px', 'desired path');
legendRow('background:#d62728;height:2px', 'traced tip path');
const linksMeasure = (key) => data.links.some((l) => (l[key] || []).some((c) => c !== null));
const hasClearance = linksMeasure('clearance'), hasSelf = linksMeasure('self_clearance');
if (hasClearance || hasSelf) {
  const ranges = [];
  if (hasClearance) ranges.push('obstacles 0 … ' + scale.toFixed(3) + ' m');
  if (hasSelf) ranges.push('self 0 … ' + selfScale.toFixed(3) + ' m');
  legendRow('background:linear-gradient(90deg,#b0006a 0 12%,hsl(0,75%,45%) 12%,hsl(60,75%,45%),hsl(120,75%,45%))',
    'links by clearance (< 0; ' + ranges.join(', ') + ')');
}
const labels = new Set();
for (const o of data.obstacles) for (const s of o.surfaces) labels.add((s.role === 'constraint' ? 'c|' : 's|') + s.label);
for (const l of labels) {
  legendRow(l.startsWith('c|') ? 'background:#ff9a2e55;border-color:#ff9a2e' : 'background:#8a8f98', l.slice(2));
}

// ---------------------------------------------------------------- clearance plot
// The exact clearance to the obstacles (blue) and between the arm's own bodies (purple) over time.
const plot = document.getElementById('plot');
const ctx = plot.getContext('2d');
const curves = [
  { values: data.clearance, color: '#1f77b4', name: 'obstacles' },
  { values: data.self_clearance || [], color: '#9467bd', name: 'self' },
].filter((c) => c.values.some((v) => v !== null));
const measured = curves.flatMap((c) => c.values.filter((v) => v !== null));
if (measured.length === 0) plot.style.display = 'none';
const lo = Math.min(0, ...measured), hi = Math.max(scale, ...measured);
const P = { l: 46, r: 8, t: 18, b: 22 };
function px(t) { return P.l + (t / (data.duration || 1)) * (plot.width - P.l - P.r); }
function py(c) { return plot.height - P.b - ((c - lo) / (hi - lo || 1)) * (plot.height - P.t - P.b); }
function drawPlot(i) {
  if (measured.length === 0) return;
  ctx.clearRect(0, 0, plot.width, plot.height);
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillStyle = '#222';
  ctx.fillText('exact clearance [m]', P.l, 12);
  let lx = P.l + ctx.measureText('exact clearance [m]').width + 12;
  for (const c of curves) {
    ctx.fillStyle = c.color;
    ctx.fillText('— ' + c.name, lx, 12);
    lx += 70;
  }
  ctx.fillStyle = '#222';
  ctx.strokeStyle = '#999';
  ctx.strokeRect(P.l, P.t, plot.width - P.l - P.r, plot.height - P.t - P.b);
  for (const v of new Set([lo, 0, hi])) {
    ctx.fillText(v.toFixed(3), 2, py(v) + 4);
  }
  ctx.fillText('0', P.l - 2, plot.height - 6);
  ctx.fillText((data.duration || 0).toFixed(2) + ' s', plot.width - P.r - 40, plot.height - 6);
  ctx.setLineDash([4, 3]);
  ctx.strokeStyle = '#b0006a';
  ctx.beginPath(); ctx.moveTo(P.l, py(0)); ctx.lineTo(plot.width - P.r, py(0)); ctx.stroke();
  if (data.margin > 0) {
    ctx.strokeStyle = '#ff9a2e';
    ctx.beginPath(); ctx.moveTo(P.l, py(data.margin)); ctx.lineTo(plot.width - P.r, py(data.margin)); ctx.stroke();
  }
  ctx.setLineDash([]);
  ctx.lineWidth = 1.5;
  for (const c of curves) {
    ctx.strokeStyle = c.color;
    ctx.beginPath();
    let pen = false;
    c.values.forEach((v, k) => {
      if (v === null) { pen = false; return; }
      const x = px(data.times[k]), y = py(v);
      if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      pen = true;
    });
    ctx.stroke();
  }
  ctx.lineWidth = 1;
  ctx.strokeStyle = '#d62728';
  const x = px(data.times[i]);
  ctx.beginPath(); ctx.moveTo(x, P.t); ctx.lineTo(x, plot.height - P.b); ctx.stroke();
  let ty = P.t + 12;
  for (const c of curves) {
    if (c.values[i] !== null) {
      ctx.fillStyle = c.color;
      ctx.fillText(c.values[i].toFixed(4) + ' m', Math.min(x + 4, plot.width - 70), ty);
      ty += 13;
    }
  }
}

// ---------------------------------------------------------------- time
const slider = document.getElementById('slider');
const timeLabel = document.getElementById('time');
const playButton = document.getElementById('play');
const speedSelect = document.getElementById('speed');
slider.max = String(T - 1);
let index = 0;
let playing = true;
let clock = 0; // the run's time being shown [s]

function indexAt(t) {
  // The last drawn time at or before t.
  let a = 0, b = T - 1;
  if (t >= data.times[b]) return b;
  while (b - a > 1) { const m = (a + b) >> 1; if (data.times[m] <= t) a = m; else b = m; }
  return a;
}
function show(i) {
  index = i;
  for (const l of links) {
    l.material.color.copy(clearanceColor(l.link.clearance[i], (l.link.self_clearance || [])[i]));
    for (const p of l.parts) p(i);
  }
  for (const o of obstacles) o(i);
  traced.geometry.setDrawRange(0, i + 1);
  const p = data.traced[i];
  tip.position.set(p[0], p[1], p[2]);
  slider.value = String(i);
  const c = data.clearance[i];
  const sc = data.self_clearance ? data.self_clearance[i] : null;
  timeLabel.textContent = 't = ' + data.times[i].toFixed(3) + ' / ' + data.duration.toFixed(3) + ' s' +
    (c === null ? '' : ', clearance ' + c.toFixed(4) + ' m') +
    (sc === null || sc === undefined ? '' : ', self-clearance ' + sc.toFixed(4) + ' m');
  drawPlot(i);
  render();
}
function render() { renderer.render(scene, camera); }
function setPlaying(on) {
  playing = on;
  playButton.textContent = on ? 'pause' : 'play';
}
playButton.addEventListener('click', () => {
  if (!playing && index === T - 1) clock = 0;
  setPlaying(!playing);
});
slider.addEventListener('input', () => {
  setPlaying(false);
  const i = Number(slider.value);
  clock = data.times[i];
  show(i);
});
controls.addEventListener('change', render);
window.addEventListener('resize', resize);

const speedParam = params.get('speed');
if (speedParam !== null && Number(speedParam) > 0) {
  if (![...speedSelect.options].some((o) => o.value === speedParam)) speedSelect.add(new Option(speedParam + '×', speedParam));
  speedSelect.value = speedParam;
}
const tParam = params.get('t');
if (tParam !== null) {
  setPlaying(false);
  clock = tParam === 'end' ? data.duration : Math.max(0, Number(tParam) || 0);
} else {
  setPlaying(true);
}
resize();
show(indexAt(clock));

let last = null;
function tick(now) {
  if (playing && last !== null) {
    clock += ((now - last) / 1000) * Number(speedSelect.value);
    if (clock >= data.duration) { clock = data.duration; setPlaying(false); }
    const i = indexAt(clock);
    if (i !== index) show(i);
  }
  last = now;
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);
// For tests and scripts: where the arm's bodies and the obstacles are on the canvas at the shown time
// (CSS pixels from the canvas's top left), and which time is shown.
window.eludeProbe = function () {
  const rect = renderer.domElement.getBoundingClientRect();
  const onScreen = (v) => {
    const p = v.clone().project(camera);
    return [rect.left + ((p.x + 1) / 2) * rect.width, rect.top + ((1 - p.y) / 2) * rect.height];
  };
  const bodies = [];
  scene.updateMatrixWorld();
  for (const l of links) for (const p of l.parts) p(index);
  for (const l of links) {
    for (const b of l.link.bodies) {
      if (b.kind === 'capsule') {
        const a = anchored(index, b.a), c = anchored(index, b.b);
        for (const s of [0.25, 0.5, 0.75]) bodies.push(onScreen(a.clone().lerp(c, s)));
      } else if (b.kind === 'sphere') {
        bodies.push(onScreen(anchored(index, b.center)));
      } else {
        bodies.push(onScreen(new THREE.Vector3().setFromMatrixPosition(frameMatrix(index, b.frame).multiply(matrix(b.pose)))));
      }
    }
  }
  const obstacleCenters = data.obstacles.map((o) => {
    const p = o.poses[Math.min(index, o.poses.length - 1)];
    return onScreen(new THREE.Vector3(p[9], p[10], p[11]));
  });
  return { index, t: data.times[index], width: rect.width, height: rect.height, bodies, obstacles: obstacleCenters };
};
document.body.setAttribute('data-ready', '1');
document.body.setAttribute('data-index', String(index));
