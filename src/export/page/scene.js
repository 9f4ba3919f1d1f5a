// ---- Scene ----------------------------------------------------------

const renderer = new V.WebGLRenderer({ canvas: el('view'), antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
renderer.outputColorSpace = V.SRGBColorSpace;
renderer.toneMapping = V.NeutralToneMapping;
// Shadows and the floor come after the first frame (see `finishStage`).
renderer.shadowMap.enabled = false;
renderer.shadowMap.type = V.PCFShadowMap;
const scene = new V.Scene();
scene.background = new V.Color(0x24272d);
const camera = new V.PerspectiveCamera(35, 1, 0.05, 500);
const controls = new V.OrbitControls(camera, renderer.domElement);
controls.enableDamping = true;
controls.dampingFactor = 0.12;
scene.add(new V.HemisphereLight(0xf2f4f8, 0x3a3c40, 1.6));
const key = new V.DirectionalLight(0xffffff, 2.2);
key.castShadow = true;
key.shadow.mapSize.set(1024, 1024);
key.shadow.bias = -0.0005;
scene.add(key, key.target);
const rim = new V.DirectionalLight(0xc8d4ff, 0.8);
scene.add(rim);

function resize() {
  const w = ui.stage.clientWidth || 1;
  const h = ui.stage.clientHeight || 1;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => {
  resize();
  draw();
});
