// A joint's path over the last frames, drawn as a line: a ring buffer written twice over, so the
// newest `capacity` points are always one contiguous range of the geometry.
import * as THREE from 'three';

export class Trail {
  constructor(scene, capacity, color) {
    this.capacity = capacity;
    this.points = new Float32Array(2 * capacity * 3);
    this.count = 0;
    this.next = 0;
    this.geometry = new THREE.BufferGeometry();
    this.attribute = new THREE.BufferAttribute(this.points, 3);
    this.attribute.setUsage(THREE.DynamicDrawUsage);
    this.geometry.setAttribute('position', this.attribute);
    this.geometry.setDrawRange(0, 0);
    this.line = new THREE.Line(this.geometry, new THREE.LineBasicMaterial({ color }));
    this.line.frustumCulled = false;
    scene.add(this.line);
  }

  add(x, y, z) {
    for (let copy = 0; copy < 2; ++copy) {
      const slot = this.next + copy * this.capacity;
      this.points[3 * slot] = x;
      this.points[3 * slot + 1] = y;
      this.points[3 * slot + 2] = z;
    }
    this.next = (this.next + 1) % this.capacity;
    this.count = Math.min(this.count + 1, this.capacity);
    const first = this.count < this.capacity ? 0 : this.next;
    this.geometry.setDrawRange(first, this.count);
    this.attribute.needsUpdate = true;
  }

  clear() {
    this.count = 0;
    this.next = 0;
    this.geometry.setDrawRange(0, 0);
  }
}
