// Runs the Khronos glTF-Validator on one .glb or .gltf file and prints its
// report as JSON. Usage: node tests/validate_gltf.js FILE
// The validator package is looked up in $GLTF_VALIDATOR_DIR/node_modules
// (tests/setup/gltf_validator.sh installs it there).
'use strict';
const fs = require('fs');
const path = require('path');

const dir = process.env.GLTF_VALIDATOR_DIR;
if (!dir) {
  console.error('GLTF_VALIDATOR_DIR is not set');
  process.exit(2);
}
const validator = require(path.join(dir, 'node_modules', 'gltf-validator'));
const file = process.argv[2];
const folder = path.dirname(file);

validator
  .validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      fs.promises
        .readFile(path.join(folder, decodeURIComponent(uri)))
        .then((data) => new Uint8Array(data)),
  })
  .then((report) => console.log(JSON.stringify(report, null, 1)))
  .catch((err) => {
    console.error(String(err));
    process.exit(2);
  });
