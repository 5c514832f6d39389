// Validates a glTF/GLB file with the Khronos glTF validator; prints the issue counts and every
// error, and exits 1 when there is an error. Usage: node validate.cjs FILE.glb
const fs = require('fs');
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.cjs FILE.glb');
  process.exit(2);
}
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { maxIssues: 100 })
  .then((report) => {
    const i = report.issues;
    console.log(`errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
    for (const m of i.messages) if (m.severity === 0 || m.severity === 1) console.log(`${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
    process.exit(i.numErrors > 0 ? 1 : 0);
  })
  .catch((e) => {
    console.error(`validator failed: ${e}`);
    process.exit(1);
  });
