// The 3D scene: the arm drawn from its D-H frames with cylinders and boxes, each frame's axes
// labelled, joint axes, base, tool and an optional target. Built once; update(fk) moves it.
// Every object that the tests count carries userData.kind.
import * as THREE from 'three';

const AXIS_COLOURS = [0xd62728, 0x2ca02c, 0x1f77b4]; // x red, y green, z blue
const UP = new THREE.Vector3(0, 1, 0); // three's cylinders and boxes are built along y

/// Places an object (matrixAutoUpdate off) at a row-major 4 x 4 transform.
function place(object, m) {
  object.matrix.set(...m);
  object.matrixWorldNeedsUpdate = true;
}

/// A text label that always faces the camera.
function label(text, size, colour = '#222') {
  const canvas = document.createElement('canvas');
  const ctx = canvas.getContext('2d');
  const font = 'bold 40px DejaVu Sans, sans-serif';
  ctx.font = font;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 8;
  canvas.height = 52;
  ctx.font = font;
  ctx.fillStyle = colour;
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 4, 26);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.scale.set((size * canvas.width) / canvas.height, size, 1);
  sprite.renderOrder = 2;
  sprite.userData.kind = 'label';
  sprite.userData.text = text;
  return sprite;
}

/// Three arrows (x, y, z) of a frame, each labelled "x<name>", "y<name>", "z<name>".
function axes(name, length, kind) {
  const group = new THREE.Group();
  group.matrixAutoUpdate = false;
  group.userData.kind = kind;
  group.userData.name = name;
  ['x', 'y', 'z'].forEach((axis, k) => {
    const dir = new THREE.Vector3().setComponent(k, 1);
    const arrow = new THREE.ArrowHelper(dir, new THREE.Vector3(), length, AXIS_COLOURS[k], 0.2 * length, 0.1 * length);
    group.add(arrow);
    const tag = label(`${axis}${name}`, 0.28 * length, `#${AXIS_COLOURS[k].toString(16).padStart(6, '0')}`);
    tag.position.copy(dir).multiplyScalar(1.18 * length);
    group.add(tag);
  });
  return group;
}

/// Puts a unit-height mesh (built along y, centred) between points a and b.
function span(mesh, a, b) {
  const from = new THREE.Vector3(...a);
  const dir = new THREE.Vector3(...b).sub(from);
  const length = dir.length();
  mesh.visible = length > 1e-9;
  if (!mesh.visible) return;
  mesh.position.copy(from).addScaledVector(dir, 0.5);
  mesh.quaternion.setFromUnitVectors(UP, dir.divideScalar(length));
  mesh.scale.set(1, length, 1);
}

export class ArmScene {
  /// robot: the embedded robot (SI); reach: a bound on its reach in m, for the sizes.
  constructor(robot, reach, target) {
    this.robot = robot;
    const s = Math.max(reach, 0.05);
    this.size = s;
    const r = 0.025 * s; // link radius
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf4f5f7);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(1, -2, 3);
    this.scene.add(sun);

    const grid = new THREE.GridHelper(2.4 * s, 12, 0xb8bcc4, 0xd8dbe0);
    grid.rotation.x = Math.PI / 2; // three's grid lies in x-z; the robot's floor is x-y
    this.scene.add(grid);

    const linkMaterial = new THREE.MeshLambertMaterial({ color: 0x8a94a6 });
    const jointMaterial = new THREE.MeshLambertMaterial({ color: 0xf0a030 });
    const cylinder = new THREE.CylinderGeometry(1, 1, 1, 24);
    const box = new THREE.BoxGeometry(1, 1, 1);

    const base = new THREE.Mesh(new THREE.CylinderGeometry(3 * r, 3.6 * r, 1.5 * r, 32), linkMaterial);
    base.rotation.x = Math.PI / 2;
    base.position.z = -0.75 * r;
    base.userData.kind = 'base';
    this.scene.add(base);
    this.baseLink = new THREE.Mesh(cylinder, linkMaterial);
    this.baseLink.scale.set(r, 1, r);
    this.scene.add(this.baseLink);

    const n = robot.joints.length;
    this.frames = [];
    for (let i = 0; i <= n; ++i) {
      const frame = axes(String(i), 0.1 * s, 'frame');
      this.scene.add(frame);
      this.frames.push(frame);
    }

    this.links = robot.joints.map(() => {
      const group = new THREE.Group();
      group.userData.kind = 'link';
      for (let k = 0; k < 2; ++k) {
        const part = new THREE.Mesh(cylinder, linkMaterial);
        part.userData.radius = r;
        group.add(part);
      }
      this.scene.add(group);
      return group;
    });

    this.joints = robot.joints.map((joint, i) => {
      const group = new THREE.Group();
      group.userData.kind = 'joint';
      const body =
        joint.type === 'revolute' ? new THREE.Mesh(cylinder, jointMaterial) : new THREE.Mesh(box, jointMaterial);
      body.scale.set(1.6 * r, 3.2 * r, 1.6 * r);
      group.add(body);
      const line = new THREE.Line(
        new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, -0.15 * s, 0), new THREE.Vector3(0, 0.15 * s, 0)]),
        new THREE.LineDashedMaterial({ color: 0x505a6a, dashSize: 0.012 * s, gapSize: 0.008 * s }),
      );
      line.computeLineDistances();
      line.userData.kind = 'joint-axis';
      group.add(line);
      const tag = label(`J${i + 1}`, 0.03 * s, '#8a5200');
      tag.position.set(-2.6 * r, 0, 0);
      group.add(tag);
      this.scene.add(group);
      return group;
    });

    this.toolLink = new THREE.Mesh(cylinder, new THREE.MeshLambertMaterial({ color: 0x4a6fa5 }));
    this.toolLink.userData.radius = 0.6 * r;
    this.scene.add(this.toolLink);
    this.tool = axes('t', 0.13 * s, 'tool');
    this.scene.add(this.tool);

    if (target) {
      this.target = axes('', 0.16 * s, 'target');
      place(this.target, target);
      const ball = new THREE.Mesh(
        new THREE.SphereGeometry(1.2 * r, 24, 16),
        new THREE.MeshLambertMaterial({ color: 0xe03070, transparent: true, opacity: 0.5 }),
      );
      this.target.add(ball);
      const tag = label('target', 0.035 * s, '#b0104a');
      tag.position.set(0, 0, -0.06 * s);
      this.target.add(tag);
      this.scene.add(this.target);
    }
  }

  /// Moves everything to a forward-kinematics result (kinematics.js).
  update(fk) {
    fk.frames.forEach((m, i) => place(this.frames[i], m));
    span(this.baseLink, [0, 0, 0], [fk.frames[0][3], fk.frames[0][7], fk.frames[0][11]]);
    fk.joints.forEach((j, i) => {
      const next = fk.frames[i + 1];
      const prev = fk.frames[i];
      const [first, second] = this.links[i].children;
      span(first, [prev[3], prev[7], prev[11]], j.corner);
      span(second, j.corner, [next[3], next[7], next[11]]);
      for (const part of [first, second]) part.scale.x = part.scale.z = part.userData.radius;
      const group = this.joints[i];
      group.position.set(...j.point);
      group.quaternion.setFromUnitVectors(UP, new THREE.Vector3(...j.axis));
    });
    const flange = fk.frames[fk.frames.length - 1];
    span(this.toolLink, [flange[3], flange[7], flange[11]], [fk.tool[3], fk.tool[7], fk.tool[11]]);
    this.toolLink.scale.x = this.toolLink.scale.z = this.toolLink.userData.radius;
    place(this.tool, fk.tool);
  }

  /// How many objects of each kind the scene holds (the browser tests compare these with the robot).
  counts() {
    const counts = {};
    this.scene.traverse((o) => {
      const kind = o.userData.kind;
      if (kind) counts[kind] = (counts[kind] || 0) + 1;
    });
    return counts;
  }
}
