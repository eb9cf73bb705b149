// What the interchange tests share: running strider, writing its exports to a scratch directory,
// importing the packages that NODE_PATH holds (ES modules do not search NODE_PATH), and checks that
// stop the test at the first failure.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

export function importInstalled(file) {
  return import(pathToFileURL(path.join(process.env.NODE_PATH, file)).href);
}

// check(condition, what) for the test named `test`: prints "ok: what", or fails the test.
export function checker(test) {
  return (condition, what) => {
    if (!condition) {
      console.error(`${test}: FAILED: ${what}`);
      process.exit(1);
    }
    console.log(`ok: ${what}`);
  };
}

export function run(strider, args) {
  return execFileSync(strider, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
}

// The bytes strider writes to `name` when run with `args` and `option name`.
export function exported(strider, args, option, name) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'strider-interchange-'));
  try {
    const file = path.join(dir, name);
    run(strider, [...args, option, file]);
    return fs.readFileSync(file);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

// The humanoid's body height, as `strider info` prints it.
export function bodyHeight(strider) {
  return Number(/^height\s+(\S+)/m.exec(run(strider, ['info']))[1]);
}
