// The humanoid drawn as volumes: each segment a capsule (a cylinder between two balls) from a joint
// to its parent, thick as its part of the body is, each foot a box from heel to toes on its ankle's
// frame, and a head over the skull base; instanced meshes updated in place every frame. Sizes are
// fractions of the body height; the feet's heel and ball come from humanoid.describe.
import * as THREE from 'three';

const up = new THREE.Vector3(0, 1, 0);

// Segment radii by the joint the segment ends at (H-Anim names, either side), of body height.
const radii = [
  [/^(l_|r_)knee$/, 0.05],
  [/^(l_|r_)ankle$|talocrural$/, 0.036],
  [/^(l_|r_)hip$/, 0.05],
  [/^(l_|r_)elbow$/, 0.03],
  [/^(l_|r_)(wrist|radiocarpal)$/, 0.024],
  [/^(l_|r_)shoulder$/, 0.035],
  [/sternoclavicular$|acromioclavicular$/, 0.028],
  [/^sacroiliac$|^vl5$|^vt6$|^vt1$/, 0.075],
  [/^vc4$/, 0.04],
  [/^skullbase$/, 0.035],
];
const defaultRadius = 0.02;
const headRadius = 0.06;
const footWidth = 0.05;
const toesBeyondBall = 0.025;  // the toes reach this far past the ball, of body height

function radiusOf(name) {
  for (const [pattern, radius] of radii) if (pattern.test(name)) return radius;
  return defaultRadius;
}

export class Figure {
  constructor(scene, skeleton, feet) {
    this.skeleton = skeleton;
    const height = skeleton.height;
    const footJoints = new Set(Object.values(feet).map((foot) => skeleton.index.get(foot.ankle)));
    // A foot's own joints (below its ankle) are drawn as the foot, not as bones.
    this.bones = [];
    for (let j = 0; j < skeleton.count; ++j) {
      const parent = skeleton.parents[j];
      if (parent >= 0 && !footJoints.has(parent)) this.bones.push({ joint: j, radius: radiusOf(skeleton.names[j]) * height });
    }
    const skin = new THREE.MeshStandardMaterial({ color: 0xd9c7a7, roughness: 0.7 });
    this.boneMesh = new THREE.InstancedMesh(new THREE.CylinderGeometry(1, 1, 1, 14), skin, this.bones.length);
    this.endMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 14, 10), skin, 2 * this.bones.length);
    this.feet = Object.values(feet).map((foot) => ({
      ankle: skeleton.index.get(foot.ankle),
      heel: new THREE.Vector3(...foot.heel),
      ball: new THREE.Vector3(...foot.ball),
    }));
    this.footMesh = new THREE.InstancedMesh(
      new THREE.BoxGeometry(1, 1, 1),
      new THREE.MeshStandardMaterial({ color: 0x4a6fa5, roughness: 0.6 }),
      Math.max(1, this.feet.length),
    );
    this.head = skeleton.index.get('skullbase');
    this.headMesh = new THREE.Mesh(new THREE.SphereGeometry(headRadius * height, 20, 14), skin);
    this.headMesh.visible = this.head !== undefined;
    for (const mesh of [this.boneMesh, this.endMesh, this.footMesh]) {
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      mesh.castShadow = true;
      mesh.frustumCulled = false;
      scene.add(mesh);
    }
    scene.add(this.headMesh);
    this.height = height;
    this.matrix = new THREE.Matrix4();
    this.from = new THREE.Vector3();
    this.to = new THREE.Vector3();
    this.direction = new THREE.Vector3();
    this.turn = new THREE.Quaternion();
    this.scale = new THREE.Vector3();
    this.identity = new THREE.Quaternion();
    this.heel = new THREE.Vector3();
    this.toe = new THREE.Vector3();
  }

  position(j, into) {
    const p = this.skeleton.positions;
    return into.set(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
  }

  orientation(j, into) {
    const q = this.skeleton.orientations;
    return into.set(q[4 * j + 1], q[4 * j + 2], q[4 * j + 3], q[4 * j]);  // three.js: x, y, z, w
  }

  // Places the meshes at the skeleton's last posed positions.
  update() {
    this.bones.forEach(({ joint, radius }, instance) => {
      this.position(this.skeleton.parents[joint], this.from);
      this.position(joint, this.to);
      this.scale.set(radius, radius, radius);
      this.endMesh.setMatrixAt(2 * instance, this.matrix.compose(this.from, this.identity, this.scale));
      this.endMesh.setMatrixAt(2 * instance + 1, this.matrix.compose(this.to, this.identity, this.scale));
      this.direction.subVectors(this.to, this.from);
      const length = this.direction.length();
      if (length > 1e-9) this.turn.setFromUnitVectors(up, this.direction.divideScalar(length));
      this.scale.set(radius, length, radius);
      this.from.lerp(this.to, 0.5);
      this.boneMesh.setMatrixAt(instance, this.matrix.compose(this.from, this.turn, this.scale));
    });
    this.feet.forEach((foot, instance) => {
      // A box along the sole, from the back of the heel to the toes, as tall as the ankle is high.
      this.orientation(foot.ankle, this.turn);
      const sole = foot.ball.clone().sub(foot.heel);
      const length = Math.hypot(sole.y, sole.z) + toesBeyondBall * this.height;
      const tall = Math.max(0.02 * this.height, -foot.heel.y);
      const centre = foot.heel.clone().add(new THREE.Vector3(0, 0.5 * tall, 0.5 * length));
      this.position(foot.ankle, this.from).add(centre.applyQuaternion(this.turn));
      this.scale.set(footWidth * this.height, tall, length);
      this.footMesh.setMatrixAt(instance, this.matrix.compose(this.from, this.turn, this.scale));
    });
    if (this.head !== undefined) {
      this.orientation(this.head, this.turn);
      this.position(this.head, this.headMesh.position).add(up.clone().multiplyScalar(headRadius * this.height).applyQuaternion(this.turn));
    }
    this.boneMesh.instanceMatrix.needsUpdate = true;
    this.endMesh.instanceMatrix.needsUpdate = true;
    this.footMesh.instanceMatrix.needsUpdate = true;
  }
}

// Where the feet touch the ground, from a frame's contacts: a disc under each heel and ball that
// is down (heel amber, ball blue), none under one in the air.
export class ContactMarkers {
  constructor(scene, height) {
    this.names = ['l_heel', 'l_ball', 'r_heel', 'r_ball'];
    this.discs = this.names.map((name) => {
      const disc = new THREE.Mesh(
        new THREE.CylinderGeometry(0.03 * height, 0.03 * height, 0.004 * height, 20),
        new THREE.MeshStandardMaterial({ color: name.endsWith('heel') ? 0xd98c1f : 0x3a6fc4 }),
      );
      disc.visible = false;
      scene.add(disc);
      return disc;
    });
  }

  update(contacts) {
    this.names.forEach((name, i) => {
      const disc = this.discs[i];
      disc.visible = Boolean(contacts) && contacts.down.includes(name);
      if (disc.visible) disc.position.set(contacts[name][0], 0.002 * disc.geometry.parameters.height, contacts[name][2]);
    });
  }
}
