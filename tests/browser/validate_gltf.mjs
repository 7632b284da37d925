// Runs the Khronos glTF-Validator on each .glb given on the command line.
// Usage: node tests/browser/validate_gltf.mjs FILE.glb...
// Prints one JSON line per file:
//   {"file","errors","warnings","infos","hints","messages":[{code,message,pointer,severity}]}
// with the first 20 messages (severity is "error", "warning", "info" or "hint").
// Exits 1 if any file has an error or a warning (or cannot be read or parsed), 2 on bad usage, else 0.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const MAX_MESSAGES = 20;
const SEVERITY = ['error', 'warning', 'info', 'hint'];

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node tests/browser/validate_gltf.mjs FILE.glb...');
  process.exit(2);
}

// A glb from snakec is self-contained (every buffer in the BIN chunk), so any external URI is a bug.
const rejectExternal = (uri) => Promise.reject(new Error(`external resource not allowed: ${uri}`));

// Summarises one file; a read failure or a validator rejection counts as one error.
async function validateOne(file) {
  const line = { file, errors: 0, warnings: 0, infos: 0, hints: 0, messages: [] };
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (e) {
    line.errors = 1;
    line.messages.push({ code: 'READ_ERROR', message: String(e.message || e), pointer: '', severity: 'error' });
    return line;
  }
  let report;
  try {
    report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 0, // unlimited, so that the counts are complete; we print only the first few
      writeTimestamp: false,
      externalResourceFunction: rejectExternal,
    });
  } catch (e) {
    line.errors = 1;
    line.messages.push({ code: 'VALIDATOR_REJECTED', message: String(e.message || e), pointer: '', severity: 'error' });
    return line;
  }
  const issues = report.issues;
  line.errors = issues.numErrors;
  line.warnings = issues.numWarnings;
  line.infos = issues.numInfos;
  line.hints = issues.numHints;
  line.messages = issues.messages.slice(0, MAX_MESSAGES).map((m) => ({
    code: m.code,
    message: m.message,
    pointer: m.pointer ?? '',
    severity: SEVERITY[m.severity] ?? String(m.severity),
  }));
  return line;
}

let failed = false;
for (const file of files) {
  const line = await validateOne(file);
  if (line.errors > 0 || line.warnings > 0) failed = true;
  console.log(JSON.stringify(line));
}
process.exit(failed ? 1 : 0);
