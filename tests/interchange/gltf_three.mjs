// strider's glTF read by three.js as a web page would, under Node:
//   node gltf_three.mjs STRIDER MODELS_DIR
// Writes a walk with `strider walk --gltf`, parses the .glb with three's GLTFLoader, plays its
// animation with an AnimationMixer at each frame's time, and compares every joint's world position
// with the one `strider walk --json --positions` prints for the same frame: within 1e-4 of body
// height on every frame. Exits non-zero on the first failure. NODE_PATH names the node_modules
// holding three; ES modules do not search NODE_PATH, so three is imported by its path there.
import { bodyHeight, checker, exported, importInstalled, run } from './harness.mjs';

const [strider] = process.argv.slice(2);
const walk = ['walk', '--seconds', '2', '--fps', '30'];
const tolerance = 1e-4;  // of body height
const check = checker('gltf_three');

// The .glb of the walk, parsed by GLTFLoader.
function loadWalk(GLTFLoader) {
  const bytes = exported(strider, walk, '--gltf', 'walk.glb');
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

const THREE = await importInstalled('three/build/three.module.js');
const { GLTFLoader } = await importInstalled('three/examples/jsm/loaders/GLTFLoader.js');

const expected = JSON.parse(run(strider, [...walk, '--json', '--positions']));
const height = bodyHeight(strider);
const gltf = await loadWalk(GLTFLoader);

check(gltf.animations.length === 1 && gltf.animations[0].name === 'walk', 'one animation, "walk"');
const clip = gltf.animations[0];
check(clip.tracks.length === expected.joints.length + 1, `${clip.tracks.length} tracks: a rotation per joint and the root's translation`);
check(Math.abs(clip.duration - expected.frames.at(-1).time) < 1e-6, `the clip lasts ${clip.duration} s, as the walk`);
const joints = expected.joints.map((name) => gltf.scene.getObjectByName(name));
check(joints.every((joint) => joint !== undefined), `the scene has a node for each of the ${joints.length} joints`);

const mixer = new THREE.AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;  // the last frame at the clip's end, not the first of a repeat
let largest = 0;
let where = '';
for (const frame of expected.frames) {
  action.reset().play();
  mixer.setTime(frame.time);
  gltf.scene.updateMatrixWorld(true);
  joints.forEach((joint, index) => {
    const difference = joint.getWorldPosition(new THREE.Vector3()).distanceTo(new THREE.Vector3(...frame.positions[index]));
    if (difference > largest) [largest, where] = [difference, `${expected.joints[index]} at ${frame.time} s`];
  });
}
console.log(`largest difference ${largest.toExponential(3)} model units (${(largest / height).toExponential(3)} of body height ` +
            `${height}), ${where}; ${expected.frames.length} frames x ${joints.length} joints`);
check(largest <= tolerance * height, `every joint of every frame within ${tolerance} of body height of strider's FK`);
