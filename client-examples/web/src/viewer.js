// The strider web viewer: one humanoid walking live from a striderd stream (gait.stream over the
// WebSocket of the server that served the page), drawn with three.js as volumes, with discs where
// its feet touch the ground (the frames' contacts). The gait panel changes the walk with
// stream.update, and links to the gait report of the walk; a click places a goal the chosen hand
// reaches for, solved by ik.solve on each frame's pose. `window.strider` reports what the page has
// seen, for people and for tests.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

import { Connection, ServerError, serverUrl } from './connection.js';
import { GaitPanel, gaitSliders, refusalText } from './controls.js';
import { ContactMarkers, Figure } from './figure.js';
import { Skeleton, normalized } from './skeleton.js';
import { Trail } from './trail.js';

const params = new URLSearchParams(location.search);
const fps = Number(params.get('fps') || 60);
const trailSeconds = 3;
const reconnectDelayMs = 1000;

const status = {
  connected: false,
  humanoid: null,
  stream: null,
  frames: 0,
  gaps: 0,
  lastSeq: -1,
  updates: 0,
  ikSolves: 0,
  ik: null,
  errors: [],
  refusals: [], // what the page told the user of each refusal
  footStates: [], // the left foot's contacts as the frames report them, each new one once: "l_heel", "l_heel+l_ball", ...
  starts: [], // each stream started: {stream, startFrame, lastSeqBefore, firstSeq}
};
window.strider = status;

const element = (id) => document.getElementById(id);

class Viewer {
  constructor() {
    this.renderer = new THREE.WebGLRenderer({ canvas: element('scene'), antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f4);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, 10, 4);
    this.scene.add(sun);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 2000);
    this.orbit = new OrbitControls(this.camera, this.renderer.domElement);
    this.orbit.enableDamping = true;
    this.changes = [];
    this.baseGait = {};
    this.goal = null;
    this.ikInFlight = false;
    this.ikWaiting = null;
    window.addEventListener('resize', () => this.resize());
    this.resize();
    this.renderer.setAnimationLoop(() => {
      this.orbit.update();
      this.renderer.render(this.scene, this.camera);
    });
  }

  resize() {
    const canvas = this.renderer.domElement;
    this.renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
    this.camera.aspect = canvas.clientWidth / Math.max(1, canvas.clientHeight);
    this.camera.updateProjectionMatrix();
  }

  async connect() {
    this.connection = new Connection(serverUrl(location), {
      onEvent: (event) => this.onEvent(event),
      onClose: () => this.onClose(),
    });
    await this.connection.opened;
    status.connected = true;
    const info = await this.connection.request('server.info');
    const humanoid = params.get('humanoid') || info.humanoids[0];
    if (!this.skeleton) await this.build(humanoid);
    element('connection').textContent = `striderd ${info.version} · ${humanoid}`;
    await this.startStream(status.lastSeq + 1);
  }

  async build(humanoid) {
    const description = await this.connection.request('humanoid.describe', { humanoid });
    status.humanoid = humanoid;
    this.skeleton = new Skeleton(description);
    const height = this.skeleton.height;
    this.figure = new Figure(this.scene, this.skeleton, description.feet);
    this.contactMarkers = new ContactMarkers(this.scene, height);
    const capacity = Math.max(2, Math.round(trailSeconds * fps));
    this.trails = [
      ['HumanoidRoot', 0x2e8b57],
      ['l_ankle', 0x1f6fd1],
      ['r_ankle', 0xe07b00],
    ]
      .filter(([joint]) => this.skeleton.index.has(joint))
      .map(([joint, color]) => ({ joint: this.skeleton.index.get(joint), trail: new Trail(this.scene, capacity, color) }));
    this.ground = new THREE.Mesh(
      new THREE.PlaneGeometry(60 * height, 60 * height).rotateX(-Math.PI / 2),
      new THREE.MeshStandardMaterial({ map: this.groundTexture(60), roughness: 1 }),
    );
    this.groundCell = height;
    this.scene.add(this.ground);
    this.goalMarker = new THREE.Mesh(
      new THREE.SphereGeometry(0.04 * height, 16, 12),
      new THREE.MeshStandardMaterial({ color: 0xc0392b }),
    );
    this.goalMarker.visible = false;
    this.scene.add(this.goalMarker);
    this.camera.near = 0.01 * height;
    this.camera.far = 200 * height;
    this.camera.updateProjectionMatrix();
    this.camera.position.set(2.6 * height, 1.2 * height, 1.4 * height);
    this.orbit.target.set(0, 0.45 * height, 0);
    this.panel = new GaitPanel(element('gait'), gaitSliders(height), (gait) => this.changeGait(gait));
    this.setUpIkControls();
  }

  // Ground squares a body height wide: a texture, as thin lines drawn far past the camera are
  // not drawn alike by every WebGL implementation.
  groundTexture(cells) {
    const canvas = document.createElement('canvas');
    canvas.width = canvas.height = 64;
    const context = canvas.getContext('2d');
    context.fillStyle = '#dde3e8';
    context.fillRect(0, 0, 64, 64);
    context.fillStyle = '#9ba7b2';
    context.fillRect(0, 0, 64, 2);
    context.fillRect(0, 0, 2, 64);
    const texture = new THREE.CanvasTexture(canvas);
    texture.wrapS = texture.wrapT = THREE.RepeatWrapping;
    texture.repeat.set(cells, cells);
    texture.anisotropy = this.renderer.capabilities.getMaxAnisotropy();
    texture.colorSpace = THREE.SRGBColorSpace;
    return texture;
  }

  async startStream(startFrame) {
    const character = { humanoid: status.humanoid, gait: this.baseGait, changes: this.changes };
    const result = await this.connection.request('gait.stream', {
      characters: [character], fps, start_frame: startFrame, positions: true,
    });
    status.stream = result.stream;
    status.starts.push({ stream: result.stream, startFrame, lastSeqBefore: status.lastSeq, firstSeq: null });
    if (this.changes.length === 0) this.showGait(result.characters[0].gait);
  }

  // A gait the server resolved: on the sliders, and in the gait report's link.
  showGait(resolved) {
    this.panel.accept(resolved);
    const query = new URLSearchParams({ humanoid: status.humanoid });
    for (const name of ['velocity', 'step_width', 'pelvic_rotation', 'pelvic_tilt', 'lateral_displacement',
      'stance_knee_flexion', 'arm_swing']) {
      if (resolved[name] !== undefined) query.set(name, resolved[name]);
    }
    element('gait-report').href = `/gait-report?${query}`;
  }

  async restart() {
    if (status.stream !== null) await this.connection.request('stream.stop', { stream: status.stream });
    status.stream = null;
    this.baseGait = this.panel.gait();
    this.changes = [];
    status.lastSeq = -1;
    for (const { trail } of this.trails) trail.clear();
    await this.startStream(0);
    this.say('walk restarted');
  }

  async changeGait(gait) {
    try {
      const result = await this.connection.request('stream.update', { stream: status.stream, gait });
      for (const { time } of result.changes) this.changes.push({ time, gait });
      status.updates += 1;
      this.say(`gait changes at the next heel strike (frame ${result.next_frame} or after)`);
      // As the walk resolves it (formula 4.7 gives the step length of a speed, and the other way round).
      const sampled = await this.connection.request('gait.sample', { humanoid: status.humanoid, gait, to: 0, fps: 1 });
      this.showGait(sampled.gait);
    } catch (error) {
      this.panel.revert();
      if (!(error instanceof ServerError)) {
        this.report(error);
        return;
      }
      status.errors.push(error.message);
      const text = refusalText(error);
      status.refusals.push(text);
      this.say(text);
    }
  }

  onEvent(event) {
    if (event.stream !== status.stream) return;
    if (event.event === 'stream.closed') {
      this.say(`stream ended: ${event.reason}`);
      status.stream = null;
      return;
    }
    if (event.event !== 'frame') return;
    const started = status.starts[status.starts.length - 1];
    if (started.firstSeq === null) started.firstSeq = event.seq;
    if (status.lastSeq >= 0 && event.seq > status.lastSeq + 1) status.gaps += event.seq - status.lastSeq - 1;
    status.lastSeq = event.seq;
    status.frames += 1;
    const character = event.characters[0];
    if (character.contacts) {
      const left = character.contacts.down.filter((name) => name.startsWith('l_')).join('+') || 'swing';
      if (status.footStates[status.footStates.length - 1] !== left) status.footStates.push(left);
      if (status.footStates.length > 64) status.footStates.shift();
    }
    if (this.goal) this.solveIk(character);
    else this.show(character, null);
    element('frame-status').textContent = `frame ${event.seq} · ${event.time.toFixed(2)} s · gaps ${status.gaps}`;
  }

  onClose() {
    status.connected = false;
    status.stream = null;
    this.say('disconnected; reconnecting…');
    setTimeout(() => this.connect().catch((error) => this.report(error)), reconnectDelayMs);
  }

  // Draws a frame's pose, with the chain rotations an IK solve replaced.
  show(character, replaced) {
    this.skeleton.pose(character.root, character.rotations, replaced);
    this.figure.update();
    this.contactMarkers.update(character.contacts);
    const p = this.skeleton.positions;
    for (const { joint, trail } of this.trails) trail.add(p[3 * joint], p[3 * joint + 1], p[3 * joint + 2]);
    this.follow(p[0], p[2]);
    if (this.goal) this.goalMarker.position.fromArray(this.goalPosition(character));
  }

  // Keeps the camera's view of the walker and the ground under it as it walks.
  follow(x, z) {
    const moveX = x - this.orbit.target.x;
    const moveZ = z - this.orbit.target.z;
    this.orbit.target.x += moveX;
    this.orbit.target.z += moveZ;
    this.camera.position.x += moveX;
    this.camera.position.z += moveZ;
    const cell = this.groundCell;
    this.ground.position.set(Math.round(x / cell) * cell, 0, Math.round(z / cell) * cell);
  }

  setUpIkControls() {
    const select = element('chain');
    for (const chain of ['left_arm', 'right_arm']) {
      if (!this.skeleton.chains[chain]) continue;
      select.append(new Option(chain.replace('_', ' '), chain));
    }
    element('clear-goal').addEventListener('click', () => this.clearGoal());
    element('restart').addEventListener('click', () => this.restart().catch((error) => this.report(error)));
    const canvas = this.renderer.domElement;
    let down = null;
    canvas.addEventListener('pointerdown', (event) => {
      down = [event.clientX, event.clientY];
    });
    canvas.addEventListener('pointerup', (event) => {
      if (down && Math.hypot(event.clientX - down[0], event.clientY - down[1]) < 5) this.placeGoal(event);
      down = null;
    });
  }

  // A click's goal: where the ray through it meets the upright plane through the walker's pelvis
  // that faces the camera. With "moves with the walker" it is kept relative to the pelvis.
  placeGoal(event) {
    const canvas = this.renderer.domElement;
    const rect = canvas.getBoundingClientRect();
    const pointer = new THREE.Vector2(
      ((event.clientX - rect.left) / rect.width) * 2 - 1,
      -((event.clientY - rect.top) / rect.height) * 2 + 1,
    );
    const ray = new THREE.Raycaster();
    ray.setFromCamera(pointer, this.camera);
    const facing = new THREE.Vector3().subVectors(this.camera.position, this.orbit.target).setY(0).normalize();
    const pelvis = new THREE.Vector3(...this.skeleton.position(0));
    const hit = ray.ray.intersectPlane(new THREE.Plane().setFromNormalAndCoplanarPoint(facing, pelvis), new THREE.Vector3());
    if (!hit) return;
    this.goal = { point: hit.toArray(), pelvis: [pelvis.x, pelvis.z] };
    this.goalMarker.visible = true;
    this.goalMarker.position.copy(hit);
    this.say(`goal for the ${element('chain').value.replace('_', ' ')} at ${hit.toArray().map((v) => v.toFixed(2)).join(', ')}`);
  }

  clearGoal() {
    this.goal = null;
    this.goalMarker.visible = false;
    status.ik = null;
    element('ik-status').textContent = '';
  }

  // The goal in `world` for a frame: fixed, or carried along with the pelvis.
  goalPosition(character) {
    const [x, y, z] = this.goal.point;
    if (!element('follow').checked) return [x, y, z];
    const offsets = this.skeleton.offsets;
    const pelvisX = offsets[0] + character.root[0];
    const pelvisZ = offsets[2] + character.root[2];
    return [x - this.goal.pelvis[0] + pelvisX, y, z - this.goal.pelvis[1] + pelvisZ];
  }

  // Solves the hand for a frame and draws it; frames arriving meanwhile wait, the newest only.
  async solveIk(character) {
    if (this.ikInFlight) {
      this.ikWaiting = character;
      return;
    }
    this.ikInFlight = true;
    try {
      const rotations = {};
      this.skeleton.names.forEach((name, j) => {
        rotations[name] = normalized(character.rotations[j]);
      });
      const result = await this.connection.request('ik.solve', {
        humanoid: status.humanoid,
        chain: element('chain').value,
        goal: { kind: 'position', position: this.goalPosition(character) },
        pose: { root: character.root, rotations },
      });
      const solution = result.solution;
      status.ikSolves += 1;
      status.ik = { reached: solution.reached, residual: solution.residual, swivel: solution.swivel };
      const replaced = new Map(Object.entries(solution.rotations).map(([name, q]) => [this.skeleton.index.get(name), q]));
      if (this.goal) this.show(character, replaced);
      this.goalMarker.material.color.set(solution.reached ? 0x27ae60 : 0xc0392b);
      element('ik-status').textContent = solution.reached
        ? `reached · swivel ${(solution.swivel / (Math.PI / 180)).toFixed(1)}°`
        : `out of reach by ${solution.residual.toFixed(3)} units`;
    } catch (error) {
      // a dropped connection is onClose's to handle; the goal stays for the resumed walk
      if (error instanceof ServerError) {
        this.report(error);
        this.clearGoal();
      }
    } finally {
      this.ikInFlight = false;
      const waiting = this.ikWaiting;
      this.ikWaiting = null;
      if (waiting) {
        if (this.goal) this.solveIk(waiting);
        else this.show(waiting, null);
      }
    }
  }

  say(text) {
    element('message').textContent = text;
  }

  report(error) {
    status.errors.push(error.message);
    element('message').textContent = error.message;
  }
}

const viewer = new Viewer();
viewer.connect().catch((error) => viewer.report(error));
