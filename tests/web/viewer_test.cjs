// Drives the web viewer in headless Chromium (playwright-core, Debian's chromium):
//   node viewer_test.cjs STRIDERD WEB_ROOT SCREENSHOT
// Serves WEB_ROOT from a striderd on free ports. The page connects, frames arrive and animate a
// canvas that is not blank, gait sliders change the walk, a gait the server refuses is reported
// and changes nothing, a click places a hand goal that ik.solve answers on every frame, and when
// the server restarts the page resumes the walk at the next frame. Saves a screenshot; exits
// non-zero on the first failure.
const { spawn } = require('node:child_process');
const { chromium } = require('playwright-core');

const [striderd, webRoot, screenshotPath] = process.argv.slice(2);
const browserFlags = [
  '--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader',
];

function check(condition, what) {
  if (!condition) throw new Error(`viewer: ${what}`);
  console.log(`ok: ${what}`);
}

// Pixels of the canvas with colour (the figure, its paths, the goal), as opposed to the grey
// background and grid; and a digest to tell two renders apart.
function canvasColour() {
  const canvas = document.getElementById('scene');
  const copy = document.createElement('canvas');
  copy.width = canvas.width;
  copy.height = canvas.height;
  const context = copy.getContext('2d');
  context.drawImage(canvas, 0, 0);
  const { data } = context.getImageData(0, 0, copy.width, copy.height);
  let coloured = 0;
  let digest = 0;
  for (let i = 0; i < data.length; i += 4) {
    const r = data[i], g = data[i + 1], b = data[i + 2];
    if (Math.max(r, g, b) - Math.min(r, g, b) > 40) {
      coloured += 1;
      digest = (digest * 31 + i) % 1000000007;
    }
  }
  return { fraction: coloured / (copy.width * copy.height), digest };
}

async function setSlider(page, name, value) {
  await page.evaluate(([name, value]) => {
    const input = document.querySelector(`input[data-gait="${name}"]`);
    input.value = value;
    input.dispatchEvent(new Event('input'));
    input.dispatchEvent(new Event('change'));
  }, [name, value]);
}

// Starts striderd (on a free HTTP port, or on `httpPort`) and resolves once it listens.
function startStriderd(httpPort = 0) {
  const args = ['--port', '0', '--http-port', String(httpPort), '--log-level', 'error', '--web-root', webRoot];
  const server = spawn(striderd, args, { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let output = '';
    server.stdout.on('data', (data) => {
      output += data;
      const listening = /http=[^:]+:(\d+)/.exec(output);
      if (listening) resolve({ server, httpPort: Number(listening[1]) });
    });
    server.on('exit', (code) => reject(new Error(`striderd exited with ${code} before listening`)));
  });
}

function stopStriderd(server) {
  return new Promise((resolve) => {
    server.on('exit', resolve);
    server.kill('SIGTERM');
  });
}

async function main() {
  let { server, httpPort } = await startStriderd();
  const url = `http://127.0.0.1:${httpPort}/`;
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: browserFlags });
  const page = await browser.newPage({ viewport: { width: 1100, height: 700 } });
  const pageErrors = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  page.on('console', (message) => {
    if (message.type() === 'error') pageErrors.push(message.text());
  });
  try {
    await page.goto(url);
    await page.waitForFunction(() => window.strider && window.strider.frames >= 30, null, { timeout: 20000 });
    const first = await page.evaluate(() => ({ ...window.strider }));
    check(first.connected && first.stream !== null, `connected, streaming stream ${first.stream} of ${first.humanoid}`);
    check(first.lastSeq >= 29, `frames arrive (${first.frames} frames, last seq ${first.lastSeq})`);

    const before = await page.evaluate(canvasColour);
    check(before.fraction > 0.002, `the canvas is not blank (${(100 * before.fraction).toFixed(2)}% coloured pixels)`);
    await page.waitForTimeout(400);
    const after = await page.evaluate(canvasColour);
    check(after.digest !== before.digest, 'the figure moves between renders');

    const sliders = await page.evaluate(() => [...document.querySelectorAll('input[data-gait]')].map((input) => input.dataset.gait));
    for (const name of ['velocity', 'step_length', 'pelvic_rotation', 'pelvic_tilt', 'lateral_displacement']) {
      check(sliders.includes(name), `the gait panel has a ${name} slider`);
    }

    const speed = await page.evaluate(() => Number(document.querySelector('input[data-gait="velocity"]').value));
    await setSlider(page, 'velocity', (speed * 1.3).toFixed(2));
    await page.waitForFunction(() => window.strider.updates >= 1, null, { timeout: 5000 });
    check(true, `a speed change is taken by stream.update (${speed.toFixed(2)} -> ${(speed * 1.3).toFixed(2)} units/s)`);
    await setSlider(page, 'pelvic_rotation', '0.2');
    await page.waitForFunction(() => window.strider.updates >= 2, null, { timeout: 5000 });
    check(true, 'a pelvic rotation change is taken by stream.update');

    await setSlider(page, 'step_length', '0.8');
    await page.waitForFunction(() => window.strider.errors.length >= 1, null, { timeout: 5000 });
    const refused = await page.evaluate(() => ({
      error: window.strider.errors[0],
      updates: window.strider.updates,
      stepLength: Number(document.querySelector('input[data-gait="step_length"]').value),
      frames: window.strider.frames,
    }));
    check(/step_frequency/.test(refused.error), `a gait beyond the legs is refused: "${refused.error}"`);
    check(refused.updates === 2 && refused.stepLength > 0.8, 'the refused gait changes nothing: the slider is put back');
    await page.waitForFunction((frames) => window.strider.frames > frames + 10, refused.frames, { timeout: 5000 });
    check(true, 'frames keep arriving after the refusal');

    const box = await page.locator('#scene').boundingBox();
    await page.mouse.click(box.x + box.width * 0.5, box.y + box.height * 0.4);
    await page.waitForFunction(() => window.strider.ikSolves >= 10, null, { timeout: 10000 });
    const ik = await page.evaluate(() => window.strider.ik);
    check(typeof ik.reached === 'boolean' && Number.isFinite(ik.residual),
      `a click places a hand goal, solved every frame (reached ${ik.reached}, residual ${ik.residual.toFixed(3)})`);

    const beforeRestart = await page.evaluate(() => ({ ...window.strider }));
    await stopStriderd(server);
    await page.waitForFunction(() => !window.strider.connected, null, { timeout: 5000 });
    ({ server } = await startStriderd(httpPort));
    await page.waitForFunction((seq) => window.strider.connected && window.strider.lastSeq > seq + 30, beforeRestart.lastSeq,
      { timeout: 15000 });
    const resumed = await page.evaluate(() => window.strider.starts[window.strider.starts.length - 1]);
    check(resumed.lastSeqBefore >= beforeRestart.lastSeq && resumed.startFrame === resumed.lastSeqBefore + 1 &&
      resumed.firstSeq === resumed.startFrame,
      `after a server restart the walk resumes at the next frame (last frame ${resumed.lastSeqBefore}, then ${resumed.firstSeq})`);

    await page.screenshot({ path: screenshotPath });
    console.log(`screenshot: ${screenshotPath}`);
    const last = await page.evaluate(() => ({ ...window.strider }));
    check(pageErrors.length === 0, `no page errors${pageErrors.length ? `: ${pageErrors.join('; ')}` : ''}`);
    console.log(`frames ${last.frames}, gaps ${last.gaps}, ik solves ${last.ikSolves}`);
  } finally {
    await browser.close();
    server.kill('SIGTERM');
  }
}

main().catch((error) => {
  console.error(error.message);
  process.exit(1);
});
