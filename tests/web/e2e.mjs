// End-to-end test of the web app in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core; no browser is downloaded).
//
//   node tests/web/e2e.mjs --bin build/bin/mannequin --web build/web \
//        --model models/interpreter.pt --artifacts build/test-artifacts/web \
//        [--readme-screenshot docs/images/app.png] [--url http://127.0.0.1:8080/]
//
// Starts `mannequin serve` on a free port (unless --url names a running
// server; then the server-down checks are skipped), and does what a person
// would: draws a cylinder-person figure with a raised arm stroke by stroke
// with pointer events (mouse, pen with pressure, touch), waits for the
// mannequin to take the pose, drags the hand's IK handle, undoes and redoes,
// turns a body part with a click, mirrors, exports GLB (validated with the
// Khronos glTF validator), BVH, pose JSON, PNG and SVG, saves and reopens the
// session, reloads the page, stops the server and checks the banner, and
// looks at the page on a tablet held upright. Screenshots go to --artifacts.
// Prints one line per check and "N passed, M failed"; exits 1 on a failure.
import { readFileSync, writeFileSync, copyFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

import { figureStrokes } from './figure.mjs';
import * as harness from './harness.mjs';
import { check, dist, drawWithMouse, drawWithPen, drawWithTouch, hook, sleep, waitFor } from './harness.mjs';

// ---- arguments -----------------------------------------------------------
const args = harness.parseArgs();
const { bin, webDir, model, artifacts, chromiumPath } = harness.commonOptions(args, 'build/test-artifacts/web');
if (!args.url && (!bin || !webDir)) {
  console.error('usage: node e2e.mjs --bin BIN --web DIR [--model FILE] [--artifacts DIR] [--url URL]');
  process.exit(2);
}

const requireTools = createRequire(path.join(harness.root, 'tools/node/package.json'));
const validator = requireTools('gltf-validator');

const fmt = (v) => `[${v.map((x) => x.toFixed(3)).join(', ')}]`;
const server = new harness.MannequinServer({ bin, model, webDir });

// ---- the page ------------------------------------------------------------
async function download(page, clickTestId, saveAs) {
  const [dl] = await Promise.all([
    page.waitForEvent('download', { timeout: 20_000 }),
    page.click(`[data-testid="${clickTestId}"]`),
  ]);
  const file = path.join(artifacts, saveAs);
  await dl.saveAs(file);
  return { file, suggested: dl.suggestedFilename() };
}

async function openExportMenu(page) {
  if (!(await page.isVisible('[data-testid="export-menu"]'))) await page.click('[data-testid="btn-export"]');
}

function glbJson(bytes) {
  const length = bytes.readUInt32LE(12);
  return JSON.parse(bytes.subarray(20, 20 + length).toString('utf8'));
}

/** Pixel colour of the sketch canvas at a client point. */
async function sketchPixel(page, x, y) {
  return page.evaluate(
    ([cx, cy]) => {
      const canvas = document.querySelector('[data-testid="sketch-canvas"]');
      const r = canvas.getBoundingClientRect();
      const sx = Math.round(((cx - r.left) * canvas.width) / r.width);
      const sy = Math.round(((cy - r.top) * canvas.height) / r.height);
      return Array.from(canvas.getContext('2d').getImageData(sx, sy, 1, 1).data);
    },
    [x, y],
  );
}

function hexRgb(hex) {
  return [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
}

// ---- the test ------------------------------------------------------------
async function main() {
  const port = args.url ? null : await harness.freePort();
  const url = args.url ?? (await server.start(port));
  check(true, `server listening at ${url}`);

  const browser = await harness.launchChromium(chromiumPath);
  const pageErrors = [];
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    const { page, ready } = await harness.openApp(context, url, pageErrors, /Failed to load resource/);
    if (!ready) return;

    for (const id of [
      'sketch-canvas',
      'viewport',
      'btn-undo',
      'btn-redo',
      'btn-clear',
      'btn-eraser',
      'btn-mirror',
      'btn-reset',
      'btn-export',
    ]) {
      check(await page.isVisible(`[data-testid="${id}"]`), `${id} is visible at 1280x800`);
    }
    check(
      (await page.$eval('[data-testid="sketch-canvas"]', (c) => getComputedStyle(c).touchAction)) === 'none',
      'the sketch canvas has touch-action: none',
    );

    const tLeft = await hook(page, () => window.__mannequin.tPoseJointWorld('left_wrist'));
    const tRight = await hook(page, () => window.__mannequin.tPoseJointWorld('right_wrist'));
    const startLeft = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
    check(dist(tLeft, startLeft) < 1e-3, 'a fresh page shows the T-pose', `left wrist ${fmt(startLeft)}`);
    const low0 = await hook(page, () => window.__mannequin.lowestPoint());
    check(Math.abs(low0) < 2e-3, 'the T-pose stands on the floor', `lowest point ${low0.toFixed(4)} m`);

    // -- draw the figure, stroke by stroke --
    // Each stroke is placed on the paper as it is on screen at that moment.
    const strokes = await harness.strokesOnPaper(page);
    for (let i = 0; i < strokes.length; i++) {
      const stroke = (await harness.strokesOnPaper(page))[i];
      if (i < 3)
        await drawWithPen(page, stroke); // the head with a pen
      else await drawWithMouse(page, stroke);
      await sleep(i % 6 === 5 ? 400 : 40); // now and then a pause long enough to be read
    }
    const count = await hook(page, () => window.__mannequin.strokeCount());
    check(count === strokes.length, 'every stroke drawn is in the sketch', `${count} of ${strokes.length}`);

    // -- the mannequin takes the pose --
    await waitFor(
      page,
      (n) =>
        window.__mannequin.reading()?.parts.length === n &&
        !document.querySelector('[data-testid="status"]').classList.contains('busy'),
      strokes.length,
      30_000,
      'the whole sketch is read',
    );
    const interpretations = await hook(page, () => window.__mannequin.interpretCount);
    check(interpretations >= 1, 'the sketch was interpreted', `${interpretations} answers applied`);
    const reading = await hook(page, () => window.__mannequin.reading());
    const parts = reading?.parts ?? [];
    const known = parts.filter((p) => p !== 'unknown').length;
    check(known >= 0.7 * strokes.length, 'most strokes are read as a body part', `${known} of ${parts.length}`);
    check(parts[0] === 'head', 'the first stroke (the head ellipse) is read as the head', parts[0]);
    const armParts = parts.slice(6, 20);
    check(
      armParts.includes('left_upper_arm') || armParts.includes('left_forearm'),
      "the raised arm's strokes are read as the left arm",
      armParts.join(' '),
    );
    check(
      Object.keys(reading?.joints ?? {}).length === 24,
      'the overlay has all 24 joints',
      String(Object.keys(reading?.joints ?? {}).length),
    );

    // what a user sees: the head stroke drawn in the head colour
    const headColour = hexRgb('#8c564b');
    let headPixels = 0;
    const head = strokes[0];
    for (let k = 0; k < 12; k++) {
      const [x, y] = head[Math.floor((k * head.length) / 12)];
      const px = await sketchPixel(page, x, y);
      if (px[3] > 200 && px.slice(0, 3).every((v, c) => Math.abs(v - headColour[c]) < 45)) headPixels++;
    }
    check(headPixels >= 8, 'the head stroke is drawn in the head colour on the sketch', `${headPixels} of 12 samples`);

    const left = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
    const right = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    const headJoint = await hook(page, () => window.__mannequin.jointWorld('head'));
    const rightShoulder = await hook(page, () => window.__mannequin.jointWorld('right_shoulder'));
    check(
      dist(left, tLeft) > 0.25 && dist(right, tRight) > 0.25,
      'both wrists left their T-pose positions',
      `left ${fmt(left)}, right ${fmt(right)}`,
    );
    check(
      left[1] > headJoint[1],
      'the raised (left) hand is above the head',
      `wrist y ${left[1].toFixed(2)}, head y ${headJoint[1].toFixed(2)}`,
    );
    check(
      right[1] < rightShoulder[1] - 0.2,
      'the other hand hangs below the shoulder',
      `wrist y ${right[1].toFixed(2)}, shoulder y ${rightShoulder[1].toFixed(2)}`,
    );
    check(
      await hook(page, () => window.__mannequin.withinLimits(1e-6)),
      'the interpreted pose is within the joint limits',
    );
    const low1 = await hook(page, () => window.__mannequin.lowestPoint());
    check(Math.abs(low1) < 3e-3, 'the posed mannequin stands on the floor', `lowest point ${low1.toFixed(4)} m`);
    const status = await page.textContent('[data-testid="status"]');
    check(/Read \d+ strokes/.test(status), 'the status line says the sketch was read', status.trim());
    await page.screenshot({ path: path.join(artifacts, '01-sketch-posed.png') });
    if (args['readme-screenshot'])
      copyFileSync(path.join(artifacts, '01-sketch-posed.png'), path.resolve(args['readme-screenshot']));

    // -- IK: drag the hanging hand out and up --
    const before = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    const anklesBefore = await hook(page, () =>
      ['left_ankle', 'right_ankle'].map((j) => window.__mannequin.jointWorld(j)),
    );
    const pins = await hook(page, () => window.__mannequin.pins());
    check(
      pins.includes('left_ankle') && pins.includes('right_ankle'),
      'the feet are pinned by default',
      pins.join(' '),
    );
    const h = await hook(page, () => window.__mannequin.handleScreen('right_wrist'));
    const target = [h[0] - 70, h[1] - 110];
    await harness.dragMouse(page, h, target, 24);
    const after = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    const onScreen = await hook(page, () => window.__mannequin.jointScreen('right_wrist'));
    const startGap = dist(h, target);
    const endGap = dist(onScreen, target);
    check(
      endGap < 0.25 * startGap,
      'the dragged hand follows the pointer',
      `${startGap.toFixed(0)} px -> ${endGap.toFixed(0)} px from the pointer`,
    );
    check(after[1] > before[1] + 0.1, 'the hand moved up', `${fmt(before)} -> ${fmt(after)}`);
    check(await hook(page, () => window.__mannequin.withinLimits(1e-6)), 'the dragged pose is within the joint limits');
    const anklesAfter = await hook(page, () =>
      ['left_ankle', 'right_ankle'].map((j) => window.__mannequin.jointWorld(j)),
    );
    const ankleMove = Math.max(dist(anklesBefore[0], anklesAfter[0]), dist(anklesBefore[1], anklesAfter[1]));
    check(ankleMove < 2e-3, 'the pinned feet stay put', `moved ${(ankleMove * 1000).toFixed(2)} mm`);
    check(
      (await hook(page, () => window.__mannequin.history().label)) === 'move right_wrist',
      'the drag is one undo step',
    );
    await page.screenshot({ path: path.join(artifacts, '02-ik-drag.png') });

    // -- undo / redo (buttons and keys) --
    await page.click('[data-testid="btn-undo"]');
    const undone = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    check(
      dist(undone, before) < 1e-4,
      'undo puts the hand back',
      `${(dist(undone, before) * 1000).toFixed(2)} mm from where it was`,
    );
    await page.keyboard.press('Control+Shift+Z');
    const redone = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    check(dist(redone, after) < 1e-4, 'Ctrl+Shift+Z redoes the drag');
    await page.keyboard.press('Control+Z');
    check(
      dist(await hook(page, () => window.__mannequin.jointWorld('right_wrist')), before) < 1e-4,
      'Ctrl+Z undoes it again',
    );
    await page.keyboard.press('Control+Y');
    check(dist(await hook(page, () => window.__mannequin.jointWorld('right_wrist')), after) < 1e-4, 'Ctrl+Y redoes it');

    // undo reaches the sketch: the last stroke goes, with the pose it produced
    const strokesNow = await hook(page, () => window.__mannequin.strokeCount());
    await page.click('[data-testid="btn-undo"]');
    await page.click('[data-testid="btn-undo"]');
    check(
      (await hook(page, () => window.__mannequin.strokeCount())) === strokesNow - 1,
      'undo takes back the last stroke too',
    );
    await page.click('[data-testid="btn-redo"]');
    await page.click('[data-testid="btn-redo"]');
    check(
      dist(await hook(page, () => window.__mannequin.jointWorld('right_wrist')), after) < 1e-4,
      'redo brings back stroke and drag',
    );

    // -- FK: click the raised forearm, the rotation rings appear on the elbow --
    const leftNowBeforeTurn = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
    const elbow = await hook(page, () => window.__mannequin.jointScreen('left_elbow'));
    const wrist = await hook(page, () => window.__mannequin.jointScreen('left_wrist'));
    const mid = [0.5 * (elbow[0] + wrist[0]), 0.5 * (elbow[1] + wrist[1])];
    await page.mouse.click(mid[0], mid[1]);
    const selected = await hook(page, () => window.__mannequin.selectedJoint());
    check(selected === 'left_elbow', 'clicking the forearm selects the elbow for turning', String(selected));
    check(await page.isVisible('[data-testid="selection"]'), 'the page says which part is being turned');
    await page.keyboard.press('Escape');
    check((await hook(page, () => window.__mannequin.selectedJoint())) === null, 'Esc puts the rings away');

    // turn the raised upper arm with the gizmo's view ring, far past its limits
    const shoulder = await hook(page, () => window.__mannequin.jointScreen('left_shoulder'));
    const upper = [0.5 * (shoulder[0] + elbow[0]), 0.5 * (shoulder[1] + elbow[1])];
    await page.mouse.click(upper[0], upper[1]);
    check(
      (await hook(page, () => window.__mannequin.selectedJoint())) === 'left_shoulder',
      'clicking the upper arm selects the shoulder',
    );
    const centre = await hook(page, () => window.__mannequin.jointScreen('left_shoulder'));
    let ring = null;
    for (let r = 10; r < 260 && !ring; r += 3) {
      for (const [dx, dy] of [
        [0, 1],
        [1, 0],
        [-1, 0],
        [0, -1],
      ]) {
        const p = [centre[0] + dx * r, centre[1] + dy * r];
        await page.mouse.move(p[0], p[1]);
        if ((await hook(page, () => window.__mannequin.gizmoAxis())) === 'E') {
          ring = { p, dx, dy, r };
          break;
        }
      }
    }
    if (check(!!ring, "the gizmo's view ring is under the pointer somewhere around the shoulder")) {
      const poseBefore = await hook(page, () => window.__mannequin.pose());
      await page.mouse.down();
      // sweep 200 degrees around the joint
      const a0 = Math.atan2(ring.dy, ring.dx);
      for (let k = 1; k <= 40; k++) {
        const a = a0 + (k / 40) * ((200 * Math.PI) / 180);
        await page.mouse.move(centre[0] + ring.r * Math.cos(a), centre[1] + ring.r * Math.sin(a));
      }
      await page.mouse.up();
      const poseAfter = await hook(page, () => window.__mannequin.pose());
      const turned = Math.max(
        ...[0, 1, 2].map((k) => Math.abs(poseAfter.body_pose[3 * 15 + k] - poseBefore.body_pose[3 * 15 + k])),
      );
      check(turned > 0.05, 'dragging the ring turns the shoulder', `axis-angle change ${turned.toFixed(2)} rad`);
      check(
        await hook(page, () => window.__mannequin.withinLimits(1e-6)),
        'the turned pose is clamped to the joint limits',
      );
      check((await hook(page, () => window.__mannequin.history().label)) === 'turn', 'the turn is one undo step');
      check(
        await hook(page, () => Math.abs(window.__mannequin.lowestPoint()) < 3e-3),
        'the mannequin still stands on the floor after the turn',
      );
      await page.screenshot({ path: path.join(artifacts, '03-fk-gizmo.png') });
      await page.click('[data-testid="btn-undo"]');
      check(
        dist(await hook(page, () => window.__mannequin.jointWorld('left_wrist')), leftNowBeforeTurn) < 1e-4,
        'undo takes the turn back',
      );
    }
    await page.keyboard.press('Escape');

    // -- mirror --
    const leftBefore = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
    await page.click('[data-testid="btn-mirror"]');
    const mirroredRight = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    const pelvis = await hook(page, () => window.__mannequin.jointWorld('pelvis'));
    // the mirror plane is x = 0 of the world (the pelvis' x flips too)
    check(
      dist(mirroredRight, [-leftBefore[0], leftBefore[1], leftBefore[2]]) < 0.01 && pelvis[1] > 0.5,
      'mirror puts the raised hand on the other side',
      `${fmt(leftBefore)} -> right ${fmt(mirroredRight)}`,
    );
    await page.click('[data-testid="btn-undo"]');

    // -- T-pose reset and back --
    const tLeftNow = await hook(page, () => window.__mannequin.tPoseJointWorld('left_wrist'));
    await page.click('[data-testid="btn-reset"]');
    check(
      dist(await hook(page, () => window.__mannequin.jointWorld('left_wrist')), tLeftNow) < 1e-4,
      'T-pose resets the mannequin',
    );
    check(
      await hook(page, () => Math.abs(window.__mannequin.lowestPoint()) < 2e-3),
      'the reset mannequin stands on the floor',
    );
    await page.click('[data-testid="btn-undo"]');
    check(
      dist(await hook(page, () => window.__mannequin.jointWorld('right_wrist')), after) < 1e-4,
      'undo brings the pose back after the reset',
    );

    // -- exports --
    await openExportMenu(page);
    const glb = await download(page, 'btn-export-glb', 'mannequin.glb');
    const glbBytes = readFileSync(glb.file);
    const report = await validator.validateBytes(new Uint8Array(glbBytes), { uri: 'mannequin.glb', maxIssues: 50 });
    const errors = report.issues.messages.filter((m) => m.severity === 0).map((m) => `${m.code} ${m.pointer ?? ''}`);
    check(
      report.issues.numErrors === 0,
      'the exported GLB passes the glTF validator',
      `${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings ${errors.slice(0, 3).join('; ')}`,
    );
    const gltf = glbJson(glbBytes);
    const node = (name) => gltf.nodes.find((n) => n.name === name);
    const pelvisNode = node('pelvis');
    const shoulderNode = node('left_shoulder');
    check(
      !!pelvisNode && pelvisNode.translation[1] > 0.5,
      'the GLB stands the mannequin on the floor',
      pelvisNode && fmt(pelvisNode.translation),
    );
    check(
      !!shoulderNode && Math.abs(shoulderNode.rotation?.[3] ?? 1) < 0.95,
      "the GLB's left shoulder is turned (the raised arm)",
      shoulderNode && fmt(shoulderNode.rotation ?? [0, 0, 0, 1]),
    );
    writeFileSync(path.join(artifacts, 'gltf-validator.json'), JSON.stringify(report, null, 1));

    await openExportMenu(page);
    const bvh = await download(page, 'btn-export-bvh', 'mannequin.bvh');
    const bvhText = readFileSync(bvh.file, 'utf8');
    check(bvhText.startsWith('HIERARCHY') && bvhText.includes('MOTION'), 'the BVH export is a BVH file', bvh.suggested);

    await openExportMenu(page);
    const poseFile = await download(page, 'btn-export-json', 'mannequin-pose.json');
    const poseJson = JSON.parse(readFileSync(poseFile.file, 'utf8'));
    const pagePose = await hook(page, () => window.__mannequin.pose());
    const maxDiff = Math.max(...poseJson.body_pose.map((v, i) => Math.abs(v - pagePose.body_pose[i])));
    check(
      poseJson.format === 'mannequin-pose/1' && maxDiff < 1e-6,
      "the pose JSON export holds the page's pose",
      `max difference ${maxDiff.toExponential(1)}`,
    );

    await openExportMenu(page);
    const png = await download(page, 'btn-export-png', 'viewport.png');
    const pngBytes = readFileSync(png.file);
    check(
      pngBytes.subarray(1, 4).toString() === 'PNG' && pngBytes.length > 10_000,
      'the PNG export is a picture of the view',
      `${pngBytes.length} bytes`,
    );

    await openExportMenu(page);
    const svg = await download(page, 'btn-export-svg', 'sketch.svg');
    const svgText = readFileSync(svg.file, 'utf8');
    const paths = (svgText.match(/<path /g) ?? []).length;
    check(
      paths === strokes.length && svgText.includes('data-part="head"') && svgText.includes('data-pressure='),
      'the SVG export has every stroke with its part and pen pressure',
      `${paths} paths`,
    );

    // -- session: save, reload (localStorage), clear, open --
    const sessionDl = await download(page, 'btn-save', 'session.json');
    const session = JSON.parse(readFileSync(sessionDl.file, 'utf8'));
    check(
      session.format === 'mannequin-session/1' && session.sketch.strokes.length === strokes.length,
      'the saved session holds the sketch',
      `${session.sketch.strokes.length} strokes`,
    );
    await sleep(500); // the page saves its session to localStorage shortly after each change
    await page.reload();
    await waitFor(page, () => window.__mannequin?.ready, null, 20_000, 'the page is ready after a reload');
    const reloaded = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    const reloadedStrokes = await hook(page, () => window.__mannequin.strokeCount());
    check(
      reloadedStrokes === strokes.length && dist(reloaded, after) < 1e-4,
      'the session survives a reload',
      `${reloadedStrokes} strokes, wrist ${fmt(reloaded)}, was ${fmt(after)}`,
    );
    await page.click('[data-testid="btn-clear"]');
    check((await hook(page, () => window.__mannequin.strokeCount())) === 0, 'clear empties the sketch');
    await page.setInputFiles('[data-testid="input-session"]', sessionDl.file);
    await waitFor(
      page,
      (n) => window.__mannequin.strokeCount() === n,
      strokes.length,
      5000,
      'opening the session file brings the sketch back',
    );
    const opened = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
    check(dist(opened, after) < 1e-4, 'opening the session file brings back the pose', fmt(opened));

    // -- the depth chooser: a session whose reading has another depth reading --
    const altSession = JSON.parse(JSON.stringify(session));
    const alt = JSON.parse(JSON.stringify(session.pose));
    alt.body_pose[3 * 17 + 1] += 0.8; // the left elbow (joint 18) bent another way: another reading
    altSession.alternatives = [
      { description: 'As read', score: 1, ...session.pose },
      { description: 'left forearm toward the viewer', score: 0.62, ...alt },
    ];
    altSession.alternative = 0;
    const altFile = path.join(artifacts, 'session-with-alternatives.json');
    writeFileSync(altFile, JSON.stringify(altSession));
    await page.setInputFiles('[data-testid="input-session"]', altFile);
    await waitFor(
      page,
      () => !document.querySelector('[data-testid="alternatives"]').hidden,
      null,
      5000,
      'the depth chooser shows when there are other readings',
    );
    const altButtons = await page.$$eval('[data-testid="alternatives-list"] button', (bs) =>
      bs.map((b) => b.textContent),
    );
    check(
      altButtons.length === 2 && /toward the viewer/.test(altButtons[1]),
      'the chooser lists each reading',
      altButtons.join(' | '),
    );
    const wristAsRead = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
    await page.click('[data-testid="alternative-1"]');
    const wristAlt = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
    check(
      dist(wristAlt, wristAsRead) > 0.05,
      'choosing the other reading changes the pose',
      `${fmt(wristAsRead)} -> ${fmt(wristAlt)}`,
    );
    check(
      (await page.getAttribute('[data-testid="alternative-1"]', 'aria-pressed')) === 'true',
      'the chosen reading is marked',
    );
    await page.click('[data-testid="btn-undo"]');
    check(
      dist(await hook(page, () => window.__mannequin.jointWorld('left_wrist')), wristAsRead) < 1e-4,
      'undo goes back to the first reading',
    );

    // -- a reference image under the sketch --
    await page.setInputFiles('[data-testid="input-reference"]', png.file);
    await waitFor(
      page,
      () => {
        const img = document.querySelector('[data-testid="reference-image"]');
        return !img.hidden && img.complete && img.naturalWidth > 0;
      },
      null,
      5000,
      'a reference image shows under the sketch',
    );
    await page.fill('[data-testid="reference-opacity"]', '0.7');
    const opacity = await page.$eval('[data-testid="reference-image"]', (img) => getComputedStyle(img).opacity);
    check(Math.abs(Number(opacity) - 0.7) < 0.01, 'the opacity slider sets how strongly it shows', opacity);
    await page.click('[data-testid="btn-reference-remove"]');
    check(await page.isHidden('[data-testid="reference-image"]'), 'the reference image can be removed');

    // -- a drawing on paper: a "scan" of the sketch (the paper's black lines
    // alone) opened through Open, then a large "photo" of it dropped on the sketch --
    const drawnReading = await hook(page, () => {
      const r = window.__mannequin.reading();
      return r && Object.values(r.joints).map(([x, y]) => window.__mannequin.sketchToClient(x, y));
    });
    const sessionStrokes = await hook(page, () => window.__mannequin.strokeCount());
    await page.uncheck('[data-testid="toggle-reading"]');
    const paperRect = await page.$eval('[data-testid="paper"]', (el) => el.getBoundingClientRect().toJSON());
    const scanFile = path.join(artifacts, 'scan-of-the-sketch.png');
    await page.$eval('[data-testid="toast"]', (el) => (el.hidden = true)); // over the paper's corner
    await page.screenshot({ path: scanFile, clip: paperRect });
    await page.check('[data-testid="toggle-reading"]');
    const tracedBodies = [];
    await page.route('**/api/trace', async (route) => {
      const request = route.request();
      tracedBodies.push({ bytes: request.postDataBuffer()?.length ?? 0, type: request.headers()['content-type'] });
      await route.continue();
    });
    const readBefore = await hook(page, () => window.__mannequin.interpretCount);
    await page.setInputFiles('[data-testid="input-session"]', scanFile);
    await waitFor(
      page,
      (n) => window.__mannequin.interpretCount > n && window.__mannequin.reading() !== null,
      readBefore,
      20_000,
      'an opened scan is traced and read',
    );
    const scanStrokes = await hook(page, () => window.__mannequin.strokeCount());
    const scanReading = await hook(page, () =>
      Object.values(window.__mannequin.reading().joints).map(([x, y]) => window.__mannequin.sketchToClient(x, y)),
    );
    check(
      tracedBodies.length === 1 && tracedBodies[0].type === 'image/png' && scanStrokes >= 6,
      'Open sends a scan to the server as it is and draws its traced strokes',
      `${scanStrokes} strokes from ${JSON.stringify(tracedBodies)}`,
    );
    // The same drawing, so about the same joints where they are on screen.
    const jointShift =
      scanReading.reduce((sum, p, i) => sum + dist(p, drawnReading[i]), 0) / Math.max(1, scanReading.length);
    check(
      drawnReading && scanReading.length === drawnReading.length && jointShift < 0.03 * paperRect.height,
      'the scan reads as the drawn sketch did',
      `joints ${jointShift.toFixed(1)} px apart on a ${paperRect.height.toFixed(0)} px paper`,
    );
    check(
      await page.isVisible('[data-testid="reference-image"]'),
      'the scan stays under its traced strokes as the reference image',
    );
    await page.screenshot({ path: path.join(artifacts, '08-opened-scan.png') });
    await page.click('[data-testid="btn-undo"]');
    check(
      (await hook(page, () => window.__mannequin.strokeCount())) === sessionStrokes,
      'undo brings back the sketch the drawing replaced',
    );
    // A phone photo over the server's 8 MB limit: paper grain at 3000 px
    // wide makes the PNG large; the page sends a smaller JPEG instead.
    const photoBytes = await page.evaluate(async (scanUrl) => {
      const scan = await createImageBitmap(await (await fetch(scanUrl)).blob());
      const canvas = new OffscreenCanvas(3000, Math.round((3000 * scan.height) / scan.width));
      const ctx = canvas.getContext('2d');
      ctx.drawImage(scan, 0, 0, canvas.width, canvas.height);
      const image = ctx.getImageData(0, 0, canvas.width, canvas.height);
      let seed = 7;
      for (let i = 0; i < image.data.length; i += 4) {
        seed = (seed * 1103515245 + 12345) & 0x7fffffff;
        const grain = (seed % 41) - 20;
        for (let c = 0; c < 3; c++) image.data[i + c] = Math.max(0, Math.min(255, image.data[i + c] + grain));
      }
      ctx.putImageData(image, 0, 0);
      const photo = await canvas.convertToBlob({ type: 'image/png' });
      const transfer = new DataTransfer();
      transfer.items.add(new File([photo], 'photo.png', { type: 'image/png' }));
      document
        .querySelector('[data-testid="sketch-area"]')
        .dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
      return photo.size;
    }, 'data:image/png;base64,' + readFileSync(scanFile).toString('base64'));
    await waitFor(
      page,
      (n) => window.__mannequin.interpretCount > n + 1 && window.__mannequin.reading() !== null,
      readBefore,
      30_000,
      'a photo dropped on the sketch is traced and read',
    );
    const sent = tracedBodies[1] ?? { bytes: 0, type: 'none' };
    check(
      photoBytes > 8 << 20 && sent.type === 'image/jpeg' && sent.bytes > 0 && sent.bytes <= 8 << 20,
      'a photo over the limit is sent as a smaller JPEG',
      `${(photoBytes / 2 ** 20).toFixed(1)} MB PNG sent as ${(sent.bytes / 2 ** 20).toFixed(2)} MB ${sent.type}`,
    );
    check(
      (await hook(page, () => window.__mannequin.strokeCount())) >= 6,
      'the dropped photo is traced into strokes',
      `${await hook(page, () => window.__mannequin.strokeCount())} strokes`,
    );
    await page.unroute('**/api/trace');
    await page.click('[data-testid="btn-undo"]');
    await page.click('[data-testid="btn-reference-remove"]');

    // -- help --
    await page.keyboard.press('?');
    check(await page.isVisible('[data-testid="help-panel"]'), '? opens the help panel');
    const helpText = await page.textContent('[data-testid="shortcuts"]');
    check(/Undo/.test(helpText) && /Redo/.test(helpText) && /Mirror/.test(helpText), 'the help lists the shortcuts');
    await page.screenshot({ path: path.join(artifacts, '04-help.png') });
    await page.keyboard.press('Escape');
    check(!(await page.isVisible('[data-testid="help-panel"]')), 'Esc closes the help');

    // -- eraser: remove the last stroke by rubbing over it --
    await page.click('[data-testid="btn-eraser"]');
    // rub across the bottom of the last foot, away from the shin's lines
    const lastStroke = strokes[strokes.length - 1];
    const bottom = lastStroke.reduce((best, p) => (p[1] > best[1] ? p : best), lastStroke[0]);
    await drawWithMouse(page, [
      [bottom[0] - 6, bottom[1] + 8],
      [bottom[0], bottom[1] + 1],
      [bottom[0] + 6, bottom[1] + 8],
    ]);
    const erased = await hook(page, () => window.__mannequin.strokeCount());
    check(
      erased === strokes.length - 1,
      'the eraser removes the stroke it touches',
      `${erased} strokes left of ${strokes.length}`,
    );
    await page.keyboard.press('Control+Z');
    check(
      (await hook(page, () => window.__mannequin.strokeCount())) === strokes.length,
      'undo brings the erased stroke back',
    );
    await page.click('[data-testid="btn-pen"]');

    // -- the server goes away --
    if (!args.url) {
      check(!(await page.isVisible('[data-testid="server-banner"]')), 'no server banner while the server runs');
      await server.stop();
      const banner = await waitFor(
        page,
        () => !document.querySelector('[data-testid="server-banner"]').hidden,
        null,
        15_000,
        'the banner appears when the server stops',
      );
      if (banner) {
        const text = await page.textContent('[data-testid="server-banner"]');
        check(/cannot be reached/.test(text), 'the banner says the server cannot be reached', text.trim().slice(0, 60));
        await page.screenshot({ path: path.join(artifacts, '05-server-down.png') });
        // drawing still works offline
        await page.click('[data-testid="btn-pen"]');
        await harness.drawOnPaper(page, [
          [20, 20],
          [60, 30],
          [90, 25],
        ]);
        check(
          (await hook(page, () => window.__mannequin.strokeCount())) === strokes.length + 1,
          'drawing works while the server is down',
        );
        await server.start(port);
        await page.click('[data-testid="btn-retry"]');
        await waitFor(
          page,
          () => document.querySelector('[data-testid="server-banner"]').hidden,
          null,
          15_000,
          'the banner goes when the server is back (retry)',
        );
        await waitFor(
          page,
          (n) => window.__mannequin.reading()?.parts.length === n,
          strokes.length + 1,
          30_000,
          'the pending sketch is read once the server is back',
        );
      }
    }
    await context.close();

    // -- a tablet held upright, touch input --
    const tablet = await browser.newContext({
      viewport: { width: 800, height: 1280 },
      hasTouch: true,
      isMobile: false,
      deviceScaleFactor: 1,
    });
    const tpage = await tablet.newPage();
    harness.watchPageErrors(tpage, pageErrors);
    await tpage.goto(url);
    await waitFor(tpage, () => window.__mannequin?.ready, null, 20_000, 'the page is ready on a tablet');
    const boxes = await harness.testIdBoxes(tpage, ['sketch-canvas', 'viewport', 'btn-undo', 'btn-export', 'btn-help']);
    const fits = boxes.every((b) => b.right <= 800 + 0.5 && b.bottom <= 1280 + 0.5 && b.w > 0);
    check(
      fits,
      'everything fits on an 800x1280 tablet',
      boxes.map((b) => `${b.id} ${b.w.toFixed(0)}x${b.h.toFixed(0)}`).join(', '),
    );
    check(
      boxes[0].w >= 400 && boxes[0].h >= 400 && boxes[1].w >= 400 && boxes[1].h >= 400,
      'sketch and 3D view are both large on the tablet',
    );
    const tpaper = await tpage.$eval('[data-testid="paper"]', (el) => {
      const r = el.getBoundingClientRect();
      return { x: r.left, y: r.top, width: r.width, height: r.height };
    });
    const cdp = await tablet.newCDPSession(tpage);
    const tStrokes = figureStrokes({
      x: tpaper.x + 30,
      y: tpaper.y + 30,
      width: tpaper.width - 60,
      height: tpaper.height - 60,
    });
    for (const s of tStrokes.slice(0, 4)) await drawWithTouch(cdp, s);
    check(
      (await hook(tpage, () => window.__mannequin.strokeCount())) === 4,
      'a finger draws on the tablet',
      `${await hook(tpage, () => window.__mannequin.strokeCount())} strokes`,
    );
    await waitFor(
      tpage,
      () => window.__mannequin.reading()?.parts.length === 4,
      null,
      30_000,
      'the touch sketch is read',
    );
    await tpage.screenshot({ path: path.join(artifacts, '06-tablet-portrait.png') });
    await tablet.close();
  } finally {
    await browser.close();
  }
  check(pageErrors.length === 0, 'no errors in the page', pageErrors.slice(0, 3).join(' | '));
}

await harness.runTest(main, { server, artifacts });
