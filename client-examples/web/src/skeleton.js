// A humanoid's skeleton as humanoid.describe gives it, and forward kinematics over a stream frame.
// Frames and units are the protocol's: the humanoid frame `world` (+Y up, +Z forward, +X the
// humanoid's left), model units, quaternions [w, x, y, z]; a joint's rotation is local to its
// parent, and every joint frame is parallel to `world` at rest.

export class Skeleton {
  constructor(description) {
    this.name = description.name;
    this.height = description.height;
    this.chains = description.chains;
    this.names = description.joints.map((joint) => joint.name);
    const index = new Map(this.names.map((name, i) => [name, i]));
    this.index = index;
    this.parents = description.joints.map((joint) => (joint.parent === null ? -1 : index.get(joint.parent)));
    const count = this.names.length;
    // Each joint's rest offset from its parent (the root's: its rest centre).
    this.offsets = new Float64Array(3 * count);
    description.joints.forEach((joint, i) => {
      const parent = this.parents[i];
      for (let axis = 0; axis < 3; ++axis) {
        const base = parent < 0 ? 0 : description.joints[parent].centre[axis];
        this.offsets[3 * i + axis] = joint.centre[axis] - base;
      }
    });
    this.positions = new Float64Array(3 * count);
    this.orientations = new Float64Array(4 * count);
  }

  get count() {
    return this.names.length;
  }

  // World positions and orientations for a root translation and local rotations (arrays in
  // skeleton order); `replaced`, when given, maps joint indices to rotations used instead.
  pose(root, rotations, replaced) {
    const p = this.positions;
    const q = this.orientations;
    for (let j = 0; j < this.count; ++j) {
      const local = (replaced && replaced.get(j)) || rotations[j];
      const parent = this.parents[j];
      if (parent < 0) {
        for (let axis = 0; axis < 3; ++axis) p[axis] = this.offsets[axis] + root[axis];
        q[0] = local[0];
        q[1] = local[1];
        q[2] = local[2];
        q[3] = local[3];
        continue;
      }
      rotateInto(q, 4 * parent, this.offsets, 3 * j, p, 3 * j);
      for (let axis = 0; axis < 3; ++axis) p[3 * j + axis] += p[3 * parent + axis];
      multiplyInto(q, 4 * parent, local, q, 4 * j);
    }
  }

  position(j) {
    return [this.positions[3 * j], this.positions[3 * j + 1], this.positions[3 * j + 2]];
  }
}

// out[o..o+3] = q[a..a+4] * r (Hamilton product, [w, x, y, z]).
function multiplyInto(q, a, r, out, o) {
  const w1 = q[a];
  const x1 = q[a + 1];
  const y1 = q[a + 2];
  const z1 = q[a + 3];
  const w2 = r[0];
  const x2 = r[1];
  const y2 = r[2];
  const z2 = r[3];
  out[o] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2;
  out[o + 1] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2;
  out[o + 2] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2;
  out[o + 3] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2;
}

// out[o..o+2] = q[a..a+4] rotating v[b..b+2].
function rotateInto(q, a, v, b, out, o) {
  const w = q[a];
  const x = q[a + 1];
  const y = q[a + 2];
  const z = q[a + 3];
  const vx = v[b];
  const vy = v[b + 1];
  const vz = v[b + 2];
  // v + 2w (u × v) + 2 u × (u × v), u the vector part
  const cx = y * vz - z * vy;
  const cy = z * vx - x * vz;
  const cz = x * vy - y * vx;
  out[o] = vx + 2 * (w * cx + y * cz - z * cy);
  out[o + 1] = vy + 2 * (w * cy + z * cx - x * cz);
  out[o + 2] = vz + 2 * (w * cz + x * cy - y * cx);
}

// A rotation to send in a request: frames carry 6 decimals, requests want unit within 1e-6.
export function normalized(q) {
  const length = Math.hypot(q[0], q[1], q[2], q[3]);
  return [q[0] / length, q[1] / length, q[2] / length, q[3] / length];
}
