// Validates a .glb or .gltf with the Khronos glTF validator. Prints the number of errors,
// warnings and infos as JSON and exits 1 when there is any error.
//   node web/tools/validate-gltf.mjs face.glb
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

const path = process.argv[2];
if (!path) {
  console.error('usage: node validate-gltf.mjs FILE.glb');
  process.exit(2);
}
const data = new Uint8Array(await readFile(path));
const report = await validator.validateBytes(data, { maxIssues: 100 });
const { numErrors, numWarnings, numInfos, messages } = report.issues;
console.log(JSON.stringify({ file: path, errors: numErrors, warnings: numWarnings, infos: numInfos }));
for (const message of messages.filter((m) => m.severity === 0)) {
  console.error(`${message.code} at ${message.pointer}: ${message.message}`);
}
process.exit(numErrors > 0 ? 1 : 0);
