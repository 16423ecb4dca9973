// The opspace scene player (docs/viewer.md). `opspace view` and the report inline this bundle
// (three.js included) into self-contained pages, with each scene as JSON in a
// <script type="application/json" class="opspace-scene"> element; on load every such element
// becomes a view in the element before it (<div class="opspace-view">).
//
// A scene (format "opspace-scene", version 1) is written by the C++ side
// (studies/opspace/studies/view/scene.cpp): links with their shapes in the link frame, frames
// (one for a configuration, many for a run or a study) with each link's pose and the overlays
// (ellipsoids, arrows, markers, banners), keys, notices, plots and the camera.
//
// Page options come from the URL's hash, e.g. page.html#test=ellipsoid&frame=last:
//   frame=N|last   show frame N (or the last) and stop;   play   start playing at once (speed=K
//   times real time);   snapshot   make the PNG the button saves and report its size;   test=ellipsoid   the first view's
//   translucent ellipsoids of one kind (kind=translational by default, or rotational) drawn
//   opaque, unlit, in the test colour, over everything, and nothing else (the headless-browser
//   tests count their pixels);   test=flat   the links and ellipsoids so, without the grid.
// Every view reports into #opspace-status (JSON: views, errors, canvas rectangles) when it has
// drawn, and console errors and uncaught exceptions are collected there too.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { ColladaLoader } from 'three/examples/jsm/loaders/ColladaLoader.js';

const status = { ready: 0, views: [], errors: [], notices: [] };

function report() {
  let el = document.getElementById('opspace-status');
  if (!el) {
    el = document.createElement('pre');
    el.id = 'opspace-status';
    el.hidden = true;
    document.body.appendChild(el);
  }
  el.textContent = JSON.stringify(status);
  document.body.dataset.opspaceReady = String(status.ready);
}

function recordError(message) {
  status.errors.push(String(message));
  report();
}
window.addEventListener('error', (e) => recordError(e.message || e));
window.addEventListener('unhandledrejection', (e) => recordError(e.reason));
const consoleError = console.error.bind(console);
console.error = (...args) => {
  recordError(args.map(String).join(' '));
  consoleError(...args);
};

function hashOptions() {
  const out = {};
  for (const part of window.location.hash.replace(/^#/, '').split('&')) {
    if (!part) continue;
    const [k, v] = part.split('=');
    try {
      out[decodeURIComponent(k)] = v === undefined ? '1' : decodeURIComponent(v);
    } catch (e) {
      recordError('the page address: ' + part + ' is not a valid option');
    }
  }
  return out;
}

const TEST_COLOUR = 0xff00ff;  // the test modes' colour: nothing else in a scene uses it

function base64ToBytes(b64) {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
  return out;
}

// A pose [R (row-major, 9), p (3)] as a three.js Matrix4.
function poseMatrix(pose) {
  const m = new THREE.Matrix4();
  m.set(pose[0], pose[1], pose[2], pose[9],
        pose[3], pose[4], pose[5], pose[10],
        pose[6], pose[7], pose[8], pose[11],
        0, 0, 0, 1);
  return m;
}

function colour(c, fallback) {
  if (Array.isArray(c)) return new THREE.Color().setRGB(c[0], c[1], c[2], THREE.SRGBColorSpace);  // URDF rgba: sRGB
  if (typeof c === 'string') return new THREE.Color(c);
  return new THREE.Color(fallback);
}

function material(c, opacity, flat) {
  // Double-sided: a mesh's open surfaces (a plate, a shell) show from either side.
  if (flat) return new THREE.MeshBasicMaterial({ color: TEST_COLOUR, side: THREE.DoubleSide });
  return new THREE.MeshStandardMaterial({
    color: colour(c, 0xb0b4bb), metalness: 0.1, roughness: 0.6,
    transparent: opacity < 1, opacity, side: THREE.DoubleSide,
  });
}

// A capsule from a to b (both in the link frame).
function capsule(a, b, radius, mat) {
  const va = new THREE.Vector3(...a), vb = new THREE.Vector3(...b);
  const length = va.distanceTo(vb);
  const geom = length > 1e-9 ? new THREE.CapsuleGeometry(radius, length, 6, 16) : new THREE.SphereGeometry(radius, 16, 12);
  const mesh = new THREE.Mesh(geom, mat);
  mesh.position.copy(va.clone().add(vb).multiplyScalar(0.5));
  if (length > 1e-9) mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), vb.clone().sub(va).normalize());
  return mesh;
}

function shapeObject(shape, flat) {
  const mat = material(shape.colour, shape.opacity === undefined ? 1 : shape.opacity, flat);
  let obj;
  switch (shape.type) {
    case 'box':
      obj = new THREE.Mesh(new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]), mat);
      break;
    case 'cylinder': {  // URDF cylinders lie along z, three.js ones along y
      const c = new THREE.Mesh(new THREE.CylinderGeometry(shape.size[0], shape.size[0], shape.size[1], 24), mat);
      c.rotation.x = Math.PI / 2;
      obj = new THREE.Group();
      obj.add(c);
      break;
    }
    case 'sphere':
      obj = new THREE.Mesh(new THREE.SphereGeometry(shape.size[0], 24, 16), mat);
      break;
    case 'capsule':
      return capsule(shape.from, shape.to, shape.radius, mat);
    case 'mesh': {
      const bytes = base64ToBytes(shape.data);
      if (shape.format === 'stl') {
        const geom = new STLLoader().parse(bytes.buffer);
        geom.computeVertexNormals();
        obj = new THREE.Mesh(geom, mat);
      } else if (shape.format === 'dae') {
        // Textures are not embedded: the images a COLLADA file names are dropped, so that the
        // page loads nothing (the material colours stay).
        const text = new TextDecoder().decode(bytes).replace(/<library_images>[\s\S]*?<\/library_images>/g, '');
        const dae = new ColladaLoader().parse(text, '');
        const model = dae.scene;
        // The loader turns a Z_UP asset to three's y-up; this world is z-up (as URDF): undo
        // that, and turn a Y_UP asset up. Its unit scale (asset.unit) stays on the model.
        const up = (/<up_axis>\s*([XYZ])_UP\s*<\/up_axis>/.exec(text) || [null, 'Y'])[1];
        model.rotation.set(up === 'Y' ? Math.PI / 2 : 0, up === 'X' ? -Math.PI / 2 : 0, 0);  // y -> z, x -> z
        if (flat) model.traverse((o) => { if (o.isMesh) o.material = mat; });
        obj = new THREE.Group();  // the URDF's scale, on top of the file's unit
        obj.add(model);
      } else {
        throw new Error('mesh format ' + shape.format + ' is not supported');
      }
      obj.scale.set(...shape.scale);
      break;
    }
    default:
      throw new Error('unknown shape type ' + shape.type);
  }
  if (shape.pose) {
    const holder = new THREE.Group();
    holder.matrixAutoUpdate = false;
    holder.matrix.copy(poseMatrix(shape.pose));
    holder.add(obj);
    return holder;
  }
  return obj;
}

function triad(size) {
  const g = new THREE.Group();
  const axes = [[1, 0, 0, 0xd03030], [0, 1, 0, 0x30a030], [0, 0, 1, 0x3050d0]];
  for (const [x, y, z, c] of axes)
    g.add(new THREE.ArrowHelper(new THREE.Vector3(x, y, z), new THREE.Vector3(), size, c, size * 0.25, size * 0.12));
  return g;
}

// An ellipsoid: centre, axes (3 unit directions, columns), semi (3 semi-axis lengths in m).
function ellipsoidObject(e, test) {
  const g = new THREE.Group();
  const basis = new THREE.Matrix4();
  const a = e.axes;  // a[k] is the k-th unit direction
  basis.set(a[0][0] * e.semi[0], a[1][0] * e.semi[1], a[2][0] * e.semi[2], e.centre[0],
            a[0][1] * e.semi[0], a[1][1] * e.semi[1], a[2][1] * e.semi[2], e.centre[1],
            a[0][2] * e.semi[0], a[1][2] * e.semi[1], a[2][2] * e.semi[2], e.centre[2],
            0, 0, 0, 1);
  const mat = test
    ? new THREE.MeshBasicMaterial({ color: TEST_COLOUR, depthTest: false })
    : new THREE.MeshStandardMaterial({ color: colour(e.colour, 0x2a7fd4), transparent: true, opacity: e.opacity || 0.35,
                                       depthWrite: false, roughness: 0.5, side: THREE.DoubleSide });
  const mesh = new THREE.Mesh(new THREE.SphereGeometry(1, 64, 48), mat);
  mesh.matrixAutoUpdate = false;
  mesh.matrix.copy(basis);
  if (test) mesh.renderOrder = 1000;
  g.add(mesh);
  if (!test) {  // the principal axes, the infinite ones dashed in red
    for (let k = 0; k < 3; ++k) {
      const d = new THREE.Vector3(...a[k]).multiplyScalar(e.semi[k]);
      const c = new THREE.Vector3(...e.centre);
      const geom = new THREE.BufferGeometry().setFromPoints([c.clone().sub(d), c.clone().add(d)]);
      const inf = (e.infinite && e.infinite[k]) || (e.capped && e.capped[k]);
      const line = new THREE.Line(geom, inf ? new THREE.LineDashedMaterial({ color: 0xd02020, dashSize: 0.02, gapSize: 0.015 })
                                            : new THREE.LineBasicMaterial({ color: colour(e.colour, 0x2a7fd4) }));
      if (inf) line.computeLineDistances();
      g.add(line);
    }
  }
  return g;
}

function arrowObject(a) {
  const v = new THREE.Vector3(...a.vector);
  const len = v.length();
  if (!(len > 1e-12)) return new THREE.Group();
  const head = Math.min(0.3 * len, a.head || 0.04);
  return new THREE.ArrowHelper(v.normalize(), new THREE.Vector3(...a.from), len, colour(a.colour, 0xe08020), head, head * 0.5);
}

function markerObject(m) {
  const mat = new THREE.MeshBasicMaterial({ color: colour(m.colour, 0x222222) });
  if (m.type === 'ring') {  // a marking around a point, facing the camera (a sprite-like torus)
    const ring = new THREE.Mesh(new THREE.TorusGeometry(m.radius, m.radius * 0.08, 8, 48), mat);
    ring.position.set(...m.at);
    ring.userData.faceCamera = true;
    return ring;
  }
  const s = new THREE.Mesh(new THREE.SphereGeometry(m.radius || 0.01, 16, 12), mat);
  s.position.set(...m.at);
  return s;
}

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) if (c) e.appendChild(c);
  return e;
}

const SVG = 'http://www.w3.org/2000/svg';

// One time plot: series against t, with a cursor at the shown frame's time.
function timePlot(plot) {
  // The legend below the axes, three names a row (long names shortened to their last part).
  const names = plot.series.map((s) => {
    const tail = s.name.split('/').pop();
    const n = plot.series.filter((o) => o.name.split('/').pop() === tail).length === 1 ? tail : s.name;
    return n.length > 16 ? n.slice(0, 15) + '…' : n;
  });
  const legendRows = Math.ceil(names.length / 3);
  const W = 320, L = 46, R = 8, T = 18, B = 18 + 12 * legendRows, H = 118 + B;
  const svg = document.createElementNS(SVG, 'svg');
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  svg.setAttribute('class', 'opspace-plot');
  const t = plot.t;
  let lo = Infinity, hi = -Infinity;
  for (const s of plot.series) for (const v of s.values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!(hi > lo)) { hi = lo + 1; lo -= 1; }
  const t0 = t[0], t1 = t[t.length - 1] > t0 ? t[t.length - 1] : t0 + 1;
  const X = (x) => L + (W - L - R) * (x - t0) / (t1 - t0);
  const Y = (y) => T + (H - T - B) * (1 - (y - lo) / (hi - lo));
  const add = (tag, attrs, text) => {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    svg.appendChild(e);
    return e;
  };
  add('rect', { x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none', stroke: '#999' });
  add('text', { x: L, y: 12, 'font-size': 11 }, plot.title + (plot.unit ? ' (' + plot.unit + ')' : ''));
  const num = (v) => (v !== 0 && (Math.abs(v) < 1e-2 || Math.abs(v) >= 1e4) ? v.toExponential(1) : v.toPrecision(3));
  add('text', { x: L - 4, y: T + 8, 'font-size': 9, 'text-anchor': 'end' }, num(hi));
  add('text', { x: L - 4, y: H - B, 'font-size': 9, 'text-anchor': 'end' }, num(lo));
  add('text', { x: W - R, y: H - B + 11, 'font-size': 9, 'text-anchor': 'end' }, t1.toPrecision(3) + ' s');
  add('text', { x: L, y: H - B + 11, 'font-size': 9 }, t0.toPrecision(3));
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#17becf'];
  plot.series.forEach((s, k) => {
    const pts = [];
    s.values.forEach((v, i) => { if (Number.isFinite(v)) pts.push(`${X(t[i]).toFixed(1)},${Y(v).toFixed(1)}`); });
    add('polyline', { points: pts.join(' '), fill: 'none', stroke: palette[k % palette.length], 'stroke-width': 1.2 });
    add('text', { x: 6 + 104 * (k % 3), y: H - B + 24 + 12 * Math.floor(k / 3), 'font-size': 9, fill: palette[k % palette.length] }, '— ' + names[k]);
  });
  const cursor = add('line', { x1: L, x2: L, y1: T, y2: H - B, stroke: '#444', 'stroke-dasharray': '3 2' });
  return { svg, setTime: (time) => { const x = X(time); cursor.setAttribute('x1', x); cursor.setAttribute('x2', x); } };
}

class View {
  constructor(container, scene, index, options) {
    this.scene = scene;
    this.index = index;
    this.options = options;
    const testing = index === 0 ? options.test : undefined;
    this.testEllipsoid = testing === 'ellipsoid';
    this.testFlat = testing === 'flat';
    container.classList.add('opspace-view');
    container.innerHTML = '';
    const bar = el('div', { class: 'opspace-bar' });
    const stage = el('div', { class: 'opspace-stage' });
    const side = el('div', { class: 'opspace-side' });
    const body = el('div', { class: 'opspace-body' }, stage, side);
    container.appendChild(el('div', { class: 'opspace-title', text: scene.title || 'opspace scene' }));
    if (scene.subtitle) container.appendChild(el('div', { class: 'opspace-subtitle', text: scene.subtitle }));
    container.appendChild(bar);
    container.appendChild(body);
    const banner = el('div', { class: 'opspace-banner' });
    banner.hidden = true;
    stage.appendChild(banner);
    this.banner = banner;
    const notices = el('div', { class: 'opspace-notices' });
    for (const n of scene.notices || []) {
      notices.appendChild(el('div', { class: 'opspace-notice', text: n }));
      status.notices.push(n);
    }
    stage.appendChild(notices);
    this.legend = el('div', { class: 'opspace-legend' });
    for (const k of scene.keys || []) this.legend.appendChild(el('div', { text: k.text }));
    container.appendChild(this.legend);  // below the view, not over it

    const width = scene.width || 720, height = scene.height || 480;
    this.legend.style.maxWidth = width + 'px';
    this.renderer = new THREE.WebGLRenderer({ antialias: !testing, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(width, height);
    this.renderer.setClearColor(testing ? 0xffffff : 0xf4f5f7);
    stage.insertBefore(this.renderer.domElement, stage.firstChild);
    this.canvas = this.renderer.domElement;

    const cam = scene.camera;
    this.camera = new THREE.PerspectiveCamera(cam.fov, width / height, cam.near, cam.far);
    this.camera.up.set(...cam.up);
    this.camera.position.set(...cam.position);
    this.camera.lookAt(new THREE.Vector3(...cam.target));
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.set(...cam.target);
    this.controls.update();
    this.controls.saveState();
    this.controls.addEventListener('change', () => this.render());

    this.world = new THREE.Scene();
    this.world.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 4);
    this.world.add(sun);
    if (!testing) {
      const grid = new THREE.GridHelper(scene.grid_size || 2, 20, 0xc8c8c8, 0xe2e2e2);
      grid.rotation.x = Math.PI / 2;  // the base's x-y plane (z up)
      this.world.add(grid);
    }

    this.links = [];
    this.frameTriads = [];
    for (const link of scene.links) {
      const g = new THREE.Group();
      g.matrixAutoUpdate = false;
      g.name = link.name;
      if (!this.testEllipsoid)
        for (const s of link.shapes) g.add(shapeObject(s, this.testFlat));
      const tri = triad(scene.frame_size || 0.06);
      tri.visible = false;
      g.add(tri);
      this.frameTriads.push(tri);
      this.world.add(g);
      this.links.push(g);
    }
    this.overlay = new THREE.Group();
    this.world.add(this.overlay);
    if (!testing) for (const o of scene.static || []) this.world.add(this.overlayObject(o));

    // The controls.
    const button = (text, title, fn) => {
      const b = el('button', { type: 'button', title, text });
      b.addEventListener('click', fn);
      bar.appendChild(b);
      return b;
    };
    button('Reset view', 'Back to the scene\'s camera', () => { this.controls.reset(); this.render(); });
    button('PNG', 'Save what the view shows as a PNG', () => this.snapshot());
    const framesBox = el('input', { type: 'checkbox' });
    framesBox.addEventListener('change', () => { for (const t of this.frameTriads) t.visible = framesBox.checked; this.render(); });
    framesBox.checked = !!scene.show_frames;
    for (const t of this.frameTriads) t.visible = framesBox.checked;
    bar.appendChild(el('label', { class: 'opspace-check' }, framesBox, document.createTextNode(' link frames')));

    const n = scene.frames.length;
    this.frameIndex = 0;
    if (n > 1) {
      this.playing = false;
      this.speed = 1;
      this.playButton = button('Play', 'Play or pause', () => this.setPlaying(!this.playing));
      this.slider = el('input', { type: 'range', min: 0, max: n - 1, step: 1, value: 0, class: 'opspace-scrub' });
      this.slider.addEventListener('input', () => { this.setPlaying(false); this.show(Number(this.slider.value)); });
      bar.appendChild(this.slider);
      const speed = el('select', { title: 'Playback speed' });
      for (const s of [0.1, 0.25, 0.5, 1, 2, 4]) {
        const o = el('option', { value: s, text: s + '×' });
        if (s === 1) o.selected = true;
        speed.appendChild(o);
      }
      speed.addEventListener('change', () => { this.speed = Number(speed.value); });
      if (scene.timed !== false) bar.appendChild(speed);
      this.timeLabel = el('span', { class: 'opspace-time' });
      bar.appendChild(this.timeLabel);
    }
    this.plots = [];
    for (const p of scene.plots || []) {
      const tp = timePlot(p);
      side.appendChild(tp.svg);
      this.plots.push(tp);
    }
    if (!this.plots.length) side.hidden = true;

    let start = 0;
    if (options.frame === 'last') start = n - 1;
    else if (options.frame !== undefined && Number.isFinite(Number(options.frame))) start = Math.max(0, Math.min(n - 1, Math.round(Number(options.frame))));
    this.show(start);
    this.record = {
      title: scene.title, frames: n, frame: this.frameIndex, links: scene.links.length,
      canvas: this.canvasRect(), width, height,
    };
    if (options.snapshot !== undefined && index === 0) {  // what the PNG button saves: its size and a pixel count
      const url = this.snapshotUrl();
      this.record.png = { bytes: Math.round((url.length - 22) * 3 / 4), prefix: url.slice(0, 22) };
    }
    status.views.push(this.record);
    if (n > 1 && options.play !== undefined && index === 0) {
      const k = Number(options.speed);
      if (Number.isFinite(k) && k > 0) this.speed = k;
      this.onEnd = () => { this.record.played = true; this.record.frame = this.frameIndex; report(); };
      this.setPlaying(true);
    }
  }

  canvasRect() {
    // The drawing area in page pixels (inside the canvas's border).
    const r = this.canvas.getBoundingClientRect();
    return { left: r.left + window.scrollX + this.canvas.clientLeft, top: r.top + window.scrollY + this.canvas.clientTop,
             width: this.canvas.clientWidth, height: this.canvas.clientHeight };
  }

  overlayObject(o) {
    switch (o.type) {
      case 'ellipsoid': return ellipsoidObject(o, this.testEllipsoid || this.testFlat);
      case 'arrow': return arrowObject(o);
      case 'box': return shapeObject(o, false);  // a static plate (a contact surface)
      case 'triad': {
        const t = triad(o.size || 0.08);
        t.matrixAutoUpdate = false;
        t.matrix.copy(poseMatrix(o.pose));
        return t;
      }
      default: return markerObject(o);
    }
  }

  show(i) {
    const f = this.scene.frames[i];
    this.frameIndex = i;
    f.poses.forEach((pose, k) => { this.links[k].matrix.copy(poseMatrix(pose)); });
    this.overlay.clear();
    const testing = this.testEllipsoid || this.testFlat;
    const kind = this.options.kind || 'translational';
    for (const o of f.overlays || []) {
      if (testing && o.type !== 'ellipsoid') continue;
      if (this.testEllipsoid && o.kind !== kind) continue;
      this.overlay.add(this.overlayObject(o));
    }
    if (f.banner) { this.banner.textContent = f.banner; this.banner.hidden = false; } else this.banner.hidden = true;
    if (this.slider) this.slider.value = i;
    const timed = typeof f.t === 'number' && Number.isFinite(f.t);
    if (this.timeLabel) this.timeLabel.textContent = f.label || (timed ? 't = ' + f.t.toFixed(3) + ' s' : 'frame ' + i);
    for (const p of this.plots) if (timed) p.setTime(f.t);
    this.render();
  }

  setPlaying(on) {
    this.playing = on;
    this.generation = (this.generation || 0) + 1;  // a loop of an earlier Play stops at its next step
    if (!this.playButton) return;
    this.playButton.textContent = on ? 'Pause' : 'Play';
    if (!on) return;
    const frames = this.scene.frames;
    if (this.frameIndex >= frames.length - 1) this.show(0);
    const timed = this.scene.timed !== false && frames[0].t !== undefined;
    const generation = this.generation;
    // Played time advances by the speed of each wall-clock step, so a speed change does not jump.
    let played = timed ? frames[this.frameIndex].t : this.frameIndex / 4;
    let wall = performance.now();
    const step = () => {
      if (!this.playing || generation !== this.generation) return;
      const now = performance.now();
      played += (now - wall) / 1000 * this.speed;
      wall = now;
      let i = this.frameIndex;
      if (timed) {
        while (i + 1 < frames.length && frames[i + 1].t <= played) ++i;
      } else {
        i = Math.min(frames.length - 1, Math.floor(played * 4));  // untimed (a study): 4 frames a second
      }
      if (i !== this.frameIndex) this.show(i);
      if (i >= frames.length - 1) {
        this.setPlaying(false);
        if (this.onEnd) this.onEnd();
        return;
      }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  render() {
    this.overlay.traverse((o) => { if (o.userData.faceCamera) o.quaternion.copy(this.camera.quaternion); });
    this.renderer.render(this.world, this.camera);
  }

  snapshotUrl() {
    this.render();
    return this.canvas.toDataURL('image/png');
  }

  snapshot() {
    const a = document.createElement('a');
    a.download = (this.scene.name || 'opspace-view') + '.png';
    a.href = this.snapshotUrl();
    a.click();
  }
}

const STYLE = `
.opspace-view{font:13px system-ui,sans-serif;color:#222;margin:0 0 18px 0}
.opspace-title{font-weight:600;font-size:15px;margin:4px 0}
.opspace-subtitle{color:#555;margin:0 0 4px 0}
.opspace-bar{display:flex;gap:6px;align-items:center;margin:4px 0;flex-wrap:wrap}
.opspace-bar button,.opspace-bar select{font:inherit;padding:2px 8px}
.opspace-scrub{width:260px}
.opspace-body{display:flex;gap:10px;align-items:flex-start;flex-wrap:wrap}
.opspace-stage{position:relative;line-height:0}
.opspace-stage canvas{display:block;border:1px solid #ccd}
.opspace-legend{max-width:720px;line-height:1.35;color:#333;padding:4px 2px;font-size:12px}
.opspace-notices{position:absolute;left:8px;right:8px;top:8px;line-height:1.35}
.opspace-notice{background:#fff3cd;border:1px solid #e0b84a;padding:3px 6px;margin-bottom:3px;font-size:12px}
.opspace-banner{position:absolute;right:8px;top:8px;max-width:60%;line-height:1.35;background:#fde2e2;border:1px solid #d04040;padding:3px 6px;font-size:12px}
.opspace-side{display:flex;flex-direction:column;gap:4px}
.opspace-plot{width:320px;background:#fff;border:1px solid #e0e0e0}
.opspace-testing .opspace-notices,.opspace-testing .opspace-legend,.opspace-testing .opspace-banner{display:none}
`;

export function mountAll() {
  const opts = hashOptions();
  if (opts.test) document.body.classList.add('opspace-testing');
  if (!document.getElementById('opspace-style')) {
    const st = document.createElement('style');
    st.id = 'opspace-style';
    st.textContent = STYLE;
    document.head.appendChild(st);
  }
  const scripts = document.querySelectorAll('script.opspace-scene');
  scripts.forEach((script, index) => {
    try {
      const scene = JSON.parse(script.textContent);
      if (scene.format !== 'opspace-scene' || scene.version !== 1)
        throw new Error('not an opspace scene of version 1');
      let container = script.previousElementSibling;
      if (!container || !container.classList.contains('opspace-view')) {
        container = el('div', { class: 'opspace-view' });
        script.parentNode.insertBefore(container, script);
      }
      new View(container, scene, index, opts);
    } catch (e) {
      recordError('view ' + index + ': ' + (e && e.message ? e.message : e));
    }
  });
  status.ready = 1;
  report();
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', mountAll);
else mountAll();
