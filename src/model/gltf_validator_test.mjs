// The Khronos glTF validator (npm gltf-validator) on glb files that bodies wrote: every file must
// have 0 errors and 0 warnings (infos and hints are printed, not failures).
//   node gltf_validator_test.mjs FILE.glb [--textured] [--optional] [FILE.glb ...]
// --textured after a file: it must also embed its image (the baked texture) as a PNG in its
// buffer. --optional: a missing file is skipped (the MakeHuman export, made when ../shared is).
import {existsSync, readFileSync} from 'node:fs';
import validator from 'gltf-validator';

const files = [];
for (const arg of process.argv.slice(2)) {
  if (arg === '--textured' && files.length > 0) files[files.length - 1].textured = true;
  else if (arg === '--optional' && files.length > 0) files[files.length - 1].optional = true;
  else files.push({path: arg, textured: false, optional: false});
}
if (files.length === 0) {
  console.error('usage: node gltf_validator_test.mjs FILE.glb [--textured] [--optional] ...');
  process.exit(2);
}

let passed = 0;
let failed = 0;
for (const file of files) {
  if (file.optional && !existsSync(file.path)) {
    console.log(`${file.path}: not there, skipped`);
    continue;
  }
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file.path)), {
    maxIssues: 100,
    externalResourceFunction: () => Promise.reject(new Error('no external resources')),
  });
  const issues = report.issues;
  const info = report.info || {};
  console.log(`${file.path}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints; ${info.drawCallCount} draw ` +
              `calls, ${info.totalVertexCount} vertices, ${info.animationCount} animations, ` +
              `${info.materialCount} materials, skins ${info.hasSkins}, morph targets ` +
              `${info.hasMorphTargets}, textures ${info.hasTextures}`);
  for (const m of issues.messages) console.log(`  [${m.severity}] ${m.code} ${m.pointer || ''}: ${m.message}`);
  const ok = issues.numErrors === 0 && issues.numWarnings === 0;
  const textureOk = !file.textured ||
      (info.hasTextures === true && (info.resources || []).some((r) => r.storage === 'buffer-view' &&
                                                                    r.mimeType === 'image/png'));
  if (ok && textureOk) {
    ++passed;
  } else {
    ++failed;
    console.log(`FAIL: ${file.path}: ${ok ? 'no embedded PNG texture' : 'errors or warnings'}`);
  }
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
