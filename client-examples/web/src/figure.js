// The humanoid drawn as three.js meshes: a capsule-like bone from each joint to its parent and a
// ball at each joint, two instanced meshes updated in place every frame.
import * as THREE from 'three';

const up = new THREE.Vector3(0, 1, 0);

export class Figure {
  constructor(scene, skeleton) {
    this.skeleton = skeleton;
    this.bones = [];
    for (let j = 0; j < skeleton.count; ++j) {
      if (skeleton.parents[j] >= 0) this.bones.push(j);
    }
    const radius = 0.018 * skeleton.height;
    this.boneMesh = new THREE.InstancedMesh(
      new THREE.CylinderGeometry(1, 1, 1, 10),
      new THREE.MeshStandardMaterial({ color: 0xd9c7a7, roughness: 0.7 }),
      this.bones.length,
    );
    this.jointMesh = new THREE.InstancedMesh(
      new THREE.SphereGeometry(1.35 * radius, 12, 8),
      new THREE.MeshStandardMaterial({ color: 0x4a6fa5, roughness: 0.5 }),
      skeleton.count,
    );
    for (const mesh of [this.boneMesh, this.jointMesh]) {
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      mesh.castShadow = true;
      mesh.frustumCulled = false;
      scene.add(mesh);
    }
    this.radius = radius;
    this.matrix = new THREE.Matrix4();
    this.from = new THREE.Vector3();
    this.to = new THREE.Vector3();
    this.direction = new THREE.Vector3();
    this.turn = new THREE.Quaternion();
    this.scale = new THREE.Vector3();
    this.identity = new THREE.Quaternion();
  }

  // Places the meshes at the skeleton's last posed positions.
  update() {
    const p = this.skeleton.positions;
    this.bones.forEach((j, instance) => {
      const parent = this.skeleton.parents[j];
      this.from.set(p[3 * parent], p[3 * parent + 1], p[3 * parent + 2]);
      this.to.set(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
      this.direction.subVectors(this.to, this.from);
      const length = this.direction.length();
      if (length > 1e-9) this.turn.setFromUnitVectors(up, this.direction.divideScalar(length));
      this.scale.set(this.radius, length, this.radius);
      this.from.lerp(this.to, 0.5);
      this.boneMesh.setMatrixAt(instance, this.matrix.compose(this.from, this.turn, this.scale));
    });
    this.scale.set(1, 1, 1);
    for (let j = 0; j < this.skeleton.count; ++j) {
      this.from.set(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
      this.jointMesh.setMatrixAt(j, this.matrix.compose(this.from, this.identity, this.scale));
    }
    this.boneMesh.instanceMatrix.needsUpdate = true;
    this.jointMesh.instanceMatrix.needsUpdate = true;
  }
}
