// Validates .glb/.gltf files with the Khronos glTF validator. Prints one summary line per file
// and exits 1 if any file has an error or a warning (infos and hints are allowed), 2 on usage.
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node validate.mjs FILE.glb...');
  process.exit(2);
}

let failed = false;
for (const file of files) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: file,
    maxIssues: 100,
    // Our files are self-contained: any external resource is an error.
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
  });
  const { numErrors, numWarnings, numInfos, numHints } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ` +
              `${numHints} hints`);
  for (const message of report.issues.messages) {
    console.log(`  ${['error', 'warning', 'info', 'hint'][message.severity]} ${message.code} ` +
                `${message.pointer ?? ''}: ${message.message}`);
  }
  if (numErrors > 0 || numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
