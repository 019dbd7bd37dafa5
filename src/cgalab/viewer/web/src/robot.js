// A serial robot (the JSON of cgalab/viewer/robot.py) as three.js objects: its links as segments between
// consecutive joint origins and on to the tip, each joint's axis as a short arrow through its origin and the tip's
// frame as three coloured axes (x red, y green, z blue). One module for the robot page and the Jupyter widget.
// The poses come from the library (chain.frames, on the server or in Python): nothing here computes kinematics;
// the URDF's meshes (meshes.js, the page only) are posed by urdf-loader from the same joint values.
import * as THREE from "three";

// geometries and materials shared by every robot drawn (scaled per object), never disposed
const CYLINDER = new THREE.CylinderGeometry(1, 1, 1, 16);  // radius 1, height 1, along y
const SPHERE = new THREE.SphereGeometry(1, 16, 12);
const LINK = new THREE.MeshStandardMaterial({ color: 0xc8ccd4, roughness: 0.5, metalness: 0.2 });
const JOINT = new THREE.MeshStandardMaterial({ color: 0xff9a3c, roughness: 0.5 });
const DIM = new THREE.MeshStandardMaterial({ color: 0x55585e, roughness: 0.8, transparent: true, opacity: 0.4 });
const COLOURS = { axis: 0xffd24a, x: 0xff4040, y: 0x40d040, z: 0x4080ff };
const Y = new THREE.Vector3(0, 1, 0);
const vec = (v) => new THREE.Vector3(v[0], v[1], v[2]);

// A 4x4 matrix from the rows the library sends.
export const matrixOf = (rows) => new THREE.Matrix4().set(...rows.flat());

// Three arrows along a frame's axes, `length` long.
export function frameAxes(length) {
  const group = new THREE.Group();
  for (const [axis, colour] of [[[1, 0, 0], COLOURS.x], [[0, 1, 0], COLOURS.y], [[0, 0, 1], COLOURS.z]]) {
    group.add(new THREE.ArrowHelper(vec(axis), new THREE.Vector3(), length, colour, 0.25 * length, 0.12 * length));
  }
  return group;
}

function place(cylinder, a, b, radius) {
  const d = b.clone().sub(a);
  const length = d.length();
  cylinder.visible = length > 1e-9;
  if (!cylinder.visible) return;
  cylinder.position.copy(a).add(b).multiplyScalar(0.5);
  cylinder.quaternion.setFromUnitVectors(Y, d.divideScalar(length));
  cylinder.scale.set(radius, length, radius);
}

export class RobotDrawing {
  // `description`: the robot's joints and size (Robot.description / description in robot.py).
  constructor(description) {
    this.description = description;
    this.size = Math.max(description.reach, 0.05);
    this.root = new THREE.Group();  // in the view's frame, y up
    this.base = new THREE.Group();  // the robot's base frame, z up as in URDF
    this.base.rotation.x = -Math.PI / 2;
    this.root.add(this.base);
    this.skeleton = new THREE.Group();
    this.base.add(this.skeleton);
    const n = description.dof;
    this.links = Array.from({ length: n + 1 }, () => new THREE.Mesh(CYLINDER, LINK));
    this.joints = Array.from({ length: n }, () => {
      const sphere = new THREE.Mesh(SPHERE, JOINT);
      sphere.scale.setScalar(0.025 * this.size);
      return sphere;
    });
    const length = 0.16 * this.size;
    this.axes = Array.from({ length: n }, () => new THREE.ArrowHelper(Y, new THREE.Vector3(), length, COLOURS.axis,
      0.3 * length, 0.15 * length));
    this.tip = frameAxes(0.15 * this.size);
    this.tip.matrixAutoUpdate = false;
    this.skeleton.add(...this.links, ...this.joints, ...this.axes);
    this.base.add(this.tip);
    this.meshes = null;  // urdf-loader's robot, where meshes.js adds one
    this.pose = null;
    this.dimmed = false;
  }

  // Pose the drawing: `pose` as robot.py's pose() (points, axes, tip, q).
  update(pose) {
    const points = pose.points.map(vec);
    this.links.forEach((link, k) => place(link, points[k], points[k + 1], 0.012 * this.size));
    this.joints.forEach((sphere, k) => sphere.position.copy(points[k + 1]));
    const length = 0.16 * this.size;
    this.axes.forEach((arrow, k) => {
      const axis = vec(pose.axes[k]);
      arrow.setDirection(axis);
      arrow.position.copy(points[k + 1]).addScaledVector(axis, -length / 2);  // through the joint's origin
    });
    this.tip.matrix.copy(matrixOf(pose.tip));
    if (this.meshes) {
      this.meshes.setJointValues(Object.fromEntries(this.description.joints.map((j, k) => [j.name, pose.q[k]])));
    }
    this.pose = pose;
  }

  // Grey the robot out (`on`), or draw it in its colours again: the page's way of saying that the pose shown is
  // not the answer to what was asked (a branch that cannot take the target).
  dim(on) {
    this.dimmed = on;
    this.links.forEach((link) => { link.material = on ? DIM : LINK; });
    this.joints.forEach((sphere) => { sphere.material = on ? DIM : JOINT; });
    this.meshes?.traverse((object) => {
      if (!object.isMesh) return;
      object.userData.material ??= object.material;
      object.material = on ? DIM : object.userData.material;
    });
  }

  // A point of the drawing in the robot's base frame, as drawn: the world position of `object`.
  inBase(object) {
    this.root.updateMatrixWorld(true);
    return this.base.worldToLocal(new THREE.Vector3().setFromMatrixPosition(object.matrixWorld)).toArray();
  }

  // The drawn tip's origin in the base frame.
  tipPosition() { return this.inBase(this.tip); }
}
