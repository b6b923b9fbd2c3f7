// TeleFMG live view: the robot hand in 3-D (three.js), built from the hand's MuJoCo model as the view
// serves it (/api/hand: bodies, hinges, visual geoms; the hand's own STL meshes), posed every frame from
// the joint commands in the page's state; with --sim-hand the joints MuJoCo reached show over it as a
// green skeleton. Beside it a human hand skeleton in the predicted human angles.
import * as THREE from "three";
import { STLLoader } from "three/addons/loaders/STLLoader.js";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { mergeVertices } from "three/addons/utils/BufferGeometryUtils.js";

const view = window.telefmgView;
const box = document.getElementById("hand3d");
const note = (text) => { document.getElementById("hand3d-note").textContent = text; };
const query = `?token=${encodeURIComponent(view.token)}`;

// A hand from its description: a Group per body at its rest frame; each hinge a pivot Group at the joint's
// anchor, turned about its axis (as MuJoCo does: body frame, then each joint about its own point).
class RobotHand {
  constructor(desc, meshes, material) {
    this.root = new THREE.Group();
    this.bodies = [];  // {name, frame (rest), inner (after the hinges), parent index or -1}
    this.hinges = [];  // {pivot, axis, index into the joint commands}
    for (const b of desc.bodies) {
      const frame = new THREE.Group();
      frame.name = b.name;
      frame.position.fromArray(b.pos);
      frame.quaternion.set(b.quat[1], b.quat[2], b.quat[3], b.quat[0]);
      let inner = frame;
      for (const j of b.joints) {
        const pivot = new THREE.Group(), back = new THREE.Group();
        pivot.position.fromArray(j.pos);
        back.position.set(-j.pos[0], -j.pos[1], -j.pos[2]);
        inner.add(pivot); pivot.add(back);
        this.hinges.push({ pivot, axis: new THREE.Vector3().fromArray(j.axis).normalize(), index: j.index });
        inner = back;
      }
      (b.parent < 0 ? this.root : this.bodies[b.parent].inner).add(frame);
      this.bodies.push({ name: b.name, frame, inner, parent: b.parent });
    }
    if (material) for (const g of desc.geoms) this.bodies[g.body].inner.add(geomObject(g, meshes, material));
    this.q = null;
  }

  // Drawn as its skeleton instead of its meshes: a line from each body's origin to its parent's and a dot at
  // each, over the solid hand (no depth test), so the reached pose shows through the commanded one.
  addSkeleton(color) {
    const links = this.bodies.filter((b) => b.parent >= 0).map((b) => [b.name, this.bodies[b.parent].name]);
    this.lines = new THREE.LineSegments(new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ color, depthTest: false }));
    this.lines.geometry.setAttribute("position", new THREE.Float32BufferAttribute(new Float32Array(links.length * 6), 3));
    this.lines.renderOrder = 2;
    this.links = links;
    this.root.add(this.lines);
    const dot = new THREE.MeshBasicMaterial({ color, depthTest: false });
    this.dots = this.bodies.map(() => {
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.004, 8, 6), dot);
      m.renderOrder = 2;
      this.root.add(m);
      return m;
    });
  }

  updateSkeleton() {
    const at = this.bodyPositions(), pos = this.lines.geometry.attributes.position;
    this.links.forEach(([a, b], i) => { pos.setXYZ(2 * i, ...at[a]); pos.setXYZ(2 * i + 1, ...at[b]); });
    pos.needsUpdate = true;
    this.bodies.forEach((b, i) => this.dots[i].position.fromArray(at[b.name]));
  }

  setPose(q) {
    for (const h of this.hinges) h.pivot.quaternion.setFromAxisAngle(h.axis, h.index >= 0 ? q[h.index] : 0);
    this.q = q;
  }

  bodyPositions() {  // each body's origin in the hand's own frame, read back from the scene graph
    this.root.updateMatrixWorld(true);
    const inv = new THREE.Matrix4().copy(this.root.matrixWorld).invert(), out = {};
    for (const b of this.bodies) out[b.name] = new THREE.Vector3().setFromMatrixPosition(b.frame.matrixWorld).applyMatrix4(inv).toArray();
    return out;
  }
}

function geomObject(g, meshes, material) {
  const mat = material(g.rgba);
  let geometry;
  if (g.type === "mesh") geometry = meshes[g.mesh];
  else if (g.type === "box") geometry = new THREE.BoxGeometry(2 * g.size[0], 2 * g.size[1], 2 * g.size[2]);
  else if (g.type === "capsule") geometry = new THREE.CapsuleGeometry(g.size[0], 2 * g.size[1], 4, 12).rotateX(Math.PI / 2);
  else if (g.type === "cylinder") geometry = new THREE.CylinderGeometry(g.size[0], g.size[0], 2 * g.size[1], 16).rotateX(Math.PI / 2);
  else if (g.type === "sphere") geometry = new THREE.SphereGeometry(g.size[0], 16, 12);
  else geometry = new THREE.SphereGeometry(1, 16, 12).scale(g.size[0], g.size[1], g.size[2]);  // ellipsoid
  const mesh = new THREE.Mesh(geometry, mat);
  mesh.position.fromArray(g.pos);
  mesh.quaternion.set(g.quat[1], g.quat[2], g.quat[3], g.quat[0]);  // MuJoCo's capsule axis is z; three's is y
  if (g.scale) mesh.scale.fromArray(g.scale);
  return mesh;
}

// The human hand as a skeleton: palm normal +x, fingers along +z (the robot hand's frame); flexion turns
// each finger about y toward the palm; the thumb sits turned across the palm (opposition) and flexes
// about its own axis. MCP and PIP from the angles, DIP = 2/3 PIP; the thumb has MCP and IP.
const HUMAN = [  // base (m, in the palm), segment lengths (m)
  { base: [0.01, -0.035, 0.03], lengths: [0.04, 0.032] },
  { base: [0, -0.028, 0.095], lengths: [0.045, 0.026, 0.02] },
  { base: [0, -0.008, 0.1], lengths: [0.05, 0.03, 0.021] },
  { base: [0, 0.012, 0.095], lengths: [0.046, 0.028, 0.02] },
  { base: [0, 0.03, 0.085], lengths: [0.036, 0.021, 0.018] },
];
class HumanHand {
  constructor() {
    this.root = new THREE.Group();
    const bone = new THREE.MeshLambertMaterial({ color: 0xd7a98c });
    const joint = new THREE.MeshLambertMaterial({ color: 0x8d6e63 });
    const palm = new THREE.Mesh(new THREE.BoxGeometry(0.02, 0.075, 0.1), bone);
    palm.position.set(-0.005, 0, 0.05);
    this.root.add(palm);
    this.joints = [];  // per finger: its joint Groups, proximal first
    HUMAN.forEach((f, k) => {
      let parent = new THREE.Group();
      parent.position.fromArray(f.base);
      if (k === 0) parent.rotation.set(-0.9, -0.5, 0.3);  // the thumb's base, turned across the palm
      this.root.add(parent);
      const chain = [];
      f.lengths.forEach((len) => {
        const j = new THREE.Group();
        parent.add(j);
        j.add(new THREE.Mesh(new THREE.SphereGeometry(0.0065, 10, 8), joint));
        const seg = new THREE.Mesh(new THREE.CylinderGeometry(0.0055, 0.0055, len, 10).rotateX(Math.PI / 2), bone);
        seg.position.z = len / 2;
        j.add(seg);
        const end = new THREE.Group();
        end.position.z = len;
        j.add(end);
        chain.push(j);
        parent = end;
      });
      this.joints.push(chain);
    });
  }

  setAngles(deg) {
    const rad = (d) => (d * Math.PI) / 180;
    this.joints.forEach((chain, f) => {
      const mcp = rad(deg[f]), pip = rad(deg[5 + f]);
      const bends = f === 0 ? [mcp, pip] : [mcp, pip, (2 / 3) * pip];
      chain.forEach((j, i) => j.rotation.set(0, bends[i], 0));
    });
  }
}

async function loadMeshes(desc) {
  const loader = new STLLoader(), names = [...new Set(desc.geoms.filter((g) => g.mesh).map((g) => g.mesh))];
  const meshes = {};
  await Promise.all(names.map(async (n) => {
    // an STL repeats each vertex for every triangle it is in: shared once, the vertex work is a sixth
    const raw = await loader.loadAsync(`/hand/${encodeURIComponent(n)}${query}`);
    raw.deleteAttribute("normal");
    meshes[n] = mergeVertices(raw, 1e-6);
    meshes[n].computeVertexNormals();
  }));
  return meshes;
}

async function main() {
  const desc = await (await fetch(`/api/hand${query}`)).json();
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: false });  // no MSAA: software WebGL pays for every sample
  } catch (e) {
    note(`no 3-D hand: this browser has no WebGL (${e.message})`);
    return;
  }
  const meshes = await loadMeshes(desc);
  const W = 520, H = 360;
  renderer.setSize(W, H);
  box.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(0.5, -0.3, 0.8);
  scene.add(sun);
  const solid = (rgba) => new THREE.MeshLambertMaterial({ color: new THREE.Color(rgba[0], rgba[1], rgba[2]) });
  const robot = new RobotHand(desc, meshes, solid);
  const reached = new RobotHand(desc, meshes, null);
  reached.addSkeleton(0x2e7d32);
  const human = new HumanHand();
  human.root.position.set(0, -0.17, 0);
  scene.add(robot.root, reached.root, human.root);
  const camera = new THREE.PerspectiveCamera(40, W / H, 0.01, 10);
  camera.up.set(0, 0, 1);  // MuJoCo's z is up
  camera.position.set(0.34, 0.1, 0.22);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(0, -0.08, 0.09);
  controls.update();

  // drawn on demand: when a new state came (the view sends 30 a second) or the camera moved; a still
  // page costs nothing. `fps` counts the frames drawn in the last second; `measureMaxFps` draws every
  // animation frame for a while, to show what the page can draw.
  let shown = null, moved = true, frames = 0, t0 = performance.now(), flatOutUntil = 0;
  controls.addEventListener("change", () => { moved = true; });
  const hand3d = { robot, reached, human, scene, applied: null };
  hand3d.measureMaxFps = (seconds) => new Promise((done) => {
    let n = 0;
    const start = performance.now();
    flatOutUntil = start + 1000 * seconds;
    const count = () => {
      n++;
      if (performance.now() < flatOutUntil) requestAnimationFrame(count);
      else done((n * 1000) / (performance.now() - start));
    };
    requestAnimationFrame(count);
  });
  window.telefmgHand3d = hand3d;
  const loop = () => {
    const s = view.state, now = performance.now();
    const fresh = s && s !== shown;
    if (fresh) {  // a new state: pose the hands from it
      shown = s;
      robot.setPose(s.hand_pose.commanded);
      reached.root.visible = !!s.hand_pose.reached && document.getElementById("show-reached").checked;
      if (s.hand_pose.reached) { reached.setPose(s.hand_pose.reached); reached.updateSkeleton(); }
      human.root.visible = document.getElementById("show-human").checked;
      human.setAngles(s.angles || new Array(10).fill(0));
      hand3d.applied = { t: s.t, angles: s.angles, commanded: s.hand_pose.commanded, reached: s.hand_pose.reached };
    }
    const drawing = document.getElementById("show-3d").checked;
    renderer.domElement.style.visibility = drawing ? "visible" : "hidden";
    if (drawing && (fresh || moved || now < flatOutUntil)) {
      moved = false;
      renderer.render(scene, camera);
      frames++;
    }
    if (now - t0 >= 1000) {
      view.fps = (frames * 1000) / (now - t0);
      document.getElementById("fps").textContent = `${Math.round(view.fps)} frames/s drawn`;
      frames = 0; t0 = now;
    }
    controls.update();
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
}

main().catch((e) => note(`no 3-D hand: ${e.message}`));
