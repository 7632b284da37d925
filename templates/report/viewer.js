// The 3D robot viewer of snakec's report.html (source; bundled into viewer.bundle.js by `npm run build-viewer`).
// Contract with the page: a <div id="viewer"> and a <script id="robot-glb" type="application/octet-stream"
// data-encoding="base64" or "base64+gzip"> holding the whole glb; this bundle is inlined at the end of <body>.
// The page is opened from file:// and makes no network requests, so everything here works offline.
// State for tests: window.snakecViewer = { ready, clips, playing, time, error }.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const BACKGROUND = 0xf4f5f7;
const GRID_CELL = 0.01; // metres: 1 cm cells, the scale of the robots' segments
const FALLBACK_HEIGHT = 480; // used when the page's CSS gives #viewer no height

const state = { ready: false, clips: [], playing: false, time: 0, error: null };
window.snakecViewer = state;

// Records a failure for tests and readers: in the state, on the console and in the viewer box.
function fail(message, container) {
  state.error = message;
  state.ready = false;
  console.error(`snakec viewer: ${message}`);
  if (container) {
    const note = document.createElement('p');
    note.className = 'viewer-error';
    note.textContent = `3D view unavailable: ${message}`;
    container.appendChild(note);
  }
}

// Decodes the inline glb into an ArrayBuffer: base64 (atob gives one char per byte),
// optionally gzipped ("base64+gzip"), which the browser's own DecompressionStream
// inflates; the report gzips the glb to keep the page small.
async function glbFromPage() {
  const node = document.getElementById('robot-glb');
  if (!node) throw new Error('no script element with id "robot-glb" in the page');
  const encoding = node.getAttribute('data-encoding') || 'base64';
  if (encoding !== 'base64' && encoding !== 'base64+gzip') throw new Error(`unsupported data-encoding "${encoding}"`);
  const text = atob(node.textContent.replace(/\s+/g, ''));
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  if (encoding === 'base64') return bytes.buffer;
  const inflated = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  return new Response(inflated).arrayBuffer();
}

// GLTFLoader.parse as a promise; the empty path is fine because our glb has no external URIs.
function parseGlb(buffer) {
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(buffer, '', resolve, (e) => reject(e instanceof Error ? e : new Error(String(e))));
  });
}

// Builds the toolbar (clip select, play/pause, caption) as an overlay inside the container.
function makeToolbar(container, clipNames) {
  const bar = document.createElement('div');
  bar.className = 'viewer-toolbar';
  bar.style.cssText = 'position:absolute;left:8px;top:8px;display:flex;gap:8px;align-items:center;'
    + 'padding:4px 8px;background:rgba(255,255,255,0.85);border-radius:4px;font:13px sans-serif;z-index:1';
  const select = document.createElement('select');
  select.id = 'clip';
  clipNames.forEach((name, i) => {
    const option = document.createElement('option');
    option.value = String(i);
    option.textContent = name;
    select.appendChild(option);
  });
  const play = document.createElement('button');
  play.id = 'play';
  play.type = 'button';
  const caption = document.createElement('span');
  caption.className = 'viewer-caption';
  caption.id = 'viewer-caption';
  if (clipNames.length === 0) {
    select.hidden = true;
    play.hidden = true;
    caption.textContent = 'no animation';
  }
  bar.append(select, play, caption);
  container.appendChild(bar);
  return { select, play, caption };
}

// Places the camera obliquely above the robot (Y-up, metres) so that the whole bounding box is in view.
function frameCamera(camera, controls, box) {
  const size = box.getSize(new THREE.Vector3());
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(size.length() / 2, 0.01);
  const fov = THREE.MathUtils.degToRad(camera.fov);
  const distance = (radius / Math.sin(fov / 2)) * 1.1;
  // From the front-right and above: the robot lies along +X, so look mostly across it.
  const direction = new THREE.Vector3(0.45, 0.6, 1.0).normalize();
  camera.position.copy(center).addScaledVector(direction, distance);
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  return { center, radius };
}

// A ground grid of 1 cm cells under the robot, about twice its footprint.
function makeGrid(box) {
  const size = box.getSize(new THREE.Vector3());
  const extent = Math.max(size.x, size.z, 0.05) * 2;
  const divisions = Math.min(Math.ceil(extent / GRID_CELL), 400); // cap the line count for huge scenes
  const grid = new THREE.GridHelper(divisions * GRID_CELL, divisions, 0x9aa0a8, 0xd5d8dd);
  const center = box.getCenter(new THREE.Vector3());
  // Just below the lowest point (or the ground plane y = 0) so the grid does not z-fight the robot's underside.
  grid.position.set(center.x, Math.min(box.min.y, 0) - 1e-4, center.z);
  return grid;
}

async function start() {
  const container = document.getElementById('viewer');
  if (!container) {
    fail('no element with id "viewer" in the page', null);
    return;
  }
  try {
    const gltf = await parseGlb(await glbFromPage());

    if (getComputedStyle(container).position === 'static') container.style.position = 'relative';
    const width = () => container.clientWidth || 640;
    const height = () => container.clientHeight || FALLBACK_HEIGHT;

    // preserveDrawingBuffer lets tests read the canvas pixels after a frame has been presented.
    const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(width(), height());
    renderer.setClearColor(BACKGROUND, 1);
    renderer.domElement.style.display = 'block';
    container.appendChild(renderer.domElement);

    // No environment map: PMREM generation costs seconds to tens of seconds in software WebGL (SwiftShader).
    const scene = new THREE.Scene();

    const model = gltf.scene;
    scene.add(model);
    model.updateMatrixWorld(true);
    model.traverse((o) => { if (o.isSkinnedMesh) o.skeleton.update(); });
    // Precise: skinned meshes keep their vertices in part frames, so only the posed vertices tell where they are.
    const box = new THREE.Box3().setFromObject(model, true);
    if (box.isEmpty()) box.set(new THREE.Vector3(-0.05, 0, -0.05), new THREE.Vector3(0.05, 0.05, 0.05));

    const camera = new THREE.PerspectiveCamera(40, width() / height(), 0.001, 100);
    const controls = new OrbitControls(camera, renderer.domElement);
    controls.enableDamping = true;
    const { radius } = frameCamera(camera, controls, box);

    scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 1.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.copy(controls.target).add(new THREE.Vector3(1, 2, 1.5).multiplyScalar(radius * 4));
    sun.target.position.copy(controls.target);
    scene.add(sun, sun.target);
    scene.add(makeGrid(box));

    const clips = gltf.animations;
    const clipNames = clips.map((clip, i) => clip.name || `clip ${i}`);
    const ui = makeToolbar(container, clipNames);
    const mixer = new THREE.AnimationMixer(model);
    let action = null;

    const setPlaying = (on) => {
      state.playing = on && action !== null;
      ui.play.textContent = state.playing ? 'Pause' : 'Play';
    };
    // Switching clips restarts the new clip from 0 and keeps the play/pause state.
    const selectClip = (index) => {
      if (action) action.stop();
      action = mixer.clipAction(clips[index]);
      action.setLoop(THREE.LoopRepeat, Infinity);
      action.reset().play();
      mixer.update(0);
    };
    if (clips.length > 0) {
      selectClip(0);
      ui.select.addEventListener('change', () => selectClip(Number(ui.select.value)));
      ui.play.addEventListener('click', () => setPlaying(!state.playing));
      setPlaying(true);
    }

    const updateCaption = () => {
      if (!action) return;
      const clip = action.getClip();
      ui.caption.textContent = `${clipNames[clips.indexOf(clip)]}: t = ${action.time.toFixed(2)} s / ${clip.duration.toFixed(2)} s`;
    };

    // Follows the container's size (the page's CSS, window resizes, a collapsed <details>).
    new ResizeObserver(() => {
      camera.aspect = width() / height();
      camera.updateProjectionMatrix();
      renderer.setSize(width(), height());
    }).observe(container);

    const timer = new THREE.Timer();
    let sinceCaption = Infinity;
    const frame = (timestamp) => {
      timer.update(timestamp);
      const dt = Math.min(timer.getDelta(), 0.1); // a hidden tab must not jump the animation
      if (state.playing) mixer.update(dt);
      state.time = action ? action.time : 0;
      sinceCaption += dt;
      if (sinceCaption > 0.1) { // ten caption updates a second are enough to read
        updateCaption();
        sinceCaption = 0;
      }
      controls.update();
      renderer.render(scene, camera);
      requestAnimationFrame(frame);
    };
    renderer.render(scene, camera);
    updateCaption();

    state.clips = clipNames;
    state.ready = true;
    requestAnimationFrame(frame);
  } catch (e) {
    fail(e && e.message ? e.message : String(e), container);
  }
}

// The bundle sits at the end of <body>, but wait for the DOM if it is ever loaded earlier.
if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
