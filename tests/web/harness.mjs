// What the browser tests (e2e.mjs, study.mjs) share: their command line,
// the checks' report, `mannequin serve` on a free port, headless Chromium
// (Debian's /usr/bin/chromium through playwright-core from web/node_modules;
// no browser is downloaded) and the helpers that draw and drag on the page.
// Each test keeps its own checks; this module holds no test of its own.
import { spawn } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import net from 'node:net';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { figureStrokes } from './figure.mjs';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const requireWeb = createRequire(path.join(root, 'web/package.json'));

// ---- arguments -----------------------------------------------------------

/**
 * `--name value` pairs of process.argv into {name: value}; the names in
 * `flags` take no value (true when given).
 */
export function parseArgs(flags = []) {
  const args = {};
  for (let i = 2; i < process.argv.length; i++) {
    const a = process.argv[i];
    if (!a.startsWith('--')) throw new Error(`unexpected argument ${a}`);
    if (flags.includes(a.slice(2))) args[a.slice(2)] = true;
    else args[a.slice(2)] = process.argv[++i];
  }
  return args;
}

/** The options both tests take, resolved: bin, webDir, model, artifacts (created), chromiumPath. */
export function commonOptions(args, defaultArtifacts) {
  const options = {
    bin: args.bin && path.resolve(args.bin),
    webDir: args.web && path.resolve(args.web),
    model: path.resolve(args.model ?? path.join(root, 'models/interpreter.pt')),
    artifacts: path.resolve(args.artifacts ?? path.join(root, defaultArtifacts)),
    chromiumPath: args.chromium ?? '/usr/bin/chromium',
  };
  mkdirSync(options.artifacts, { recursive: true });
  return options;
}

// ---- reporting -----------------------------------------------------------
let passed = 0;
let failed = 0;

/** Prints "ok - what" or "not ok - what (detail)"; returns ok. */
export function check(ok, what, detail = '') {
  if (ok) passed++;
  else failed++;
  console.log(`${ok ? 'ok' : 'not ok'} - ${what}${detail ? ` (${detail})` : ''}`);
  return ok;
}

/**
 * Runs the test's main(); an exception is a failed check. Then stops the
 * server, writes its log to ARTIFACTS/server.log, runs cleanup, prints
 * "N passed, M failed" and exits (1 on a failure or when nothing passed).
 */
export async function runTest(main, { server, artifacts, cleanup = () => {} }) {
  try {
    await main();
  } catch (error) {
    check(false, 'the test ran to the end', error.stack ?? String(error));
  } finally {
    await server.stop();
    writeFileSync(path.join(artifacts, 'server.log'), server.log.join(''));
    cleanup();
  }
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed === 0 && passed > 0 ? 0 : 1);
}

/** Euclidean distance of two points (any dimension). */
export const dist = (a, b) => Math.hypot(...a.map((v, i) => v - b[i]));
export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// ---- the server ----------------------------------------------------------

/** A TCP port on 127.0.0.1 that nothing listens on (at the moment of asking). */
export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

/**
 * `BIN serve --host 127.0.0.1 --port PORT --model MODEL --web WEB --threads 2
 * EXTRA...`, started and stopped as the tests need it (again on the same port
 * after a stop); everything it prints is kept in `log`.
 */
export class MannequinServer {
  constructor({ bin, model, webDir, extraArgs = [] }) {
    this.bin = bin;
    this.model = model;
    this.webDir = webDir;
    this.extraArgs = extraArgs;
    this.child = null;
    this.log = [];
  }

  /** Starts the server; resolves to its address ("http://host:port/") once it prints "Listening on". */
  async start(port) {
    const child = spawn(
      this.bin,
      [
        'serve',
        '--host',
        '127.0.0.1',
        '--port',
        String(port),
        '--model',
        this.model,
        '--web',
        this.webDir,
        '--threads',
        '2',
        ...this.extraArgs,
      ],
      { stdio: ['ignore', 'pipe', 'pipe'] },
    );
    this.child = child;
    const url = await new Promise((resolve, reject) => {
      const timer = setTimeout(
        () => reject(new Error('the server printed no "Listening on" line within 120 s')),
        120_000,
      );
      let buffer = '';
      const onData = (chunk) => {
        const text = chunk.toString();
        this.log.push(text);
        buffer += text;
        const m = buffer.match(/Listening on (http:\/\/\S+)/);
        if (m) {
          clearTimeout(timer);
          resolve(m[1].endsWith('/') ? m[1] : `${m[1]}/`);
        }
      };
      child.stdout.on('data', onData);
      child.stderr.on('data', onData);
      child.once('exit', (code) => {
        clearTimeout(timer);
        reject(new Error(`the server exited with code ${code} before listening:\n${this.log.join('')}`));
      });
      child.once('error', (error) => {
        clearTimeout(timer);
        reject(new Error(`the server could not be started (${this.bin}): ${error.message}`));
      });
    });
    child.removeAllListeners('exit');
    child.removeAllListeners('error');
    child.on('error', (error) => this.log.push(`server process error: ${error.message}\n`));
    child.on('exit', () => {
      if (this.child === child) this.child = null;
    });
    return url;
  }

  /** SIGTERM, then SIGKILL after 10 s; nothing when it is not running. */
  async stop() {
    const child = this.child;
    if (!child) return;
    this.child = null;
    const exited = new Promise((r) => child.once('exit', r));
    child.kill('SIGTERM');
    await Promise.race([exited, sleep(10_000)]);
    if (child.exitCode === null && child.signalCode === null) child.kill('SIGKILL');
  }
}

// ---- the browser ---------------------------------------------------------
export const LAUNCH_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
];

/** Headless Chromium from chromiumPath (no GPU, no sandbox, nothing fetched in the background). */
export function launchChromium(chromiumPath) {
  const { chromium } = requireWeb('playwright-core');
  return chromium.launch({ executablePath: chromiumPath, args: LAUNCH_ARGS });
}

/**
 * Collects the page's uncaught errors into `errors`, and with `ignoreConsole`
 * (a RegExp) also its console errors that do not match it.
 */
export function watchPageErrors(page, errors, ignoreConsole = null) {
  page.on('pageerror', (e) => errors.push(e.message));
  if (!ignoreConsole) return;
  page.on('console', (m) => {
    if (m.type() === 'error' && !ignoreConsole.test(m.text())) errors.push(`console: ${m.text()}`);
  });
}

/**
 * A new page of `context` at `url`, its errors collected (watchPageErrors);
 * checks that it gets ready with the mannequin mesh. Returns {page, ready}.
 */
export async function openApp(context, url, errors, ignoreConsole) {
  const page = await context.newPage();
  watchPageErrors(page, errors, ignoreConsole);
  await page.goto(url);
  const ready = await waitFor(
    page,
    () => window.__mannequin?.ready && window.__mannequin?.meshReady,
    null,
    30_000,
    'page ready with the mannequin mesh',
  );
  return { page, ready };
}

/** Evaluates expr in the page (the tests read the page's window.__mannequin hooks with it). */
export const hook = (page, expr, ...a) => page.evaluate(expr, ...a);

/** Checks that fn(arg) becomes true in the page within timeout ms; returns whether it did. */
export async function waitFor(page, fn, arg, timeout, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 100 });
    check(true, what);
    return true;
  } catch {
    check(false, what, `not within ${timeout / 1000} s`);
    return false;
  }
}

// ---- drawing and dragging ------------------------------------------------

/** Draws strokes with the mouse: down, one move per point, up. */
export async function drawWithMouse(page, points) {
  await page.mouse.move(points[0][0], points[0][1]);
  await page.mouse.down();
  for (const [x, y] of points.slice(1)) await page.mouse.move(x, y);
  await page.mouse.up();
}

/** Draws a stroke with a pen (pointerType "pen", varying pressure) by dispatching pointer events. */
export async function drawWithPen(page, points) {
  await page.evaluate((pts) => {
    const canvas = document.querySelector('[data-testid="sketch-canvas"]');
    const base = { pointerId: 7, pointerType: 'pen', isPrimary: true, bubbles: true, cancelable: true, composed: true };
    const at = (i) => ({
      ...base,
      clientX: pts[i][0],
      clientY: pts[i][1],
      pressure: 0.3 + 0.5 * Math.sin((Math.PI * i) / (pts.length - 1 || 1)),
    });
    canvas.dispatchEvent(new PointerEvent('pointerdown', { ...at(0), button: 0, buttons: 1 }));
    for (let i = 1; i < pts.length; i++)
      canvas.dispatchEvent(new PointerEvent('pointermove', { ...at(i), button: -1, buttons: 1 }));
    canvas.dispatchEvent(new PointerEvent('pointerup', { ...at(pts.length - 1), button: 0, buttons: 0, pressure: 0 }));
  }, points);
}

/** Draws a stroke with a finger through the DevTools protocol (real touch input). */
export async function drawWithTouch(cdp, points) {
  const tp = ([x, y]) => [{ x, y, id: 1, radiusX: 2, radiusY: 2, force: 0.5 }];
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: tp(points[0]) });
  for (const p of points.slice(1))
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: tp(p) });
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
}

/**
 * Drags the mouse from `from` to `to` (client px) in `steps` moves 16 ms
 * apart, holding still `settleMs` before letting go.
 */
export async function dragMouse(page, from, to, steps, settleMs = 50) {
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  for (let k = 1; k <= steps; k++) {
    await page.mouse.move(from[0] + ((to[0] - from[0]) * k) / steps, from[1] + ((to[1] - from[1]) * k) / steps);
    await sleep(16);
  }
  if (settleMs > 0) await sleep(settleMs);
  await page.mouse.up();
}

/** Draws a stroke with the mouse through points given in px from the paper's top left corner. */
export async function drawOnPaper(page, offsets) {
  const paper = await page.$eval('[data-testid="paper"]', (el) => el.getBoundingClientRect().toJSON());
  await drawWithMouse(
    page,
    offsets.map(([dx, dy]) => [paper.left + dx, paper.top + dy]),
  );
}

/** Client boxes {id, w, h, right, bottom} of the elements with these data-testids. */
export function testIdBoxes(page, ids) {
  return page.evaluate(
    (list) =>
      list.map((id) => {
        const r = document.querySelector(`[data-testid="${id}"]`).getBoundingClientRect();
        return { id, w: r.width, h: r.height, right: r.right, bottom: r.bottom };
      }),
    ids,
  );
}

/** The strokes of figure.mjs placed on the paper as it is on screen now (client px). */
export async function strokesOnPaper(page) {
  const r = await page.$eval('[data-testid="paper"]', (el) => el.getBoundingClientRect().toJSON());
  const margin = 0.08;
  return figureStrokes({
    x: r.left + r.width * margin,
    y: r.top + r.height * margin,
    width: r.width * (1 - 2 * margin),
    height: r.height * (1 - 2 * margin),
  });
}
