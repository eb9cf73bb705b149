// strider's glTF exports through the Khronos glTF validator (its JS API, validateBytes):
//   node gltf_validates.cjs STRIDER MODELS_DIR
// Writes a walk as .glb and as .gltf with `strider walk --gltf` and a motion document as .glb with
// `strider motion --gltf`; each must have no error and no warning (infos and hints are printed, and
// allowed). Exits non-zero on the first failure. NODE_PATH names the node_modules holding
// gltf-validator.
const { execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const validator = require('gltf-validator');

const [strider, modelsDir] = process.argv.slice(2);

function check(condition, what) {
  if (!condition) {
    console.error(`gltf_validates: FAILED: ${what}`);
    process.exit(1);
  }
  console.log(`ok: ${what}`);
}

async function validate(file) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { uri: path.basename(file), maxIssues: 0 });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  console.log(`${path.basename(file)}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`);
  for (const message of messages) console.log(`  ${message.code} (severity ${message.severity}) at ${message.pointer}: ${message.message}`);
  check(numErrors === 0 && numWarnings === 0, `${path.basename(file)} validates with no error and no warning`);
}

async function main() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'strider-gltf-validates-'));
  try {
    const exports = [
      ['walk.glb', ['walk', '--seconds', '2', '--fps', '30']],
      ['walk.gltf', ['walk', '--seconds', '2', '--fps', '30']],
      ['wave.glb', ['motion', path.join(modelsDir, 'wave.motion.json'), '--fps', '30']],
    ];
    for (const [name, args] of exports) {
      const file = path.join(dir, name);
      execFileSync(strider, [...args, '--gltf', file]);
      await validate(file);
    }
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

main().catch((error) => {
  console.error(`gltf_validates: FAILED: ${error.stack || error}`);
  process.exit(1);
});
