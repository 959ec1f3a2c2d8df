// Where the external checks find their npm packages: tools/node/node_modules
// (installed by scripts/install-deps.sh with `npm ci`), or the folder named by
// MANNEQUIN_NODE_DIR. A missing install exits with SKIP_CODE, which CTest
// reports as "skipped" with the message below, not as a pass.
import { existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

export const SKIP_CODE = 77;

const here = path.dirname(fileURLToPath(import.meta.url));
export const nodeDir = process.env.MANNEQUIN_NODE_DIR ?? path.resolve(here, '../../tools/node');
const modules = path.join(nodeDir, 'node_modules');

// Exits with SKIP_CODE unless every package is installed.
export function requireInstalled(...packages) {
  const missing = packages.filter((p) => !existsSync(path.join(modules, p, 'package.json')));
  if (missing.length > 0) {
    console.error(
      `missing npm packages ${missing.join(', ')} in ${modules}: ` +
        'run scripts/install-deps.sh (or `npm ci` in tools/node)',
    );
    process.exit(SKIP_CODE);
  }
}

// A CommonJS package by name (e.g. gltf-validator).
export function requirePackage(name) {
  return createRequire(path.join(nodeDir, 'package.json'))(name);
}

// An ES module by its path inside node_modules. three must be imported as
// 'three/build/three.module.js', the file its own addons resolve 'three' to,
// so that both share one copy of the library.
export function importModule(relativePath) {
  return import(pathToFileURL(path.join(modules, relativePath)).href);
}

// Fails the check if fn() logs through console.error or console.warn (three's
// loaders report malformed input that way instead of throwing).
export function withoutConsoleComplaints(what, fn) {
  const complaints = [];
  const { error, warn } = console;
  console.error = (...args) => complaints.push(args.join(' '));
  console.warn = (...args) => complaints.push(args.join(' '));
  try {
    return fn();
  } finally {
    console.error = error;
    console.warn = warn;
    if (complaints.length > 0) {
      throw new Error(`${what} complained:\n  ${complaints.join('\n  ')}`);
    }
  }
}

// Distance between two [x, y, z] (or {x, y, z}) points.
export function distance(a, b) {
  const [ax, ay, az] = Array.isArray(a) ? a : [a.x, a.y, a.z];
  const [bx, by, bz] = Array.isArray(b) ? b : [b.x, b.y, b.z];
  return Math.hypot(ax - bx, ay - by, az - bz);
}
