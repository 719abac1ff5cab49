// The 3D view of report.html (report/report_page.h): the fitted body from the page's embedded
// body.glb (the base64 data: URI of the link <a id="body-glb">), skinned and textured, with orbit controls and the
// tracked motion on a frame slider. Bundled with three.js by build_viewer.mjs into one script that
// the page inlines, so that it works opened from disk with no network.
//
// State for tests and scripts: window.bodiesViewer = {state: "loading" | "ready" | "error",
// frames, frame, error, setFrame(k), readyMs (performance.now() when the body was first drawn),
// textured, morphTargets}; the page's #viewer-status says the same to a person.

import {
  AnimationMixer,
  Box3,
  Color,
  DirectionalLight,
  HemisphereLight,
  PerspectiveCamera,
  Scene,
  Vector3,
  WebGLRenderer,
} from 'three';
import {GLTFLoader} from 'three/examples/jsm/loaders/GLTFLoader.js';
import {OrbitControls} from 'three/examples/jsm/controls/OrbitControls.js';

// The camera's vertical field of view, degrees, and how much room the framing leaves around the
// body (1 = its bounding box touches the view's edges).
const kFieldOfViewDeg = 35;
const kFramingMargin = 1.15;

const viewer = {
  state: 'loading',
  frames: 0,
  frame: 0,
  error: null,
  setFrame: () => {},
  readyMs: null,
  textured: false,
  morphTargets: 0,
};
window.bodiesViewer = viewer;

function setStatus(text) {
  const status = document.getElementById('viewer-status');
  if (status) status.textContent = text;
}

function fail(message) {
  viewer.state = 'error';
  viewer.error = message;
  setStatus('3D view unavailable: ' + message);
  console.warn('bodies report: 3D view unavailable: ' + message);
}

// The bytes of a base64 data: URI.
function decodeDataUri(uri) {
  const binary = atob(uri.slice(uri.indexOf(',') + 1));
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes.buffer;
}

function webglAvailable() {
  try {
    const canvas = document.createElement('canvas');
    return !!(canvas.getContext('webgl2') || canvas.getContext('webgl'));
  } catch (e) {
    return false;
  }
}

function start() {
  const host = document.getElementById('viewer');
  const data = document.getElementById('body-glb');
  if (!host || !data) return fail('the page has no embedded body.glb');
  if (!webglAvailable()) return fail('this browser has no WebGL');

  const renderer = new WebGLRenderer({antialias: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  host.appendChild(renderer.domElement);
  const scene = new Scene();
  scene.background = new Color(host.dataset.background || '#eef0f3');
  scene.add(new HemisphereLight(0xffffff, 0x8d8d8d, 2.2));
  const key = new DirectionalLight(0xffffff, 1.6);
  key.position.set(1, 2, 3);
  scene.add(key);
  const camera = new PerspectiveCamera(kFieldOfViewDeg, 1, 0.01, 100);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = true;

  const resize = () => {
    const width = host.clientWidth || 640;
    const height = host.clientHeight || 480;
    renderer.setSize(width, height);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
  };
  window.addEventListener('resize', resize);
  resize();

  const slider = document.getElementById('frame-slider');
  const label = document.getElementById('frame-label');
  const play = document.getElementById('play');
  const indices = JSON.parse(document.getElementById('frame-indices')?.textContent || '[]');

  new GLTFLoader().parse(
      decodeDataUri(data.getAttribute('href')), '',
      (gltf) => {
        const body = gltf.scene;
        scene.add(body);
        body.traverse((object) => {
          // The animation moves the body far from its rest bounds: never cull it.
          if (!object.isMesh) return;
          object.frustumCulled = false;
          if (object.material && object.material.map) viewer.textured = true;
          viewer.morphTargets += (object.morphTargetInfluences || []).length;
        });
        let mixer = null;
        let times = [0];
        const clip = gltf.animations[0];
        if (clip) {
          mixer = new AnimationMixer(body);
          mixer.clipAction(clip).play();
          times = Array.from(clip.tracks[0].times);
        }
        viewer.frames = times.length;
        const showFrame = (k) => {
          viewer.frame = Math.max(0, Math.min(times.length - 1, k));
          if (mixer) mixer.setTime(times[viewer.frame]);
          if (slider) slider.value = String(viewer.frame);
          if (label) {
            const index = indices[viewer.frame] ?? viewer.frame;
            label.textContent = 'frame ' + index + ' (' + (viewer.frame + 1) + ' of ' +
                times.length + ')';
          }
        };
        viewer.setFrame = showFrame;
        showFrame(0);

        // Frame the body as posed in the first frame: its skinned bounds.
        body.updateMatrixWorld(true);
        const box = new Box3();
        body.traverse((object) => {
          if (!object.isMesh) return;
          object.computeBoundingBox();
          box.union(object.boundingBox.clone().applyMatrix4(object.matrixWorld));
        });
        const centre = box.getCenter(new Vector3());
        const size = box.getSize(new Vector3()).max(new Vector3(0.1, 0.1, 0.1));
        // Near enough that the body's height (or width, in a narrow view) fills the view, with
        // the margin, from in front of its nearest point.
        const tanHalf = Math.tan((kFieldOfViewDeg * Math.PI) / 360);
        const distance = kFramingMargin *
                Math.max(size.y / 2 / tanHalf, size.x / 2 / (tanHalf * camera.aspect)) +
            size.z / 2;
        camera.position.set(centre.x, centre.y, centre.z + distance);
        camera.near = distance / 100;
        camera.far = distance * 100;
        camera.updateProjectionMatrix();
        controls.target.copy(centre);
        controls.update();

        if (slider) {
          slider.max = String(times.length - 1);
          slider.disabled = times.length < 2;
          slider.addEventListener('input', () => {
            playing = false;
            if (play) play.textContent = 'Play';
            showFrame(Number(slider.value));
          });
        }
        let playing = false;
        let playTime = 0;
        if (play) {
          play.disabled = times.length < 2;
          play.addEventListener('click', () => {
            playing = !playing;
            play.textContent = playing ? 'Pause' : 'Play';
            playTime = times[viewer.frame];
          });
        }
        const duration = times[times.length - 1];
        let last = performance.now();
        renderer.setAnimationLoop((now) => {
          const seconds = (now - last) / 1000;
          last = now;
          if (playing && duration > 0) {
            playTime = (playTime + seconds) % duration;
            let k = 0;
            while (k + 1 < times.length && times[k + 1] <= playTime) ++k;
            showFrame(k);
          }
          controls.update();
          renderer.render(scene, camera);
          if (viewer.state !== 'ready') {
            viewer.readyMs = performance.now();
            viewer.state = 'ready';
            setStatus('');
          }
        });
      },
      (error) => fail(String(error && error.message ? error.message : error)));
}

if (document.readyState === 'loading') {
  document.addEventListener('DOMContentLoaded', start);
} else {
  start();
}
