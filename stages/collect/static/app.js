// DeFINE's task in the browser: the room, the fly, keyboard locomotion, the blocks, delayed feedback.
// Coordinates are DeFINE's (Unity): x right, z forward, yaw in degrees clockwise from +z seen from above.
// three.js is right-handed, so a DeFINE point (x, z) is drawn at three's (x, -z).
import * as THREE from './vendor/three.module.js';

const $ = (id) => document.getElementById(id);
const AXIS_SENSITIVITY = 3; // Unity's Input Manager defaults for keyboard axes
const AXIS_GRAVITY = 3;
const BODY_RADIUS = 0.3;
const EYE_HEIGHT = 1.6;

const state = {
  screen: 'loading', config: null, session: null, trials: [], index: 0, ppid: null,
  body: { x: 0, z: 0, yaw: 0, axisV: 0, axisH: 0 }, keys: new Set(), endPressed: false,
  frames: null, trialStart: 0, lastT: 0, appTime: 0, flies: [], continueAction: null, seq: 0,
  audio: null, soundOn: true,
};

// ---- keyboard ---------------------------------------------------------------------------------------
const KEYMAP = { ArrowUp: 'up', KeyW: 'up', ArrowDown: 'down', KeyS: 'down', ArrowLeft: 'left', KeyA: 'left',
  ArrowRight: 'right', KeyD: 'right' };
window.addEventListener('keydown', (ev) => {
  if (state.screen === 'consent' || state.screen === 'final') return; // the forms keep their keys
  if (ev.target instanceof HTMLInputElement || ev.target instanceof HTMLTextAreaElement) return;
  const k = KEYMAP[ev.code];
  if (k) { state.keys.add(k); ev.preventDefault(); return; }
  if (ev.code === 'KeyM') { state.soundOn = !state.soundOn; return; } // DeFINE's sound button
  if (ev.code === 'Space' || ev.code === 'Enter') {
    ev.preventDefault();
    if (ev.repeat) return;
    if (state.screen === 'trial') state.endPressed = true;
    else if ((state.screen === 'message' || state.screen === 'error') && state.continueAction) { const go = state.continueAction; state.continueAction = null; go(); }
  }
});
window.addEventListener('keyup', (ev) => { const k = KEYMAP[ev.code]; if (k) state.keys.delete(k); });
window.addEventListener('blur', () => state.keys.clear());

function keyAxis(plus, minus) { return (state.keys.has(plus) ? 1 : 0) - (state.keys.has(minus) ? 1 : 0); }

// Unity's keyboard axis: toward the key at `sensitivity`/s (snapping to 0 on reversal), back at `gravity`/s.
function stepAxis(axis, key, dt) {
  if (key === 0) return axis > 0 ? Math.max(0, axis - AXIS_GRAVITY * dt) : Math.min(0, axis + AXIS_GRAVITY * dt);
  if (axis * key < 0) axis = 0;
  return Math.max(-1, Math.min(1, axis + key * AXIS_SENSITIVITY * dt));
}

// DeFINE's KeyboardLocomotion: yaw += rotation_speed * h * dt; v = clip(speed * v_axis * max, +-max).
function stepBody(body, dt, walls) {
  const loco = state.config.locomotion;
  body.axisH = stepAxis(body.axisH, keyAxis('right', 'left'), dt);
  body.axisV = stepAxis(body.axisV, keyAxis('up', 'down'), dt);
  body.yaw = ((body.yaw + loco.rotation_speed * body.axisH * dt) % 360 + 360) % 360;
  const v = Math.max(-loco.max_forward_speed, Math.min(loco.max_forward_speed, loco.speed * body.axisV * loco.max_forward_speed));
  if (v === 0) return;
  const rad = body.yaw * Math.PI / 180;
  let nx = body.x + Math.sin(rad) * v * dt, nz = body.z + Math.cos(rad) * v * dt;
  if (walls) { // the body slides along the walls, BODY_RADIUS inside them
    const limX = state.config.room_size[0] / 2 - BODY_RADIUS, limZ = state.config.room_size[2] / 2 - BODY_RADIUS;
    nx = Math.max(-limX, Math.min(limX, nx)); nz = Math.max(-limZ, Math.min(limZ, nz));
  }
  body.x = nx; body.z = nz;
}

// ---- the fly: DeFINE's FlyController, one per active goal ----------------------------------------------
// x = g_x + (r + o) cos(s T), z = g_z + (r + o) sin(s T) at Unity time T, with the radial offset o and the
// height from the trial's walks (one value per fixed step from the trial's first frame). The server draws
// the walks from the seed ingest uses, so the stimulus track of the episode is this very fly. Until they
// arrive (a few milliseconds) the fly flies the nominal circle.
class Fly {
  constructor(goal, fly, radius) {
    this.goal = goal; this.radius = radius; this.speed = fly.fly_speed;
    this.midHeight = (fly.fly_min_height + fly.fly_max_height) / 2;
    this.walk = null;
  }
  setWalk(t0, dt, walk) { this.walk = { t0, dt, offset: walk.offset, height: walk.height }; }
  at(t) {
    let offset = 0, height = this.midHeight;
    const w = this.walk;
    if (w) {
      const k = Math.min(Math.floor(Math.max(t - w.t0, 0) / w.dt + 1e-9), w.offset.length - 1);
      offset = w.offset[k]; height = w.height[k];
    }
    const r = Math.max(this.radius + offset, 0);
    return { x: this.goal[0] + Math.cos(t * this.speed) * r, z: this.goal[1] + Math.sin(t * this.speed) * r, y: height };
  }
}

async function fetchWalks(spec, t0) {
  try {
    const walks = await post(`/api/sessions/${state.session}/trials/${spec.trial_num}/fly`, { t0 });
    if (state.trials[state.index] !== spec) return;
    walks.flies.forEach((walk, i) => state.flies[i] && state.flies[i].setWalk(walks.t0, walks.dt, walk));
  } catch (err) { /* the nominal circle stays; ingest then reconstructs a plausible walk, as for DeFINE */ }
}

// ---- the fly's buzz: spatial audio from each fly (DeFINE's "Sound On" column says whether it played) -----
function startAudio() {
  try {
    const ctx = new AudioContext();
    const master = ctx.createGain(); master.gain.value = 0; master.connect(ctx.destination);
    state.audio = { ctx, master, voices: [] };
  } catch (err) { state.audio = null; state.soundOn = false; }
}

function buzzVoice(audio) {
  const { ctx, master } = audio;
  const osc = ctx.createOscillator(); osc.type = 'sawtooth'; osc.frequency.value = 190 + Math.random() * 40;
  const wobble = ctx.createOscillator(); wobble.frequency.value = 23;
  const depth = ctx.createGain(); depth.gain.value = 12; wobble.connect(depth); depth.connect(osc.frequency);
  const filter = ctx.createBiquadFilter(); filter.type = 'bandpass'; filter.frequency.value = 600; filter.Q.value = 0.8;
  const panner = ctx.createPanner(); panner.panningModel = 'HRTF'; panner.distanceModel = 'inverse'; panner.refDistance = 0.5;
  osc.connect(filter); filter.connect(panner); panner.connect(master);
  osc.start(); wobble.start();
  return { osc, wobble, panner };
}

function setVoices(n) {
  const audio = state.audio;
  if (!audio) return;
  for (const v of audio.voices) { v.osc.stop(); v.wobble.stop(); v.panner.disconnect(); }
  audio.voices = Array.from({ length: n }, () => buzzVoice(audio));
}

function soundFrame(positions) {
  const audio = state.audio;
  if (!audio) return;
  const playing = state.soundOn && (state.screen === 'trial' || state.screen === 'message');
  audio.master.gain.value = playing ? 0.12 : 0;
  const b = state.body, rad = b.yaw * Math.PI / 180, l = audio.ctx.listener;
  if (l.positionX) {
    l.positionX.value = b.x; l.positionY.value = EYE_HEIGHT; l.positionZ.value = -b.z;
    l.forwardX.value = Math.sin(rad); l.forwardY.value = 0; l.forwardZ.value = -Math.cos(rad);
    l.upX.value = 0; l.upY.value = 1; l.upZ.value = 0;
  }
  positions.forEach((p, i) => {
    const v = audio.voices[i];
    if (v && v.panner.positionX) { v.panner.positionX.value = p.x; v.panner.positionY.value = p.y; v.panner.positionZ.value = -p.z; }
  });
}

// ---- the scene ----------------------------------------------------------------------------------------
let renderer, scene, camera, walls, goalMarkers = [], startPad, flyMeshes = [];

function checkerTexture(a, b, cells) {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 256;
  const g = canvas.getContext('2d');
  const s = 256 / cells;
  for (let i = 0; i < cells; i++) for (let j = 0; j < cells; j++) { g.fillStyle = (i + j) % 2 ? a : b; g.fillRect(i * s, j * s, s, s); }
  const tex = new THREE.CanvasTexture(canvas);
  tex.colorSpace = THREE.SRGBColorSpace;
  return tex;
}

function buildScene(cfg) {
  const [w, h, d] = cfg.room_size;
  renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  renderer.setSize(window.innerWidth, window.innerHeight);
  $('view').appendChild(renderer.domElement);
  scene = new THREE.Scene();
  scene.background = new THREE.Color(0x9fc6e8);
  camera = new THREE.PerspectiveCamera(70, window.innerWidth / window.innerHeight, 0.05, 200);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x606060, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.2); sun.position.set(3, 10, 4); scene.add(sun);
  const ground = new THREE.Mesh(new THREE.PlaneGeometry(200, 200), new THREE.MeshLambertMaterial({ color: 0x6f8f5a }));
  ground.rotation.x = -Math.PI / 2; ground.position.y = -0.01; scene.add(ground);
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(w, d), new THREE.MeshLambertMaterial({ map: checkerTexture('#c9b48f', '#b39b74', 10) }));
  floor.rotation.x = -Math.PI / 2; scene.add(floor);
  walls = new THREE.Group();
  const wallMat = new THREE.MeshLambertMaterial({ color: 0xe4e1da });
  for (const [x, z, rw, rd] of [[0, d / 2, w, 0.1], [0, -d / 2, w, 0.1], [w / 2, 0, 0.1, d], [-w / 2, 0, 0.1, d]]) {
    const m = new THREE.Mesh(new THREE.BoxGeometry(rw, h, rd), wallMat); m.position.set(x, h / 2, z); walls.add(m);
  }
  scene.add(walls);
  for (const [gx, gz] of cfg.goals) {
    const m = new THREE.Mesh(new THREE.CylinderGeometry(0.5, 0.5, 0.02, 32), new THREE.MeshLambertMaterial({ color: 0x2e9b4f }));
    m.position.set(gx, 0.01, -gz); scene.add(m); goalMarkers.push(m);
  }
  startPad = new THREE.Mesh(new THREE.BoxGeometry(0.6, 0.05, 0.6), new THREE.MeshLambertMaterial({ color: 0x3a6fb0 }));
  scene.add(startPad);
  window.addEventListener('resize', () => {
    renderer.setSize(window.innerWidth, window.innerHeight);
    camera.aspect = window.innerWidth / window.innerHeight; camera.updateProjectionMatrix();
  });
}

function makeFlyMesh() {
  const g = new THREE.Group();
  g.add(new THREE.Mesh(new THREE.SphereGeometry(0.07, 12, 8), new THREE.MeshLambertMaterial({ color: 0x151515 })));
  const wingMat = new THREE.MeshBasicMaterial({ color: 0xd8e4ee, transparent: true, opacity: 0.7, side: THREE.DoubleSide });
  for (const s of [-1, 1]) { const wing = new THREE.Mesh(new THREE.PlaneGeometry(0.1, 0.05), wingMat); wing.position.set(s * 0.08, 0.03, 0); g.add(wing); }
  scene.add(g);
  return g;
}

function placeCamera() {
  const b = state.body;
  camera.position.set(b.x, EYE_HEIGHT, -b.z);
  camera.rotation.set(0, -b.yaw * Math.PI / 180, 0, 'YXZ');
}

function setupTrialScene(spec) {
  const cfg = state.config;
  walls.visible = spec.walls;
  for (const m of goalMarkers) m.visible = spec.training;
  const useBlock = spec.training ? cfg.use_start_blocks_in_training : cfg.use_start_blocks_in_testing;
  startPad.visible = useBlock;
  startPad.position.set(spec.start[0], 0.025, -spec.start[1]);
  scene.fog = !spec.training && cfg.use_fog_in_test ? new THREE.Fog(0x9fc6e8, 2, 9) : null;
  const goals = spec.fly_goals === null ? cfg.goals : spec.fly_goals.map((i) => cfg.goals[i]);
  for (const m of flyMeshes) scene.remove(m);
  state.flies = goals.map((g) => new Fly(g, cfg.fly, spec.fly_radius));
  flyMeshes = state.flies.map(() => makeFlyMesh());
  setVoices(state.flies.length);
}

// ---- frames: one row per rendered frame, as DeFINE's tracker logs them ---------------------------------
function frame(ts) {
  const t = Math.round(ts * 10) / 10000; // Time.time in s, at most 4 decimals
  state.appTime = t;
  if (state.screen === 'trial') trialFrame(t);
  const positions = state.flies.map((fly) => fly.at(t));
  soundFrame(positions);
  state.flies.forEach((fly, i) => {
    const p = positions[i];
    flyMeshes[i].position.set(p.x, p.y, -p.z);
    flyMeshes[i].rotation.y = -t * fly.speed;
    flyMeshes[i].children[1].rotation.x = flyMeshes[i].children[2].rotation.x = Math.sin(t * 90) * 0.8;
  });
  if (renderer) { placeCamera(); renderer.render(scene, camera); }
  requestAnimationFrame(frame);
}

function soundPlaying() { return state.audio !== null && state.soundOn && state.audio.ctx.state === 'running'; }

function trialFrame(t) {
  const spec = state.trials[state.index];
  const f = state.frames;
  if (f === null) { // the trial's first frame: row 0 at the start pose
    state.frames = { t: [t], x: [state.body.x], z: [state.body.z], yaw: [state.body.yaw], sound: [soundPlaying()] };
    state.trialStart = state.lastT = t;
    fetchWalks(spec, t);
    return;
  }
  const dt = t - state.lastT;
  if (dt <= 0) return;
  state.lastT = t;
  stepBody(state.body, dt, spec.walls);
  const timeUp = t - state.trialStart >= state.config.trial_time;
  if (state.endPressed || timeUp) { // this frame's motion counts for the distance, it is not logged
    endTrial({ t, x: state.body.x, z: state.body.z, by: state.endPressed ? 'participant' : 'time_limit' });
    return;
  }
  f.t.push(t); f.x.push(state.body.x); f.z.push(state.body.z); f.yaw.push(state.body.yaw); f.sound.push(soundPlaying());
  const left = Math.max(0, state.config.trial_time - (t - state.trialStart));
  $('hud-time').textContent = `${Math.ceil(left)} s`;
}

// ---- screens --------------------------------------------------------------------------------------------
function show(id) {
  state.seq += 1; // every change of screen, for whoever waits on the page (the bots)
  for (const s of ['consent', 'message', 'final']) $(s).classList.toggle('hidden', s !== id);
  $('hud').classList.toggle('hidden', id !== null);
}

// A message screen: 'message' waits for Space; 'saving' waits for nothing; 'error' may offer a retry.
function message(title, html, onContinue, screen = 'message') {
  state.screen = onContinue && screen !== 'error' ? 'message' : screen;
  $('message-title').textContent = title;
  $('message-body').innerHTML = html;
  $('message-hint').classList.toggle('hidden', !onContinue);
  state.continueAction = onContinue;
  show('message');
}

function blockIntro(spec) {
  const n = state.trials.filter((s) => s.block_num === spec.block_num).length;
  if (spec.training) {
    message(`Training block: ${n} trials`, `<p>The goals are the green discs; a fly circles each of them.
      Walk to a goal with the arrow keys (or W A S D) and press <kbd>Space</kbd> when you stand on it.
      Be quick and accurate: your score counts both. You will see your scores after the block.</p>`, () => readyTrial());
  } else {
    const walls = spec.walls ? '' : ' The walls are gone.';
    message(`Test block: ${n} trials`, `<p>Now the goal is hidden.${walls} The fly circles it: watch the fly,
      walk to the centre of its circle and press <kbd>Space</kbd>. Scores are shown after the block.</p>`, () => readyTrial());
  }
}

function readyTrial() {
  const spec = state.trials[state.index];
  setupTrialScene(spec);
  state.body = { x: spec.start[0], z: spec.start[1], yaw: ((spec.start[2] % 360) + 360) % 360, axisV: 0, axisH: 0 };
  state.endPressed = false; state.frames = null; state.keys.clear();
  $('hud-trial').textContent = `${spec.training ? 'Training' : 'Test'} trial ${spec.trial_in_block}`;
  $('hud-time').textContent = '';
  show(null);
  state.screen = 'trial';
}

async function post(path, body) {
  const res = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const data = await res.json().catch(() => ({ error: `HTTP ${res.status}` }));
  if (!res.ok) throw new Error(data.error || `HTTP ${res.status}`);
  return data;
}

async function endTrial(end) {
  state.keys.clear();
  const spec = state.trials[state.index];
  message('Saving…', '<p>Saving the trial.</p>', null, 'saving');
  let reply;
  try {
    reply = await post(`/api/sessions/${state.session}/trials/${spec.trial_num}`, { ppid: state.ppid, frames: state.frames, end });
  } catch (err) {
    const retry = () => endTrial(end); // the same frames again (after a full disk is fixed, say)
    message('The trial could not be saved', `<p>${escapeHtml(err.message)}</p><p>Please tell the experimenter.
      Press <kbd>Space</kbd> to try again.</p>`, retry, 'error');
    $('message-hint').classList.add('hidden');
    return;
  }
  state.index += 1;
  if (reply.block) {
    showBlockScores(reply, () => (reply.session_complete ? finish(reply) : blockIntro(state.trials[state.index])));
  } else {
    message('Trial done', `<p>Next: ${spec.training ? 'training' : 'test'} trial ${spec.trial_in_block + 1}.</p>`, () => readyTrial());
  }
}

function scoreText(v) { return state.config.score.round_score ? String(Math.round(v)) : v.toFixed(1); }

function showBlockScores(reply, next) {
  const rows = reply.block.scores.map((s, i) => `<tr><td>${i + 1}</td><td>${scoreText(s)}</td></tr>`).join('');
  const total = reply.block.scores.reduce((a, b) => a + b, 0);
  message(`${reply.block.training ? 'Training' : 'Test'} block done`,
    `<table class="scores"><tr><th>trial</th><th>score</th></tr>${rows}<tr><th>total</th><th>${scoreText(total)}</th></tr></table>`, next);
}

async function finish(reply) {
  state.screen = 'final';
  state.flies = []; for (const m of flyMeshes) scene.remove(m); flyMeshes = []; setVoices(0);
  $('final-scores').innerHTML = `<p>Your total score: <strong>${scoreText(reply.total_score)}</strong></p>`;
  show('final');
  await refreshBoard();
}

async function refreshBoard(entries) {
  if (!entries) {
    const res = await fetch('/api/leaderboard');
    entries = (await res.json()).leaderboard || [];
  }
  $('board-title').classList.toggle('hidden', entries.length === 0);
  $('leaderboard').innerHTML = entries.map((e) => `<li>${escapeHtml(e.nickname)}: ${e.score}</li>`).join('');
}

function escapeHtml(text) {
  return String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
}

// ---- consent and participant details ------------------------------------------------------------------
const PREFER_NOT = 'prefer-not';
const formValue = (id) => ($(id).value === PREFER_NOT ? '' : $(id).value);

function fillForm(cfg) {
  // "Prefer not to say" is stored as "" (as DeFINE's form leaves a field empty); nothing is preselected.
  for (const [id, values] of [['gender', cfg.form.genders], ['degree', cfg.form.degrees]]) {
    const options = values.map((v) => `<option value="${v === '' ? PREFER_NOT : escapeHtml(v)}">${v === '' ? 'Prefer not to say' : escapeHtml(v)}</option>`);
    $(id).innerHTML = ['<option value="" disabled selected>Please choose</option>', ...options].join('');
  }
  $('ppid').value = cfg.ppid;
  if (cfg.consent) { // the lab's own information and consent text (miracle collect --consent FILE)
    const box = $('consent-text');
    box.replaceChildren(...cfg.consent.map((para) => { const p = document.createElement('p'); p.textContent = para; return p; }));
  }
}

$('details').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  if (!$('agree').checked) { $('form-error').textContent = 'Please tick the consent box to take part.'; return; }
  if (!state.audio) startAudio(); // browsers allow sound only after a click
  const body = {
    consent: true,
    ppid: $('ppid').value.trim(),
    details: { age: Number($('age').value), gender: formValue('gender'), degree: formValue('degree'), background: $('background').value },
    app_time: state.appTime,
  };
  try {
    const reply = await post('/api/sessions', body);
    state.session = reply.session; state.trials = reply.trials; state.index = 0; state.ppid = body.ppid;
  } catch (err) { $('form-error').textContent = err.message; return; }
  blockIntro(state.trials[0]);
});

$('nickname-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  try {
    const reply = await post(`/api/sessions/${state.session}/nickname`, { nickname: $('nickname').value.trim() });
    $('nickname-form').classList.add('hidden');
    await refreshBoard(reply.leaderboard);
  } catch (err) { $('final-scores').insertAdjacentHTML('beforeend', `<p class="error">${escapeHtml(err.message)}</p>`); }
});

// What is on the screen, for the browser bots (`miracle collect --bots N`): they read it and press keys.
window.miracle = {
  state: () => ({
    screen: state.screen, seq: state.seq, t: state.appTime, waiting: state.continueAction !== null, trial: state.trials[state.index] ?? null, index: state.index,
    x: state.body.x, z: state.body.z, yaw: state.body.yaw, axis_v: state.body.axisV, axis_h: state.body.axisH,
    flies: state.flies.map((f) => { const p = f.at(state.appTime); return [p.x, p.z]; }),
    goals: state.config ? state.config.goals : [], frames: state.frames ? state.frames.t.length : 0,
    keys: [...state.keys],
    ready: renderer !== undefined,
  }),
};

async function main() {
  const res = await fetch('/api/config');
  state.config = await res.json();
  fillForm(state.config);
  buildScene(state.config);
  state.body = { x: 0, z: -state.config.room_size[2] / 2 + 1, yaw: 0, axisV: 0, axisH: 0 };
  state.screen = 'consent';
  show('consent');
  requestAnimationFrame(frame);
}
main();
