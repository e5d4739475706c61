// SPDX-License-Identifier: MIT
// Runs the Khronos glTF validator (npm gltf-validator, installed into the repository's node_modules
// by scripts/setup.sh) on each file given, external resources (.bin, images) included.
// Prints one line per file: "FILE errors=E warnings=W infos=I hints=H", then every error and
// warning as "  SEVERITY CODE POINTER: MESSAGE". Exit status: 0 when no file has an error or a
// warning, 1 when one has, 2 when the validator is missing or a file cannot be read.
// Usage: node tests/validate_gltf.mjs FILE...
import { createRequire } from 'node:module';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
let validator;
try {
  validator = createRequire(path.join(root, 'package.json'))('gltf-validator');
} catch (e) {
  console.log(`gltf-validator not installed in ${root}/node_modules (run scripts/setup.sh)`);
  process.exit(2);
}

const severities = ['error', 'warning', 'info', 'hint'];
let status = 0;
for (const file of process.argv.slice(2)) {
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (e) {
    console.log(`${file} cannot be read: ${e.message}`);
    process.exit(2);
  }
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const i = report.issues;
  console.log(`${file} errors=${i.numErrors} warnings=${i.numWarnings} infos=${i.numInfos} hints=${i.numHints}`);
  for (const m of i.messages) {
    if (m.severity <= 1) console.log(`  ${severities[m.severity]} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  }
  if (i.numErrors > 0 || i.numWarnings > 0) status = 1;
}
process.exit(status);
