// strider's BVH read by three.js's BVHLoader, under Node:
//   node bvh_three.mjs STRIDER MODELS_DIR
// Writes a walk with `strider walk --bvh`, parses it with BVHLoader (which adds the root's OFFSET to
// its position channels), plays its clip with an AnimationMixer at each frame's time, and compares
// every joint's world position with the one `strider walk --json --positions` prints for the same
// frame: within 1e-4 of body height on every frame, so the feet are on the ground where strider
// puts them. End Sites must not be at their joints. Exits non-zero on the first failure.
import { bodyHeight, checker, exported, importInstalled, run } from './harness.mjs';

const [strider] = process.argv.slice(2);
const walk = ['walk', '--seconds', '2', '--fps', '30'];
const tolerance = 1e-4;  // of body height
const check = checker('bvh_three');

const THREE = await importInstalled('three/build/three.module.js');
const { BVHLoader } = await importInstalled('three/examples/jsm/loaders/BVHLoader.js');

const expected = JSON.parse(run(strider, [...walk, '--json', '--positions']));
const height = bodyHeight(strider);
const { skeleton, clip } = new BVHLoader().parse(exported(strider, walk, '--bvh', 'walk.bvh').toString('utf8'));

const figure = new THREE.Group();
figure.add(skeleton.bones[0]);
const joints = expected.joints.map((name) => skeleton.getBoneByName(name));
check(joints.every((joint) => joint !== undefined), `a bone for each of the ${joints.length} joints`);
const endSites = skeleton.bones.filter((bone) => bone.name === 'ENDSITE');
check(endSites.length > 0 && endSites.every((bone) => bone.position.length() > 0.03 * height),
      `${endSites.length} End Sites, each more than 0.03 of body height from its joint`);

const mixer = new THREE.AnimationMixer(figure);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;  // the last frame at the clip's end, not the first of a repeat
let largest = 0;
let where = '';
let lowest = Infinity;
for (const frame of expected.frames) {
  action.reset().play();
  mixer.setTime(frame.time);
  figure.updateMatrixWorld(true);
  joints.forEach((joint, index) => {
    const position = joint.getWorldPosition(new THREE.Vector3());
    lowest = Math.min(lowest, position.y);
    const difference = position.distanceTo(new THREE.Vector3(...frame.positions[index]));
    if (difference > largest) [largest, where] = [difference, `${expected.joints[index]} at ${frame.time} s`];
  });
}
console.log(`largest difference ${largest.toExponential(3)} model units (${(largest / height).toExponential(3)} of body height ` +
            `${height}), ${where}; ${expected.frames.length} frames x ${joints.length} joints; lowest joint at y = ${lowest}`);
check(largest <= tolerance * height, `every joint of every frame within ${tolerance} of body height of strider's FK`);
check(Math.abs(lowest) < 0.01 * height, 'the feet on the ground: the lowest joint within 0.01 of body height of y = 0');
