// Runs the Khronos glTF validator (npm gltf-validator) on GLB files and
// prints each report's summary and its errors and warnings.
//
// Usage: node validate_glb.mjs [--allow-warnings] <file.glb | folder>...
// (a folder means every .glb in it). Exit code 0 when every file has no
// errors (and no warnings, unless --allow-warnings), 1 otherwise, 77 when
// the validator is not installed.
import { readdirSync, readFileSync, statSync } from 'node:fs';
import path from 'node:path';

import { requireInstalled, requirePackage } from './node_deps.mjs';

requireInstalled('gltf-validator');
const validator = requirePackage('gltf-validator');

const args = process.argv.slice(2);
const allowWarnings = args.includes('--allow-warnings');
const files = args
  .filter((a) => a !== '--allow-warnings')
  .flatMap((a) =>
    statSync(a).isDirectory()
      ? readdirSync(a)
          .filter((f) => f.endsWith('.glb'))
          .sort()
          .map((f) => path.join(a, f))
      : [a],
  );
if (files.length === 0) {
  console.error('usage: node validate_glb.mjs [--allow-warnings] <file.glb | folder>...');
  process.exit(1);
}

const severities = ['error', 'warning', 'info', 'hint'];
let failed = false;
console.log(`gltf-validator ${validator.version()}`);
for (const file of files) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 100,
  });
  const { numErrors, numWarnings, numInfos, numHints } = report.issues;
  const info = report.info ?? {};
  console.log(
    `${path.basename(file)}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ` +
      `${numHints} hints; ${info.totalVertexCount ?? 0} vertices, ` +
      `${info.totalTriangleCount ?? 0} triangles, ${info.animationCount ?? 0} animations`,
  );
  for (const m of report.issues.messages) {
    console.log(`  ${severities[m.severity] ?? m.severity} ${m.code} at ${m.pointer ?? m.offset}: ${m.message}`);
  }
  if (numErrors > 0 || (!allowWarnings && numWarnings > 0)) failed = true;
}
process.exit(failed ? 1 : 0);
