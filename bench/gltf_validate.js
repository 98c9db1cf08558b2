// The Khronos glTF-Validator's report of each file given, as one JSON array on standard
// output (a .gltf's .bin is read from beside it). Needs the npm package gltf-validator:
// npm install gltf-validator in any folder, and NODE_PATH=that/folder/node_modules.
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

function besideFile(file) {
  return (uri) => new Promise((resolve, reject) => {
    fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)),
      (error, data) => (error ? reject(error.toString()) : resolve(new Uint8Array(data))));
  });
}

(async () => {
  const reports = [];
  for (const file of process.argv.slice(2)) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    reports.push(await validator.validateBytes(bytes, { uri: file, maxIssues: 50, externalResourceFunction: besideFile(file) }));
  }
  process.stdout.write(JSON.stringify(reports));
})().catch((error) => { console.error(error); process.exit(1); });
