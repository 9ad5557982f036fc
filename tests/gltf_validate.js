// gltf_validate.js FILE.gltf: runs the Khronos glTF validator (npm package
// gltf-validator) on FILE.gltf with its external buffer and images, prints
// the counts and every message, and exits 1 when it reports any error.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const file = process.argv[2];
const dir = path.dirname(file);
validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
        fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, data) => {
            if (err) reject(err.toString()); else resolve(new Uint8Array(data));
        });
    }),
}).then((report) => {
    const i = report.issues;
    console.log(`gltf-validator ${report.validatorVersion}: ${i.numErrors} errors, ${i.numWarnings} warnings, ` +
                `${i.numInfos} infos, ${i.numHints} hints`);
    for (const m of i.messages)
        console.log(`  ${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`);
    const used = (report.info && report.info.extensionsUsed) || [];
    console.log(`  extensions: ${used.join(', ')}`);
    process.exit(i.numErrors === 0 ? 0 : 1);
}, (err) => {
    console.error(`gltf-validator failed: ${err}`);
    process.exit(1);
});
