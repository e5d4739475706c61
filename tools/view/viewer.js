// SPDX-License-Identifier: MIT
// The HTML report's viewer (formats/html_report.h): three.js draws one level of the chain at a time,
// a range input picks the level, a checkbox shows the faces' own edges (quads, not triangle diagonals)
// as LineSegments over the surface. Data: script#qlod-levels, per level a base64 buffer of float32
// positions (3 per vertex), uint32 triangle indices (3 each) and uint32 edge pairs (2 each).
// Bundled by esbuild into one IIFE (tools/view/viewer.cmake) and inlined into the page: no request.
// window.qlodViewer exposes setLevel / setWireframe / render and what is drawn, for tests.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

function decode(b64) {
  const s = atob(b64);
  const bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
  return bytes.buffer;
}

function buildLevel(meta) {
  const buf = decode(meta.data);
  const pos = new Float32Array(buf, 0, meta.vertices * 3);
  const tris = new Uint32Array(buf, meta.vertices * 12, meta.triangles * 3);
  const edges = new Uint32Array(buf, meta.vertices * 12 + meta.triangles * 12, meta.edges * 2);
  const position = new THREE.BufferAttribute(pos, 3);
  const surface = new THREE.BufferGeometry();
  surface.setAttribute('position', position);
  surface.setIndex(new THREE.BufferAttribute(tris, 1));
  surface.computeVertexNormals();
  surface.computeBoundingSphere();
  const lines = new THREE.BufferGeometry();
  lines.setAttribute('position', position);
  lines.setIndex(new THREE.BufferAttribute(edges, 1));
  const group = new THREE.Group();
  const mesh = new THREE.Mesh(surface, new THREE.MeshStandardMaterial({
    color: 0xd8c8a8, roughness: 0.8, metalness: 0.0, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  }));
  const wire = new THREE.LineSegments(lines, new THREE.LineBasicMaterial({ color: 0x1a2a6a }));
  group.add(mesh, wire);
  group.visible = false;
  return { meta, group, mesh, wire, sphere: surface.boundingSphere };
}

function start() {
  const canvas = document.getElementById('view-canvas');
  const dataEl = document.getElementById('qlod-levels');
  if (!canvas || !dataEl) return;
  const metas = JSON.parse(dataEl.textContent);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.width, canvas.height, false);
  renderer.setClearColor(0x20222c, 1);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  const levels = metas.map(buildLevel);
  for (const l of levels) scene.add(l.group);

  // Frame the finest level, seen from -Z (the shared models' front), the light over the camera.
  const s = levels.length ? levels[0].sphere : new THREE.Sphere(new THREE.Vector3(), 1);
  const r = s.radius > 0 ? s.radius : 1;
  const camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, r / 100, r * 100);
  camera.position.set(s.center.x + 0.6 * r, s.center.y + 0.5 * r, s.center.z - 2.6 * r);
  camera.add(sun);
  sun.position.set(0.5, 1, 0);
  scene.add(camera);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(s.center);
  controls.update();

  const slider = document.getElementById('level');
  const wireBox = document.getElementById('wireframe');
  const label = document.getElementById('level-name');
  const state = { level: 0, wireframe: wireBox ? wireBox.checked : true };
  const render = () => renderer.render(scene, camera);
  const apply = () => {
    levels.forEach((l, k) => {
      l.group.visible = k === state.level;
      l.wire.visible = state.wireframe;
    });
    const m = levels[state.level] ? levels[state.level].meta : null;
    if (label && m) label.textContent = `${m.name}: ${m.quads} quads`;
    render();
  };
  const api = {
    levels: levels.length,
    setLevel(k) {
      state.level = Math.max(0, Math.min(levels.length - 1, k | 0));
      if (slider) slider.value = String(state.level);
      apply();
    },
    setWireframe(on) {
      state.wireframe = !!on;
      if (wireBox) wireBox.checked = state.wireframe;
      apply();
    },
    render,
    // What is on screen: the level, its triangles and edges, whether the edges are drawn.
    drawn() {
      const l = levels[state.level];
      return { level: state.level, triangles: l ? l.meta.triangles : 0, edges: l ? l.meta.edges : 0,
               wireframe: state.wireframe };
    },
  };
  if (slider) slider.addEventListener('input', () => api.setLevel(Number(slider.value)));
  if (wireBox) wireBox.addEventListener('change', () => api.setWireframe(wireBox.checked));
  controls.addEventListener('change', render);
  apply();
  window.qlodViewer = api;
  window.qlodViewerReady = true;
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
