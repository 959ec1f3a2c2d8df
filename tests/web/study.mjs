// End-to-end test of study mode (docs/web.md "Study mode", docs/study.md)
// in headless Chromium (Debian's /usr/bin/chromium driven by
// playwright-core; no browser is downloaded).
//
//   node tests/web/study.mjs --bin build/bin/mannequin --web build/web \
//        --model models/interpreter.pt --artifacts build/test-artifacts/web-study
//
// Starts `mannequin serve --study-db FILE` (FILE in a fresh temporary
// folder) on a free port and runs a participant through the study as a
// person would: the Study button, a participant id, the plan's two tasks in
// the plan's order. Manual task: the sketch is off, the mannequin starts in
// the T-pose, a hand is dragged (while the first event batches are refused
// by a flaky network, to check nothing is lost), views are changed, undo
// and redo, Done. Sketch task: the 3D tools wait for the sketch, the figure
// of figure.mjs is drawn stroke by stroke (with a page reload halfway, to
// check the task carries on with the same session and clock), the
// prediction arrives, Done. Then, through the API and the CLI: both
// sessions exist, are finished, hold every event the page recorded (no
// batch lost or stored twice), the metrics came back, `mannequin study
// report --db FILE` prints the Table 1 rows and `mannequin study replay`
// reproduces the sketch session's interpretations. Screenshots, the report
// and the server log go to --artifacts.
// Prints one line per check and "N passed, M failed"; exits 1 on a failure.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import * as harness from './harness.mjs';
import { check, dist, drawWithMouse, hook, sleep, waitFor } from './harness.mjs';

// ---- arguments -----------------------------------------------------------
const args = harness.parseArgs(['keep']);
const { bin, webDir, model, artifacts, chromiumPath } = harness.commonOptions(args, 'build/test-artifacts/web-study');
const participant = args.participant ?? 'E2E-01';
if (!args.url && (!bin || !webDir)) {
  console.error(
    'usage: node study.mjs --bin BIN --web DIR [--model FILE] [--artifacts DIR] [--participant ID] [--keep]\n' +
      '       node study.mjs --url URL [--db FILE --bin BIN] ...   (a server already running with --study-db FILE)',
  );
  process.exit(2);
}
const tmp = mkdtempSync(path.join(os.tmpdir(), 'mannequin-study-e2e-'));
const db = args.url ? args.db && path.resolve(args.db) : path.join(tmp, 'study.db');
const server = new harness.MannequinServer({ bin, model, webDir, extraArgs: ['--study-db', db] });

// ---- the server's answers ------------------------------------------------
async function getJson(url) {
  const r = await fetch(url, { cache: 'no-store' });
  return { status: r.status, body: await r.json().catch(() => null) };
}

/** `mannequin ARGS...`: {status, stdout, stderr}. */
function cli(...cliArgs) {
  const r = spawnSync(bin, cliArgs, { encoding: 'utf8', timeout: 600_000 });
  return { status: r.status, stdout: r.stdout ?? '', stderr: r.stderr ?? (r.error ? String(r.error) : '') };
}

// ---- the page ------------------------------------------------------------
const study = (page) => page.evaluate(() => window.__mannequin.study());

const visible = (page, id) => page.isVisible(`[data-testid="${id}"]`);
const click = (page, id) => page.click(`[data-testid="${id}"]`);
const disabled = (page, id) => page.$eval(`[data-testid="${id}"]`, (b) => b.disabled);

/** Seconds on the study timer ("mm:ss / mm:ss"). */
async function timerSeconds(page) {
  const text = (await page.textContent('[data-testid="study-timer"]')) ?? '';
  const m = text.match(/(\d+):(\d+)/);
  return m ? Number(m[1]) * 60 + Number(m[2]) : NaN;
}

/** Begins the current task from its intro dialog; returns the hook's state once it runs. */
async function beginTask(page, n) {
  await waitFor(
    page,
    () => window.__mannequin.study()?.phase === 'intro' && window.__mannequin.study().referenceReady,
    null,
    60_000,
    `task ${n}: the intro shows, with the reference rendered`,
  );
  check(await visible(page, 'study-preview'), `task ${n}: the intro shows the reference`);
  await page.screenshot({ path: path.join(artifacts, `study-0${2 * n}-task${n}-intro.png`) });
  await click(page, 'study-begin');
  await waitFor(page, () => window.__mannequin.study()?.phase === 'task', null, 20_000, `task ${n} starts`);
  const s = await study(page);
  check(Number.isInteger(s.session) && s.session > 0, `task ${n}: a session was created`, `session ${s.session}`);
  check(await visible(page, 'study-reference'), `task ${n}: the reference render is in view during the task`);
  const size = await page.$eval('[data-testid="study-reference"]', (img) => [img.naturalWidth, img.naturalHeight]);
  check(size[0] >= 200 && size[1] >= 200, `task ${n}: the reference is a real picture`, `${size[0]}x${size[1]}`);
  check(await visible(page, 'study-timer'), `task ${n}: the timer is visible`);
  check(await visible(page, 'btn-study-done'), `task ${n}: the Done button is visible`);
  return s;
}

/** Presses Done and waits for the metrics; returns them. */
async function finishTask(page, n) {
  await click(page, 'btn-study-done');
  const ok = await waitFor(
    page,
    () => window.__mannequin.study()?.phase === 'result',
    null,
    60_000,
    `task ${n}: Done sends the pose and the metrics come back`,
  );
  const s = await study(page);
  if (!ok) {
    const text = await page.textContent('[data-testid="study-panel"]').catch(() => '');
    console.log(`# the study panel says: ${text}`);
    return null;
  }
  check(await visible(page, 'study-metrics'), `task ${n}: the metrics are shown`);
  const m = s.result ?? {};
  check(
    Number.isFinite(m.final?.chamfer) && Number.isFinite(m.final?.joint3d),
    `task ${n}: Chamfer and MPJPE of the final pose`,
    `Chamfer ${m.final?.chamfer}, MPJPE ${m.final?.joint3d}`,
  );
  check(m.time?.total_s > 0, `task ${n}: the time spent is measured`, JSON.stringify(m.time));
  await page.screenshot({ path: path.join(artifacts, `study-0${2 * n + 1}-task${n}-result.png`) });
  return { metrics: m, recorder: s.recorder, session: s.session };
}

// ---- the tasks -----------------------------------------------------------

/** Manual: T-pose, no sketching, an IK drag through a flaky network, views, undo/redo. */
async function manualTask(page, n) {
  const s = await beginTask(page, n);
  check(s.locks.sketch && !s.locks.pose, 'manual: the sketch is locked, the 3D tools are not', JSON.stringify(s.locks));
  check(await visible(page, 'study-lock-sketch'), 'manual: the sketch pane says it is off');
  check(
    (await disabled(page, 'btn-pen')) && (await disabled(page, 'btn-eraser')) && (await disabled(page, 'btn-clear')),
    'manual: the pen, eraser and clear are disabled',
  );
  const tRight = await hook(page, () => window.__mannequin.tPoseJointWorld('right_wrist'));
  const right0 = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
  check(dist(tRight, right0) < 1e-3, 'manual: the mannequin starts in the T-pose');
  check((await hook(page, () => window.__mannequin.strokeCount())) === 0, 'manual: the sketch is empty');

  // a stroke on the locked sketch does nothing
  await harness.drawOnPaper(page, [
    [60, 60],
    [120, 90],
    [160, 160],
  ]);
  check(
    (await hook(page, () => window.__mannequin.strokeCount())) === 0,
    'manual: drawing on the sketch draws nothing',
  );

  // The network fails the next event batches (connection refused, then 503s):
  // the page must resend them until they are acknowledged.
  let refused = 0;
  const flaky = async (route) => {
    if (refused < 4) {
      refused++;
      if (refused % 2) await route.abort('connectionrefused');
      else await route.fulfill({ status: 503, contentType: 'application/json', body: '{"error":"busy"}' });
    } else {
      await route.continue();
    }
  };
  await page.route('**/api/study/sessions/*/events', flaky);

  await click(page, 'btn-view-side');
  await sleep(300);
  await click(page, 'btn-view-front');

  // drag the right hand out and up
  const h = await hook(page, () => window.__mannequin.handleScreen('right_wrist'));
  const target = [h[0] - 40, h[1] - 120];
  await harness.dragMouse(page, h, target, 20);
  const right1 = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
  check(
    right1[1] > right0[1] + 0.1,
    'manual: dragging the hand moves it',
    `y ${right0[1].toFixed(2)} -> ${right1[1].toFixed(2)}`,
  );
  check(
    (await hook(page, () => window.__mannequin.history().label)) === 'move right_wrist',
    'manual: the drag is one undo step',
  );
  await click(page, 'btn-undo');
  await click(page, 'btn-redo');
  check(
    dist(await hook(page, () => window.__mannequin.jointWorld('right_wrist')), right1) < 1e-4,
    'manual: undo and redo bring the drag back',
  );
  // orbit the view a little (a view event when the camera comes to rest)
  const vp = await page.$eval('[data-testid="viewport"]', (el) => el.getBoundingClientRect().toJSON());
  await page.mouse.move(vp.left + 40, vp.bottom - 60);
  await page.mouse.down();
  await page.mouse.move(vp.left + 90, vp.bottom - 60, { steps: 6 });
  await page.mouse.up();

  await waitFor(
    page,
    () => window.__mannequin.study()?.recorder?.error !== null || window.__mannequin.study()?.recorder?.acked > 0,
    null,
    10_000,
    'manual: the recorder has tried to send',
  );
  await sleep(1500);
  const during = await study(page);
  check(refused >= 2, 'manual: event batches were refused by the flaky network', `${refused} refused`);
  await page.screenshot({ path: path.join(artifacts, 'study-03-manual-task.png') });
  await waitFor(
    page,
    () => {
      const r = window.__mannequin.study()?.recorder;
      return r && r.error === null && r.waiting === 0 && r.acked === r.recorded;
    },
    null,
    30_000,
    'manual: once the network is back every recorded event is acknowledged',
  );
  await page.unroute('**/api/study/sessions/*/events', flaky);
  console.log(`# recorder while the network failed: ${JSON.stringify(during.recorder)}`);

  const t1 = await timerSeconds(page);
  await sleep(1200);
  const t2 = await timerSeconds(page);
  check(t2 > t1, 'manual: the timer runs', `${t1} s -> ${t2} s`);
  return { ...(await finishTask(page, n)), mode: 'manual', refused };
}

/** Sketch: the 3D tools wait for the sketch; draw the figure (reload halfway), the prediction, Done. */
async function sketchTask(page, n, url) {
  const s = await beginTask(page, n);
  check(!s.locks.sketch && s.locks.pose, 'sketch: the 3D tools wait for the sketch', JSON.stringify(s.locks));
  check(await visible(page, 'study-lock-pose'), 'sketch: the 3D view says to sketch first');
  check((await disabled(page, 'btn-mirror')) && (await disabled(page, 'btn-reset')), 'sketch: mirror and T-pose wait');
  check(!(await disabled(page, 'btn-pen')), 'sketch: the pen is on');
  const tLeft = await hook(page, () => window.__mannequin.tPoseJointWorld('left_wrist'));
  check(
    dist(tLeft, await hook(page, () => window.__mannequin.jointWorld('left_wrist'))) < 1e-3,
    'sketch: the mannequin starts in the T-pose',
  );

  const total = (await harness.strokesOnPaper(page)).length;
  const half = Math.floor(total / 2);
  for (let i = 0; i < half; i++) {
    await drawWithMouse(page, (await harness.strokesOnPaper(page))[i]);
    await sleep(i % 6 === 5 ? 400 : 40);
  }
  // A reload in mid-task: the same session, the sketch and the clock carry on.
  await sleep(600);
  const before = await study(page);
  const timeBefore = await timerSeconds(page);
  await page.reload();
  await waitFor(
    page,
    (id) =>
      window.__mannequin?.ready &&
      window.__mannequin.study()?.phase === 'task' &&
      window.__mannequin.study().session === id,
    before.session,
    30_000,
    'sketch: after a reload the task carries on with the same session',
  );
  check(
    (await hook(page, () => window.__mannequin.strokeCount())) === half,
    'sketch: the strokes drawn before the reload are back',
    `${await hook(page, () => window.__mannequin.strokeCount())} of ${half}`,
  );
  // (it goes on from the last recorded action: the reload itself does not count)
  const timeAfter = await timerSeconds(page);
  check(
    timeAfter >= timeBefore - 2 && timeBefore >= 3,
    'sketch: the clock did not start over',
    `${timeBefore} s before, ${timeAfter} s after the reload`,
  );
  await waitFor(page, () => window.__mannequin.meshReady, null, 30_000, 'sketch: the mannequin is back');
  for (let i = half; i < total; i++) {
    await drawWithMouse(page, (await harness.strokesOnPaper(page))[i]);
    await sleep(i % 6 === 5 ? 400 : 40);
  }
  await waitFor(
    page,
    (count) =>
      window.__mannequin.reading()?.parts.length === count &&
      !document.querySelector('[data-testid="status"]').classList.contains('busy'),
    total,
    60_000,
    'sketch: the whole sketch is read',
  );
  const after = await study(page);
  check(!after.locks.pose, 'sketch: the 3D tools are on once the prediction is shown');
  check(!(await visible(page, 'study-lock-pose')), 'sketch: the 3D view is no longer covered');
  const left = await hook(page, () => window.__mannequin.jointWorld('left_wrist'));
  const headJoint = await hook(page, () => window.__mannequin.jointWorld('head'));
  check(left[1] > headJoint[1], 'sketch: the prediction raises the left hand above the head as drawn');
  // then refine: drag the hanging hand a little
  const h = await hook(page, () => window.__mannequin.handleScreen('right_wrist'));
  const r0 = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
  await harness.dragMouse(page, h, [h[0] - 48, h[1] - 60], 12, 0);
  const r1 = await hook(page, () => window.__mannequin.jointWorld('right_wrist'));
  check(
    dist(r0, r1) > 0.03,
    'sketch: the prediction is refined with a handle',
    `${(dist(r0, r1) * 100).toFixed(1)} cm`,
  );
  await page.screenshot({ path: path.join(artifacts, 'study-05-sketch-task.png') });
  await waitFor(
    page,
    () => {
      const r = window.__mannequin.study()?.recorder;
      return r && r.waiting === 0 && r.acked === r.recorded;
    },
    null,
    20_000,
    'sketch: every recorded event is acknowledged',
  );
  return { ...(await finishTask(page, n)), mode: 'sketch' };
}

// ---- the test ------------------------------------------------------------
async function main() {
  const url = args.url
    ? args.url.endsWith('/')
      ? args.url
      : `${args.url}/`
    : await server.start(await harness.freePort());
  check(true, `server listening at ${url} with --study-db ${db ?? '(its own)'}`);
  const status = await getJson(`${url}api/study`);
  check(status.status === 200 && status.body?.enabled === true, 'GET /api/study: study mode is on');

  const browser = await harness.launchChromium(chromiumPath);
  const pageErrors = [];
  const done = [];
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const { page, ready } = await harness.openApp(
      context,
      url,
      pageErrors,
      /Failed to load resource|ERR_CONNECTION_REFUSED/,
    );
    if (!ready) return;
    check(await visible(page, 'btn-study'), 'the Study button is in the toolbar');

    // something in the page's own session, to see it come back after the study
    await harness.drawOnPaper(page, [
      [50, 50],
      [90, 70],
    ]);
    const ownStrokes = await hook(page, () => window.__mannequin.strokeCount());

    await click(page, 'btn-study');
    check(await visible(page, 'study-panel'), 'the Study button opens the study dialog');
    await click(page, 'study-start');
    check(await visible(page, 'study-error'), 'starting without a participant id says what is missing');
    await page.fill('[data-testid="study-participant"]', participant);
    await page.screenshot({ path: path.join(artifacts, 'study-01-participant.png') });
    await click(page, 'study-start');
    await waitFor(page, () => window.__mannequin.study()?.tasks > 0, null, 20_000, 'the plan is fetched');
    const plan = await getJson(`${url}api/study/plan?participant=${encodeURIComponent(participant)}`);
    const modes = (plan.body?.tasks ?? []).map((t) => t.mode);
    check(
      modes.length === 2 && modes.includes('manual') && modes.includes('sketch'),
      'the plan has one task per mode',
      modes.join(', '),
    );
    check(
      (await study(page)).mode === modes[0],
      "the page follows the plan's order",
      `first ${(await study(page)).mode}`,
    );

    for (let i = 0; i < modes.length; i++) {
      const result = modes[i] === 'manual' ? await manualTask(page, i + 1) : await sketchTask(page, i + 1, url);
      if (!result?.metrics) break;
      done.push(result);
      await click(page, 'study-next');
    }
    await waitFor(
      page,
      () => window.__mannequin.study()?.phase === 'complete',
      null,
      10_000,
      'after the last task the study says it is complete',
    );
    await page.screenshot({ path: path.join(artifacts, 'study-06-complete.png') });
    await click(page, 'study-leave');
    await waitFor(page, () => window.__mannequin.study()?.phase === 'off', null, 10_000, 'Leave ends study mode');
    check(
      (await hook(page, () => window.__mannequin.strokeCount())) === ownStrokes,
      "the page's own session is back after the study",
    );
    check(!(await disabled(page, 'btn-pen')) && !(await disabled(page, 'btn-reset')), 'the tools are all on again');
    await context.close();

    // -- a tablet held upright: a task's bar, reference and Done fit --
    const tablet = await browser.newContext({ viewport: { width: 800, height: 1280 }, hasTouch: true });
    const tpage = await tablet.newPage();
    harness.watchPageErrors(tpage, pageErrors);
    await tpage.goto(url);
    await waitFor(tpage, () => window.__mannequin?.ready, null, 30_000, 'tablet: the page is ready');
    await click(tpage, 'btn-study');
    await tpage.fill('[data-testid="study-participant"]', `${participant}-tablet`);
    await click(tpage, 'study-start');
    await waitFor(
      tpage,
      () => window.__mannequin.study()?.phase === 'intro' && window.__mannequin.study().referenceReady,
      null,
      60_000,
      'tablet: the first task is ready',
    );
    await click(tpage, 'study-begin');
    await waitFor(tpage, () => window.__mannequin.study()?.phase === 'task', null, 20_000, 'tablet: the task runs');
    const boxes = await harness.testIdBoxes(tpage, [
      'study-bar',
      'study-timer',
      'btn-study-done',
      'btn-study-leave',
      'study-reference',
      'sketch-canvas',
      'viewport',
    ]);
    check(
      boxes.every((b) => b.w > 0 && b.right <= 800.5 && b.bottom <= 1280.5),
      'tablet: the study bar, the reference and both panes fit on 800x1280',
      boxes.map((b) => `${b.id} ${b.w.toFixed(0)}x${b.h.toFixed(0)}`).join(', '),
    );
    await tpage.screenshot({ path: path.join(artifacts, 'study-07-tablet-portrait.png') });

    // Leave in mid-task while the server cannot be reached: the events are
    // kept and sent once it can.
    const cut = async (route) => route.abort('connectionrefused');
    await tpage.route('**/api/study/sessions/*/events', cut);
    await click(tpage, 'btn-view-side');
    await click(tpage, 'btn-view-front');
    const tabletState = await study(tpage);
    await click(tpage, 'btn-study-leave');
    check(
      (await tpage.textContent('[data-testid="btn-study-leave"]')).includes('unfinished'),
      'tablet: Leave in mid-task asks first',
    );
    await click(tpage, 'btn-study-leave');
    await waitFor(
      tpage,
      () => document.querySelector('[data-testid="btn-study-leave"]').textContent.includes('anyway'),
      null,
      15_000,
      'tablet: with the server unreachable, Leave says the events are not sent yet',
    );
    const recorded = (await study(tpage)).recorder.recorded;
    await click(tpage, 'btn-study-leave');
    await waitFor(
      tpage,
      () => window.__mannequin.study()?.phase === 'off' && !!localStorage.getItem('mannequin.study.unsent.v1'),
      null,
      15_000,
      'tablet: "Leave anyway" ends study mode and keeps the unsent events',
    );
    await tpage.unroute('**/api/study/sessions/*/events', cut);
    await waitFor(
      tpage,
      () => !localStorage.getItem('mannequin.study.unsent.v1'),
      null,
      60_000,
      'tablet: the kept events are sent once the server can be reached',
    );
    const left = await getJson(`${url}api/study/sessions/${tabletState.session}`);
    check(
      left.body?.events === recorded && !left.body?.finished,
      'tablet: the left session holds every event, unfinished',
      `${left.body?.events} stored, ${recorded} recorded`,
    );
    await tablet.close();
  } finally {
    await browser.close();
  }
  check(pageErrors.length === 0, 'no errors in the page', pageErrors.slice(0, 3).join(' | '));
  if (!check(done.length === 2, 'both tasks were done', `${done.length}`)) return;

  // ---- what the server stored ----
  for (const d of done) {
    const s = await getJson(`${url}api/study/sessions/${d.session}`);
    const b = s.body ?? {};
    check(s.status === 200 && b.mode === d.mode && b.participant === participant, `${d.mode}: the session exists`);
    check(!!b.finished && !!b.metrics, `${d.mode}: the session is finished with its metrics`);
    check(
      b.events === d.recorder?.recorded && b.events > 3,
      `${d.mode}: the server holds every event the page recorded`,
      `${b.events} stored, ${d.recorder?.recorded} recorded`,
    );
    check(
      b.batches === b.last_seq && b.last_seq === d.recorder?.lastAckedSeq,
      `${d.mode}: batches 1..${b.last_seq} each stored once`,
      `${b.batches} batches, last seq ${b.last_seq}`,
    );
    writeFileSync(path.join(artifacts, `session-${d.session}-${d.mode}.json`), JSON.stringify(b, null, 1));
  }
  const sketch = done.find((d) => d.mode === 'sketch');
  check(
    Number.isFinite(sketch?.metrics?.prediction?.chamfer) && sketch?.metrics?.interpretations >= 1,
    'sketch: the metrics include the sketch prediction',
    `${sketch?.metrics?.interpretations} interpretations`,
  );
  check(
    sketch?.metrics?.time?.sketching_s > 0 && sketch?.metrics?.time?.refining_s > 0,
    'sketch: time spent sketching and refining is counted',
    JSON.stringify(sketch?.metrics?.time),
  );
  check(
    sketch?.metrics?.final?.joint3d !== sketch?.metrics?.prediction?.joint3d,
    'sketch: the refined pose is scored apart from the prediction',
  );

  // ---- the report and the replay ----
  if (!db || !bin) {
    console.log('# no --db and --bin: the report and replay checks are skipped');
    return;
  }
  const csv = path.join(artifacts, 'study-report.csv');
  const report = cli('study', 'report', '--db', db, '--csv', csv);
  writeFileSync(path.join(artifacts, 'study-report.txt'), report.stdout + report.stderr);
  console.log(report.stdout.replace(/^/gm, '# '));
  check(report.status === 0, '`mannequin study report` runs', report.stderr.trim().slice(0, 200));
  for (const row of ['Canonical pose', 'Manual refine', 'Sketch prediction', 'Sketch + refine']) {
    const line = report.stdout.split('\n').find((l) => l.includes(row)) ?? '';
    check(/\d/.test(line.replace(row, '')), `the report has a "${row}" row with numbers`, line.trim());
  }
  const replay = cli('study', 'replay', '--db', db, '--session', String(sketch.session), '--model', model);
  writeFileSync(path.join(artifacts, 'study-replay.txt'), replay.stdout + replay.stderr);
  check(
    replay.status === 0 && /(\d+) of \1 reproduce/.test(replay.stdout),
    "`mannequin study replay` reproduces the sketch session's interpretations",
    (replay.stdout.trim().split('\n').pop() ?? '') + replay.stderr.trim().slice(0, 200),
  );
}

await harness.runTest(main, {
  server,
  artifacts,
  cleanup: () => {
    if (!args.keep) rmSync(tmp, { recursive: true, force: true });
    else console.log(`# kept ${tmp}`);
  },
});
