// facecap's 3-D viewer: plays face.glb and the tracked markers over the take, with the rig's
// camera frusta, a timeline slider and play/pause. The page is self-contained: facecap writes
// the take's data into it (window.FACECAP_VIEWER_DATA) so it opens from disk with no network.
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const data = window.FACECAP_VIEWER_DATA;
const MM = 0.001; // glTF and the scene are in metres; facecap's files are in millimetres.

function base64ToBytes(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i += 1) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1d2128);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.2));
const key = new THREE.DirectionalLight(0xffffff, 1.5);
key.position.set(0.3, 0.5, 1.0);
scene.add(key);

// Everything facecap writes is in the rig frame (OpenCV axes: y down, z forward). A half turn
// about x shows it with y up, as glTF and three.js expect; face.glb carries the same root.
const rig = new THREE.Group();
rig.quaternion.set(1, 0, 0, 0);
scene.add(rig);

const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 20);
const controls = new OrbitControls(camera, canvas);

// Camera frusta: each rig camera's centre and the four image corners at a short depth.
function addFrusta() {
  const material = new THREE.LineBasicMaterial({ color: 0x7fb2ff });
  for (const cam of data.cameras) {
    const depth = 120; // mm
    const corners = [
      [0, 0],
      [cam.width, 0],
      [cam.width, cam.height],
      [0, cam.height],
    ].map(([u, v]) => [((u - cam.cx) / cam.fx) * depth, ((v - cam.cy) / cam.fy) * depth, depth]);
    // cam_from_rig: x_cam = R x_rig + t, so x_rig = R^T (x_cam - t).
    const toRig = ([x, y, z]) => {
      const d = [x - cam.t[0], y - cam.t[1], z - cam.t[2]];
      const r = cam.R;
      return new THREE.Vector3(
        (r[0] * d[0] + r[3] * d[1] + r[6] * d[2]) * MM,
        (r[1] * d[0] + r[4] * d[1] + r[7] * d[2]) * MM,
        (r[2] * d[0] + r[5] * d[1] + r[8] * d[2]) * MM,
      );
    };
    const centre = toRig([0, 0, 0]);
    const rigCorners = corners.map(toRig);
    const points = [];
    for (let i = 0; i < 4; i += 1) {
      points.push(centre, rigCorners[i], rigCorners[i], rigCorners[(i + 1) % 4]);
    }
    const geometry = new THREE.BufferGeometry().setFromPoints(points);
    const lines = new THREE.LineSegments(geometry, material);
    lines.name = `frustum ${cam.name}`;
    rig.add(lines);
  }
}

// Tracked markers: one sphere per marker, coloured by status, hidden when missing.
const statusColours = { measured: 0x4fdc7a, recovered: 0xffc14d, filled: 0xc77dff };
const markerMeshes = [];
const markerPositions = data.markers.positions ? base64ToBytes(data.markers.positions) : null;
const markerFloats = markerPositions ? new Float32Array(markerPositions.buffer) : new Float32Array(0);
const markerStatus = data.markers.status || [];
function addMarkers() {
  const geometry = new THREE.SphereGeometry(2.5 * MM, 12, 8);
  for (let m = 0; m < data.markers.labels.length; m += 1) {
    const material = new THREE.MeshBasicMaterial({ color: statusColours.measured });
    const sphere = new THREE.Mesh(geometry, material);
    sphere.name = data.markers.labels[m];
    rig.add(sphere);
    markerMeshes.push(sphere);
  }
}

const frameCount = data.frames;
const fps = data.fps;
let mixer = null;
let action = null;
const slider = document.getElementById('timeline');
const label = document.getElementById('frame-label');
const playButton = document.getElementById('play');
slider.max = String(Math.max(frameCount - 1, 0));
let playing = false;
let currentFrame = 0;

function showFrame(frame) {
  currentFrame = Math.min(Math.max(frame, 0), Math.max(frameCount - 1, 0));
  slider.value = String(currentFrame);
  label.textContent = `frame ${currentFrame} / ${frameCount - 1}  (${(currentFrame / fps).toFixed(2)} s)`;
  if (mixer) {
    action.time = currentFrame / fps;
    mixer.update(0);
  }
  const markerCount = markerMeshes.length;
  for (let m = 0; m < markerCount; m += 1) {
    const at = (currentFrame * markerCount + m) * 3;
    const x = markerFloats[at];
    const sphere = markerMeshes[m];
    sphere.visible = Number.isFinite(x);
    if (sphere.visible) {
      sphere.position.set(x * MM, markerFloats[at + 1] * MM, markerFloats[at + 2] * MM);
      const status = markerStatus.length ? markerStatus[currentFrame * markerCount + m] : 0;
      sphere.material.color.setHex([statusColours.measured, statusColours.recovered, statusColours.filled][status] || statusColours.measured);
    }
  }
  renderer.render(scene, camera);
}

function resize() {
  const width = canvas.clientWidth;
  const height = canvas.clientHeight;
  renderer.setSize(width, height, false);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
  renderer.render(scene, camera);
}

function frameTheFace() {
  const box = new THREE.Box3().setFromObject(scene.getObjectByName('face') || rig);
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3()).length();
  camera.position.copy(centre).add(new THREE.Vector3(0.25 * size, 0.15 * size, 1.6 * size));
  controls.target.copy(centre);
  controls.update();
}

let last = null;
let framesPlayed = 0;
function tick(now) {
  if (playing) {
    if (last !== null) {
      const advance = Math.floor(((now - last) / 1000) * fps);
      if (advance > 0) {
        showFrame((currentFrame + advance) % Math.max(frameCount, 1));
        last = now;
        // Frames played since the page opened: a slow machine may skip a whole loop of the
        // take between two animation frames, so the slider alone cannot show that play moved.
        framesPlayed += advance;
        document.body.dataset.framesPlayed = String(framesPlayed);
      }
    } else {
      last = now;
    }
  }
  requestAnimationFrame(tick);
}

slider.addEventListener('input', () => showFrame(Number(slider.value)));
playButton.addEventListener('click', () => {
  playing = !playing;
  last = null;
  playButton.textContent = playing ? 'Pause' : 'Play';
});
controls.addEventListener('change', () => renderer.render(scene, camera));
window.addEventListener('resize', resize);

addFrusta();
addMarkers();
const loader = new GLTFLoader();
loader.parse(base64ToBytes(data.glb).buffer, '', (gltf) => {
  // face.glb's root already turns the rig frame into y-up; its contents go in the scene as is.
  scene.add(gltf.scene);
  if (gltf.animations.length > 0) {
    mixer = new THREE.AnimationMixer(gltf.scene);
    action = mixer.clipAction(gltf.animations[0]);
    action.play();
    action.paused = true;
  }
  resize();
  frameTheFace();
  showFrame(0);
  document.body.dataset.ready = 'true';
  requestAnimationFrame(tick);
}, (error) => {
  console.error(`face.glb could not be read: ${error.message || error}`);
});
