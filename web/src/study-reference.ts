// The study's reference render: the ground-truth posed mannequin of a task
// as a still picture, like the reference render the paper's participants
// were given. The server exports the reference pose (with the study's body
// shape, the same as the participant's mannequin) as a GLB (/api/export);
// it is drawn here once from the front, in the page's studio light, with a
// green finish so it is not taken for the mannequin being posed, and the
// renderer is thrown away again (a picture costs no WebGL context while the
// participant works).
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const REFERENCE_COLOUR = 0x7fb77e;

export interface ReferenceRenderOptions {
  width?: number;
  height?: number;
  /** "front" (the sketch's view, as in the paper) or "side" (from the figure's left) */
  view?: "front" | "side";
}

/** A PNG data URL of the posed mannequin in `glb`. */
export async function renderReference(glb: ArrayBuffer, options: ReferenceRenderOptions = {}): Promise<string> {
  const width = options.width ?? 480;
  const height = options.height ?? 640;
  const gltf = await new GLTFLoader().parseAsync(glb, "");
  const root = gltf.scene;
  const material = new THREE.MeshStandardMaterial({ color: REFERENCE_COLOUR, roughness: 0.55, metalness: 0 });
  const skinned: THREE.SkinnedMesh[] = [];
  root.traverse((o) => {
    const mesh = o as THREE.Mesh;
    if (!mesh.isMesh) return;
    mesh.material = material;
    mesh.castShadow = true;
    mesh.frustumCulled = false;
    if ((o as THREE.SkinnedMesh).isSkinnedMesh) skinned.push(o as THREE.SkinnedMesh);
  });

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x9a9488, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 2.2);
  sun.position.set(1.8, 4.2, 3.2);
  sun.castShadow = true;
  sun.shadow.mapSize.set(1024, 1024);
  Object.assign(sun.shadow.camera, { left: -2, right: 2, top: 2.5, bottom: -1.5, near: 0.5, far: 12 });
  sun.shadow.bias = -0.0005;
  scene.add(sun);
  const fill = new THREE.DirectionalLight(0xdfe8ff, 0.6);
  fill.position.set(-3, 2, -2);
  scene.add(fill);
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(20, 20), new THREE.ShadowMaterial({ opacity: 0.18 }));
  floor.rotation.x = -Math.PI / 2;
  floor.receiveShadow = true;
  scene.add(floor);
  const grid = new THREE.GridHelper(8, 16, 0xa9afb8, 0xd3d6db);
  grid.position.y = 0.0005;
  scene.add(grid);
  scene.add(root);

  // Frame the posed body (its skinned vertices), at least a standing person's height.
  root.updateMatrixWorld(true);
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  for (const mesh of skinned) {
    const position = mesh.geometry.getAttribute("position");
    for (let i = 0; i < position.count; i++) {
      mesh.getVertexPosition(i, v);
      box.expandByPoint(v.applyMatrix4(mesh.matrixWorld));
    }
  }
  if (box.isEmpty()) box.setFromObject(root);
  box.min.y = Math.min(box.min.y, 0);
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const camera = new THREE.PerspectiveCamera(35, width / height, 0.05, 100);
  const side = options.view === "side";
  const halfW = Math.max(0.5, (side ? size.z : size.x) / 2);
  const halfH = Math.max(0.95, size.y / 2);
  const depth = (side ? size.x : size.z) / 2;
  const vfov = THREE.MathUtils.degToRad(camera.fov);
  const hfov = 2 * Math.atan(Math.tan(vfov / 2) * camera.aspect);
  const distance = 1.12 * Math.max(halfH / Math.tan(vfov / 2), halfW / Math.tan(hfov / 2)) + depth;
  const direction = (side ? new THREE.Vector3(1, 0.06, 0) : new THREE.Vector3(0, 0.06, 1)).normalize();
  camera.position.copy(centre).addScaledVector(direction, distance);
  camera.lookAt(centre);

  const canvas = document.createElement("canvas");
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  try {
    renderer.setPixelRatio(1);
    renderer.setSize(width, height, false);
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = THREE.PCFShadowMap;
    renderer.outputColorSpace = THREE.SRGBColorSpace;
    renderer.render(scene, camera);
    return canvas.toDataURL("image/png");
  } finally {
    scene.traverse((o) => {
      const mesh = o as THREE.Mesh;
      mesh.geometry?.dispose();
      const m = mesh.material as THREE.Material | THREE.Material[] | undefined;
      if (Array.isArray(m)) m.forEach((x) => x.dispose());
      else m?.dispose();
    });
    renderer.dispose();
    renderer.forceContextLoss();
  }
}
