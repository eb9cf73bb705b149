// Drives the web viewer in headless Chromium (playwright-core, Debian's chromium):
//   node viewer_test.cjs STRIDERD WEB_ROOT SCREENSHOT
// Serves WEB_ROOT from a striderd on free ports. The page connects, frames arrive and animate a
// canvas that is not blank, the feet's contacts go heel, flat, ball, swing, gait sliders change the
// walk (the speed slider up to its end), a change the server refuses is told in words and changes
// nothing, the gait report the viewer links to opens with its charts, a click places a hand goal
// that ik.solve answers on every frame, and when the server restarts the page resumes the walk at
// the next frame. Saves screenshots of the viewer and the report; exits non-zero on the first
// failure.
const { spawn } = require('node:child_process');
const { chromium } = require('playwright-core');

const [striderd, webRoot, screenshotPath] = process.argv.slice(2);
const maxGaitChanges = 3;  // so that the test reaches the limit, a refusal a user can meet
// The longest any step may take, ms. Software WebGL on a loaded machine can fall behind 60 fps, and
// a request's reply then waits behind the frames queued before it: steps that take a fraction of a
// second on a quiet machine have taken over ten there.
const patience = 30000;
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

// A picture of the page for people to look at, not a check: headless Chromium on a loaded machine
// now and then answers "Unable to capture screenshot", so it tries three times, then says so.
async function saveScreenshot(page, path) {
  for (let attempt = 1; ; attempt += 1) {
    try {
      await page.screenshot({ path });
      console.log(`screenshot: ${path}`);
      return;
    } catch (error) {
      if (attempt === 3) {
        console.log(`screenshot not saved (${path}): ${error.message.split('\n')[0]}`);
        return;
      }
      await page.waitForTimeout(500);
    }
  }
}

// Starts striderd (on a free HTTP port, or on `httpPort`) and resolves once it listens.
function startStriderd(httpPort = 0) {
  const args = ['--port', '0', '--http-port', String(httpPort), '--log-level', 'error', '--web-root', webRoot,
    '--max-gait-changes', String(maxGaitChanges)];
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
  // While the test has the server stopped, the page's attempts to reconnect are refused, and
  // Chromium logs each: those are expected, any other error is not.
  let serverStopped = false;
  page.on('console', (message) => {
    const refused = serverStopped && /WebSocket connection to .* failed: .*ERR_CONNECTION_REFUSED/.test(message.text());
    if (message.type() === 'error' && !refused) pageErrors.push(message.text());
  });
  try {
    await page.goto(url);
    await page.waitForFunction(() => window.strider && window.strider.frames >= 30, null, { timeout: patience });
    const first = await page.evaluate(() => ({ ...window.strider }));
    check(first.connected && first.stream !== null, `connected, streaming stream ${first.stream} of ${first.humanoid}`);
    check(first.lastSeq >= 29, `frames arrive (${first.frames} frames, last seq ${first.lastSeq})`);

    const before = await page.evaluate(canvasColour);
    check(before.fraction > 0.002, `the canvas is not blank (${(100 * before.fraction).toFixed(2)}% coloured pixels)`);
    await page.waitForTimeout(400);
    const after = await page.evaluate(canvasColour);
    check(after.digest !== before.digest, 'the figure moves between renders');

    await page.waitForFunction(() => window.strider.footStates.length >= 5, null, { timeout: patience });
    const footStates = await page.evaluate(() => window.strider.footStates.join(' '));
    check(/l_heel l_heel\+l_ball l_ball swing/.test(footStates),
      `the frames' contacts roll the left foot heel, flat, ball, swing (${footStates})`);

    const sliders = await page.evaluate(() => [...document.querySelectorAll('input[data-gait]')].map((input) => input.dataset.gait));
    for (const name of ['velocity', 'step_length', 'step_width', 'pelvic_rotation', 'pelvic_tilt', 'lateral_displacement']) {
      check(sliders.includes(name), `the gait panel has a ${name} slider`);
    }
    const sliderValue = (name) => page.evaluate((n) => Number(document.querySelector(`input[data-gait="${n}"]`).value), name);

    // The speed slider's whole range walks: its end is the fastest walk (182 steps/min), and the
    // step length moves with the speed.
    const stepBefore = await sliderValue('step_length');
    const fastest = await page.evaluate(() => document.querySelector('input[data-gait="velocity"]').max);
    await setSlider(page, 'velocity', fastest);
    await page.waitForFunction((step) => window.strider.updates >= 1 &&
      Number(document.querySelector('input[data-gait="step_length"]').value) > step * 1.2, stepBefore, { timeout: patience });
    const stepAfter = await sliderValue('step_length');
    check(true, `the top of the speed slider (${Number(fastest).toFixed(2)} units/s) walks, its step length ${stepBefore.toFixed(2)} -> ${stepAfter.toFixed(2)}`);
    await setSlider(page, 'pelvic_rotation', '0.2');
    await page.waitForFunction(() => window.strider.updates >= 2, null, { timeout: patience });
    check(true, 'a pelvic rotation change is taken by stream.update');
    await setSlider(page, 'step_width', '0.3');
    await page.waitForFunction(() => window.strider.updates >= 3, null, { timeout: patience });
    check(true, 'a step width change is taken by stream.update');

    const stepLength = await sliderValue('step_length');
    await setSlider(page, 'step_length', (0.7 * stepLength).toFixed(2));
    await page.waitForFunction(() => window.strider.refusals.length >= 1, null, { timeout: patience });
    const refused = await page.evaluate(() => ({
      told: window.strider.refusals[0],
      shown: document.getElementById('message').textContent,
      updates: window.strider.updates,
      stepLength: Number(document.querySelector('input[data-gait="step_length"]').value),
      frames: window.strider.frames,
    }));
    check(/Restart the walk/.test(refused.told) && refused.shown === refused.told,
      `a change past the walk's limit is told in words: "${refused.told}"`);
    check(refused.updates === 3 && Math.abs(refused.stepLength - stepLength) < 1e-9, 'the refused change changes nothing: the slider is put back');
    await page.waitForFunction((frames) => window.strider.frames > frames + 10, refused.frames, { timeout: patience });
    check(true, 'frames keep arriving after the refusal');
    await page.click('#restart');
    await page.waitForFunction(() => document.getElementById('message').textContent === 'walk restarted', null, { timeout: patience });
    await setSlider(page, 'stance_knee_flexion', '0.3');
    await page.waitForFunction(() => window.strider.updates >= 4, null, { timeout: patience });
    check(true, 'after "Restart walk" the gait changes again');

    // The gait report of the walk, from the viewer's link: its charts and figures.
    const reportUrl = await page.evaluate(() => document.getElementById('gait-report').href);
    const report = await browser.newPage({ viewport: { width: 1000, height: 1800 } });
    const response = await report.goto(reportUrl);
    check(response.status() === 200, `the viewer's gait report link opens (${reportUrl})`);
    const drawn = await report.evaluate(() => ({
      charts: [...document.querySelectorAll('svg.chart')].map((svg) => svg.id),
      series: document.querySelectorAll('#knee polyline.series').length,
      contacts: document.querySelectorAll('#contacts rect.contact').length,
      figures: document.querySelectorAll('#figures tbody tr').length,
      knee: [...document.querySelectorAll('#figures td')].some((cell) => cell.textContent === 'knee flexion against normal'),
    }));
    check(['hip', 'knee', 'ankle', 'contacts', 'pelvis'].every((id) => drawn.charts.includes(id)),
      `the report draws its charts (${drawn.charts.join(', ')})`);
    check(drawn.series === 3 && drawn.contacts >= 6 && drawn.figures >= 15 && drawn.knee,
      `the knee chart has both legs and the normal gait, the contact diagram its bars, the table ${drawn.figures} figures`);
    await saveScreenshot(report, screenshotPath.replace(/\.png$/, '-gait-report.png'));
    await report.close();

    const box = await page.locator('#scene').boundingBox();
    await page.mouse.click(box.x + box.width * 0.5, box.y + box.height * 0.4);
    await page.waitForFunction(() => window.strider.ikSolves >= 10, null, { timeout: patience });
    const ik = await page.evaluate(() => window.strider.ik);
    check(typeof ik.reached === 'boolean' && Number.isFinite(ik.residual),
      `a click places a hand goal, solved every frame (reached ${ik.reached}, residual ${ik.residual.toFixed(3)})`);

    const beforeRestart = await page.evaluate(() => ({ ...window.strider }));
    serverStopped = true;
    await stopStriderd(server);
    await page.waitForFunction(() => !window.strider.connected, null, { timeout: patience });
    ({ server } = await startStriderd(httpPort));
    // The stream of the new connection, once 30 of its frames have arrived. (A server that is slow to
    // stop, as a sanitized one is, sends frames of the old stream past any count the test could take.)
    await page.waitForFunction((starts) => {
      const status = window.strider;
      const last = status.starts[status.starts.length - 1];
      return status.connected && status.starts.length > starts && last.firstSeq !== null && status.lastSeq >= last.firstSeq + 30;
    }, beforeRestart.starts.length, { timeout: patience });
    serverStopped = false;
    const resumed = await page.evaluate(() => window.strider.starts[window.strider.starts.length - 1]);
    check(resumed.lastSeqBefore >= beforeRestart.lastSeq && resumed.startFrame === resumed.lastSeqBefore + 1 &&
      resumed.firstSeq === resumed.startFrame,
      `after a server restart the walk resumes at the next frame (last frame ${resumed.lastSeqBefore}, then ${resumed.firstSeq})`);

    await saveScreenshot(page, screenshotPath);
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
